#include "diagnose/collisions.hpp"

#include <algorithm>

namespace sievedem {

void CollisionCounter::add(const std::vector<ContactEvent>& started, const State& s, const ZoneProfiles& zones) {
  const auto x = s.pos();
  for (const ContactEvent& e : started) {
    if (e.kind != ContactEvent::pair) {
      floor_ += 1;
    } else if (zones.zones() > 0) {
      const int k = zones.zone_of(0.5 * (x(1, e.i) + x(1, e.j)));
      if (k >= 0) zone_[k] += 1;
    }
  }
}

void CollisionCounter::reset() {
  floor_ = 0.0;
  std::fill(zone_.begin(), zone_.end(), 0.0);
}

void CollisionCounter::restore(double floor, const double* zones) {
  floor_ = floor;
  std::copy(zones, zones + zone_.size(), zone_.begin());
}

}  // namespace sievedem
