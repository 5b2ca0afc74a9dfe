#include "core/state.hpp"

#include <algorithm>
#include <cmath>

namespace sievedem {

void Particles::add(int64_t pid, int mat, double diameter, double density) {
  const double r = 0.5 * diameter;
  const double m = density * M_PI * diameter * diameter * diameter / 6.0;
  rank.push_back(next_rank(pid));
  id.push_back(pid);
  material.push_back(mat);
  radius.push_back(r);
  mass.push_back(m);
  inv_mass.push_back(1.0 / m);
  inv_inertia.push_back(1.0 / (0.1 * m * diameter * diameter));
}

void Particles::remove(std::size_t k) {
  id.erase(id.begin() + k);
  rank.erase(rank.begin() + k);
  material.erase(material.begin() + k);
  radius.erase(radius.begin() + k);
  mass.erase(mass.begin() + k);
  inv_mass.erase(inv_mass.begin() + k);
  inv_inertia.erase(inv_inertia.begin() + k);
}

namespace {
template <class T>
void reorder(std::vector<T>& v, const std::vector<int>& order) {
  std::vector<T> out(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
  v.swap(out);
}
}  // namespace

void Particles::permute(const std::vector<int>& order) {
  reorder(id, order);
  reorder(material, order);
  reorder(radius, order);
  reorder(mass, order);
  reorder(inv_mass, order);
  reorder(inv_inertia, order);
  for (std::size_t k = 0; k < rank.size(); ++k) rank[k] = static_cast<int64_t>(k);
}

double Particles::min_radius() const {
  return radius.empty() ? 0.0 : *std::min_element(radius.begin(), radius.end());
}
double Particles::max_radius() const {
  return radius.empty() ? 0.0 : *std::max_element(radius.begin(), radius.end());
}

void State::remove(std::size_t k) {
  std::vector<double> y;
  y.reserve(9 * (n_ - 1));
  for (int block = 0; block < 3; ++block)
    for (std::size_t i = 0; i < n_; ++i)
      if (i != k)
        for (int c = 0; c < 3; ++c) y.push_back(y_[3 * n_ * block + 3 * i + c]);
  y_.swap(y);
  --n_;
}

void State::append(const Vec3& x, const Vec3& v, const Vec3& w) {
  std::vector<double> y;
  y.reserve(9 * (n_ + 1));
  const Vec3* add[3] = {&x, &v, &w};
  for (int block = 0; block < 3; ++block) {
    y.insert(y.end(), y_.begin() + 3 * n_ * block, y_.begin() + 3 * n_ * (block + 1));
    for (int c = 0; c < 3; ++c) y.push_back((*add[block])[c]);
  }
  y_.swap(y);
  ++n_;
}

void State::permute(const std::vector<int>& order) {
  std::vector<double> y(y_.size());
  for (int block = 0; block < 3; ++block)
    for (std::size_t k = 0; k < n_; ++k)
      for (int c = 0; c < 3; ++c) y[3 * n_ * block + 3 * k + c] = y_[3 * n_ * block + 3 * order[k] + c];
  y_.swap(y);
}

}  // namespace sievedem
