// The two ways a run refuses or stops.
// SceneError: a typed input error naming the file, line, key, the value found and what is
// allowed; the command prints it as one line and exits with code 2.
// NumericalFault: a numerical blow-up or a failed integrator step; exit 1 (below).
#pragma once
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/state.hpp"

namespace sievedem {

class SceneError : public std::runtime_error {
 public:
  SceneError(std::string file, int line, std::string key, std::string found, std::string allowed)
      : std::runtime_error(compose(file, line, key, found, allowed)),
        file_(std::move(file)), line_(line), key_(std::move(key)) {}
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& key() const { return key_; }

 private:
  static std::string compose(const std::string& file, int line, const std::string& key,
                             const std::string& found, const std::string& allowed) {
    std::string s = file;
    if (line > 0) s += ":" + std::to_string(line);
    s += ": " + key + ": " + found;
    if (!allowed.empty()) s += "; allowed: " + allowed;
    return s;
  }
  std::string file_;
  int line_;
  std::string key_;
};

// The particles and state a numerical fault left, for the diagnostic snapshot.
struct FaultSnapshot {
  Particles particles;
  State state;
};

// A numerical blow-up: stops the run; never written out as data (the run loop writes the snapshot
// beside the last good checkpoint, as a diagnostic).
class NumericalFault : public std::runtime_error {
 public:
  enum class Kind { non_finite, overlap, energy_growth, left_box, integrator };  // integrator: a stalled or failed step
  NumericalFault(const std::string& what, double t, long step)
      : std::runtime_error(what), time(t), step(step) {}
  NumericalFault(Kind kind, const std::string& what, double t, long step, std::vector<int64_t> ids,
                 std::shared_ptr<const FaultSnapshot> snapshot)
      : std::runtime_error(what), time(t), step(step), kind(kind), ids(std::move(ids)),
        snapshot(std::move(snapshot)) {}
  double time;
  long step;
  Kind kind = Kind::non_finite;
  std::vector<int64_t> ids;                        // the particles it names
  std::shared_ptr<const FaultSnapshot> snapshot;  // the state after the failed step (may be null)
};

}  // namespace sievedem
