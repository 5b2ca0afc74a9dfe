// Per-particle constants (structure of arrays) and the one dynamic state vector.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"

namespace sievedem {

// Constants of each particle: everything but position, velocity and angular velocity.
struct Particles {
  std::vector<int64_t> id;
  // The contact lists' order key, increasing with the index (lists sorted by it walk the arrays
  // in memory order; pair keys and checkpointed histories are made of it): the id while ids
  // increase with the index (every scene and packing), and the index at the last spatial sort
  // after one (ForceField::sort_particles). A new particle gets max(its id, the last rank + 1).
  std::vector<int64_t> rank;
  std::vector<int> material;
  std::vector<double> radius;       // m
  std::vector<double> mass;         // kg
  std::vector<double> inv_mass;     // 1/kg
  std::vector<double> inv_inertia;  // 1/(kg m²); solid sphere I = 0.1·m·d²

  std::size_t size() const { return id.size(); }
  void add(int64_t pid, int mat, double diameter, double density);
  int64_t next_rank(int64_t pid) const { return rank.empty() ? pid : std::max(pid, rank.back() + 1); }
  void remove(std::size_t k);  // swaps nothing: keeps order of the others
  // Reorders every array: new particle k is old particle order[k]; ranks become 0..n−1.
  void permute(const std::vector<int>& order);
  double min_radius() const;
  double max_radius() const;
};

// y = [positions 3N | velocities 3N | angular velocities 3N], x0,y0,z0,x1,... in each block.
class State {
 public:
  State() = default;
  explicit State(std::size_t n) : n_(n), y_(9 * n, 0.0) {}

  std::size_t size() const { return n_; }
  std::vector<double>& data() { return y_; }
  const std::vector<double>& data() const { return y_; }

  using Block = Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic>>;
  using ConstBlock = Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>>;
  Block pos() { return Block(y_.data(), 3, n_); }
  Block vel() { return Block(y_.data() + 3 * n_, 3, n_); }
  Block omega() { return Block(y_.data() + 6 * n_, 3, n_); }
  ConstBlock pos() const { return ConstBlock(y_.data(), 3, n_); }
  ConstBlock vel() const { return ConstBlock(y_.data() + 3 * n_, 3, n_); }
  ConstBlock omega() const { return ConstBlock(y_.data() + 6 * n_, 3, n_); }

  double* pos_ptr() { return y_.data(); }
  double* vel_ptr() { return y_.data() + 3 * n_; }
  double* omega_ptr() { return y_.data() + 6 * n_; }
  const double* pos_ptr() const { return y_.data(); }
  const double* vel_ptr() const { return y_.data() + 3 * n_; }
  const double* omega_ptr() const { return y_.data() + 6 * n_; }

  void remove(std::size_t k);  // drops particle k from all three blocks, keeping order
  void append(const Vec3& x, const Vec3& v, const Vec3& w);  // a new last particle (a feed)
  void permute(const std::vector<int>& order);  // new particle k is old particle order[k]

 private:
  std::size_t n_ = 0;
  std::vector<double> y_;
};

}  // namespace sievedem
