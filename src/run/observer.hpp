// What a simulation tells the code watching it: every step and every output time.
#pragma once

#include "forces/force_field.hpp"

namespace sievedem {

class Simulation;

class Observer {
 public:
  virtual ~Observer() = default;
  virtual void on_step(const Simulation&, const EvaluationStats&) {}
  virtual void on_output(const Simulation&) {}
};

}  // namespace sievedem
