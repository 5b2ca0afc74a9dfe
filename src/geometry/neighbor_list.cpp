#include "geometry/neighbor_list.hpp"

#include <algorithm>
#include <cmath>

namespace sievedem {

namespace {

void sort_by_key(std::vector<IndexPair>& v) {
  std::sort(v.begin(), v.end(), [](const IndexPair& a, const IndexPair& b) { return a.key < b.key; });
}

IndexPair make_pair(const Particles& p, int i, int j) {
  if (p.id[i] > p.id[j]) std::swap(i, j);
  return {i, j, pair_key(p.id[i], p.id[j])};
}

}  // namespace

std::vector<IndexPair> brute_force_pairs(const State& s, const Particles& p,
                                         const PeriodicBox& box, double skin) {
  std::vector<IndexPair> out;
  const int n = static_cast<int>(s.size());
  const auto x = s.pos();
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      Vec3 d = x.col(j) - x.col(i);
      box.min_image(d);
      const double cut = p.radius[i] + p.radius[j] + skin;
      if (d.squaredNorm() < cut * cut) out.push_back(make_pair(p, i, j));
    }
  sort_by_key(out);
  return out;
}

std::vector<IndexPair> cell_list_pairs(const State& s, const Particles& p, const PeriodicBox& box,
                                       double skin) {
  const int n = static_cast<int>(s.size());
  std::vector<IndexPair> out;
  if (n < 2) return out;
  const auto x = s.pos();
  const double cell_min = 2.0 * p.max_radius() + skin;
  // Grid bounds: the box on periodic axes, the particles' extent on the others.
  Vec3 lo, hi;
  std::array<int, 3> nc;
  for (int k = 0; k < 3; ++k) {
    if (box.periodic[k]) {
      lo[k] = box.lo[k];
      hi[k] = box.hi[k];
      nc[k] = std::max(1, static_cast<int>(std::floor(box.length(k) / cell_min)));
    } else {
      lo[k] = x.row(k).minCoeff();
      hi[k] = x.row(k).maxCoeff();
      nc[k] = std::max(1, std::min(1024, static_cast<int>(std::floor((hi[k] - lo[k]) / cell_min)) + 1));
    }
  }
  const double cw[3] = {box.periodic[0] ? box.length(0) / nc[0] : cell_min,
                        box.periodic[1] ? box.length(1) / nc[1] : cell_min,
                        box.periodic[2] ? box.length(2) / nc[2] : cell_min};
  // Grids too large for memory (a very sparse, far-flung scene) fall back to the brute force.
  const double ncells = double(nc[0]) * nc[1] * nc[2];
  if (ncells > 8.0 * n + 1e6) return brute_force_pairs(s, p, box, skin);
  auto cell_of = [&](int i, std::array<int, 3>& c) {
    for (int k = 0; k < 3; ++k) {
      int ck = static_cast<int>(std::floor((x(k, i) - lo[k]) / cw[k]));
      if (box.periodic[k]) ck = ((ck % nc[k]) + nc[k]) % nc[k];
      c[k] = std::clamp(ck, 0, nc[k] - 1);
    }
  };
  const int total = nc[0] * nc[1] * nc[2];
  std::vector<int> head(total, -1), next(n, -1);
  std::vector<std::array<int, 3>> cell(n);
  for (int i = 0; i < n; ++i) {
    cell_of(i, cell[i]);
    const int id = (cell[i][0] * nc[1] + cell[i][1]) * nc[2] + cell[i][2];
    next[i] = head[id];
    head[id] = i;
  }
  std::vector<int> neigh;
  for (int i = 0; i < n; ++i) {
    neigh.clear();
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b)
        for (int c = -1; c <= 1; ++c) {
          int q[3] = {cell[i][0] + a, cell[i][1] + b, cell[i][2] + c};
          bool ok = true;
          for (int k = 0; k < 3; ++k) {
            if (box.periodic[k]) q[k] = ((q[k] % nc[k]) + nc[k]) % nc[k];
            else if (q[k] < 0 || q[k] >= nc[k]) ok = false;
          }
          if (ok) neigh.push_back((q[0] * nc[1] + q[1]) * nc[2] + q[2]);
        }
    // A periodic axis with fewer than 3 cells maps several offsets onto one cell: visit it once.
    std::sort(neigh.begin(), neigh.end());
    neigh.erase(std::unique(neigh.begin(), neigh.end()), neigh.end());
    for (int cid : neigh)
      for (int j = head[cid]; j >= 0; j = next[j]) {
        if (j <= i) continue;
        Vec3 d = x.col(j) - x.col(i);
        box.min_image(d);
        const double cut = p.radius[i] + p.radius[j] + skin;
        if (d.squaredNorm() < cut * cut) out.push_back(make_pair(p, i, j));
      }
  }
  sort_by_key(out);
  return out;
}

std::vector<IndexPair> bump_pairs(const State& s, const Particles& p, const PeriodicBox& box,
                                  const std::vector<Vec3>& bump_centre, double bump_radius,
                                  double skin) {
  std::vector<IndexPair> out;
  const auto x = s.pos();
  const int n = static_cast<int>(s.size());
  if (bump_centre.empty()) return out;
  double ymin = bump_centre[0].y(), ymax = ymin;
  for (const auto& c : bump_centre) ymin = std::min(ymin, c.y()), ymax = std::max(ymax, c.y());
  const double reach = p.max_radius() + bump_radius + skin;
  for (int i = 0; i < n; ++i) {
    if (x(1, i) > ymax + reach || x(1, i) < ymin - reach) continue;  // far from the mesh plane
    for (int b = 0; b < static_cast<int>(bump_centre.size()); ++b) {
      Vec3 d = bump_centre[b] - x.col(i);
      box.min_image(d);
      const double cut = p.radius[i] + bump_radius + skin;
      if (d.squaredNorm() < cut * cut)
        out.push_back({i, b, pair_key(p.id[i], static_cast<int64_t>(b))});
    }
  }
  sort_by_key(out);
  return out;
}

}  // namespace sievedem
