// Collision frequencies (thesis 2.7): a collision counts once, when its contact starts; one with
// the floor (a sieve bump or a wall) goes to the floor's count, a sphere–sphere one to the zone of
// the midpoint of the two centres (eq. 2-7-3). Divided by the output interval they are the
// frequencies the series and profiles report.
#pragma once
#include <vector>

#include "core/state.hpp"
#include "diagnose/zone_profiles.hpp"
#include "forces/force_field.hpp"

namespace sievedem {

class CollisionCounter {
 public:
  explicit CollisionCounter(int zones = 0) : zone_(zones, 0.0) {}
  void add(const std::vector<ContactEvent>& started, const State& s, const ZoneProfiles& zones);
  double floor() const { return floor_; }
  const std::vector<double>& zones() const { return zone_; }
  void reset();

  // From a checkpoint; zones must have zones().size() values.
  void restore(double floor, const double* zones);

 private:
  double floor_ = 0.0;
  std::vector<double> zone_;
};

}  // namespace sievedem
