// Builds the integrator the settings ask for, for the model's contact laws.
#pragma once
#include <memory>
#include <string>

#include "integrate/integrator_settings.hpp"
#include "integrate/time_integrator.hpp"
#include "model/model.hpp"

namespace sievedem {

// source: the scene file, for the refusal of a law CVODE cannot integrate (SceneError, exit 2).
std::unique_ptr<TimeIntegrator> make_integrator(const IntegratorSettings& settings, const Model& model,
                                                const std::string& source);

}  // namespace sievedem
