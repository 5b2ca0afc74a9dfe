// Builds the integrator a scene asks for.
#pragma once
#include <memory>

#include "integrate/time_integrator.hpp"
#include "io/scene.hpp"

namespace sievedem {

std::unique_ptr<TimeIntegrator> make_integrator(const Scene& scene, Dynamics& dyn, State& s);

}  // namespace sievedem
