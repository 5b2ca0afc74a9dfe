#include "neighbor/cell_list.hpp"

#include <algorithm>
#include <cmath>

#if defined(SIEVEDEM_HAVE_OPENMP)
#include <omp.h>
#endif

namespace sievedem {

namespace {

void sort_by_key(std::vector<IndexPair>& v) {
  std::sort(v.begin(), v.end(), [](const IndexPair& a, const IndexPair& b) { return a.key < b.key; });
}

IndexPair make_pair(const Particles& p, int i, int j) {
  if (p.rank[i] > p.rank[j]) std::swap(i, j);
  return {i, j, pair_key(p.rank[i], p.rank[j])};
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

ImageShifts::ImageShifts(const PeriodicBox& box) {
  for (int c = 0; c < 27; ++c) {
    const int k[3] = {c / 9 - 1, (c / 3) % 3 - 1, c % 3 - 1};
    for (int a = 0; a < 3; ++a) shift[c][a] = box.periodic[a] ? -(box.length(a) * k[a]) : 0.0;
  }
}

uint8_t image_code(const PeriodicBox& box, const Vec3& d) {
  int code = 0;
  for (int a = 0; a < 3; ++a) {
    const int k = box.periodic[a] ? static_cast<int>(std::nearbyint(d[a] / box.length(a))) : 0;
    code = 3 * code + std::clamp(k, -1, 1) + 1;
  }
  return static_cast<uint8_t>(code);
}

namespace {

// Sorts pairs (with their images) by key, unless they already are.
void sort_with_images(std::vector<IndexPair>& v, std::vector<uint8_t>& img) {
  auto by_key = [](const IndexPair& a, const IndexPair& b) { return a.key < b.key; };
  if (std::is_sorted(v.begin(), v.end(), by_key)) return;
  std::vector<std::size_t> order(v.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a].key < v[b].key; });
  std::vector<IndexPair> v2(v.size());
  std::vector<uint8_t> i2(v.size());
  for (std::size_t k = 0; k < order.size(); ++k) v2[k] = v[order[k]], i2[k] = img[order[k]];
  v.swap(v2);
  img.swap(i2);
}

}  // namespace

void cell_list_pairs(const State& s, const Particles& p, const PeriodicBox& box, double skin,
                     std::vector<IndexPair>& out, std::vector<uint8_t>& out_img, CellListWork& w, int threads) {
  const int n = static_cast<int>(s.size());
  out.clear();
  out_img.clear();
  if (n < 2) return;
  const double* x = s.pos_ptr();
  const double cell_min = 2.0 * p.max_radius() + skin;
  // Grid bounds: the box on periodic axes, the particles' extent on the others.
  double lo[3], cw[3];
  int nc[3];
  for (int k = 0; k < 3; ++k) {
    // Cell counts are capped in floating point before the cast (a long axis and small spheres
    // would overflow an int: UB, found by UBSan); a capped periodic axis only gets wider cells.
    if (box.periodic[k]) {
      lo[k] = box.lo[k];
      nc[k] = static_cast<int>(std::clamp(std::floor(box.length(k) / cell_min), 1.0, double(1 << 20)));
      cw[k] = box.length(k) / nc[k];
    } else {
      double a = x[k], b = x[k];
      for (int i = 1; i < n; ++i) a = std::min(a, x[3 * i + k]), b = std::max(b, x[3 * i + k]);
      lo[k] = a;
      nc[k] = static_cast<int>(std::clamp(std::floor((b - a) / cell_min) + 1.0, 1.0, 1024.0));
      cw[k] = cell_min;
    }
  }
  // Grids too large for memory (a very sparse, far-flung scene) fall back to the brute force.
  if (double(nc[0]) * nc[1] * nc[2] > 8.0 * n + 1e6) {
    out = brute_force_pairs(s, p, box, skin);
    out_img.resize(out.size());
    for (std::size_t k = 0; k < out.size(); ++k) {
      Vec3 d(x[3 * out[k].j] - x[3 * out[k].i], x[3 * out[k].j + 1] - x[3 * out[k].i + 1],
             x[3 * out[k].j + 2] - x[3 * out[k].i + 2]);
      out_img[k] = image_code(box, d);
    }
    return;
  }
  const int total = nc[0] * nc[1] * nc[2];
  // Counting sort of the particles into cells: bins are contiguous runs of slots.
  w.particle_cell.resize(n);
  w.cell_count.assign(total + 1, 0);
  for (int i = 0; i < n; ++i) {
    int c[3];
    for (int k = 0; k < 3; ++k) {
      int ck = static_cast<int>(std::clamp(std::floor((x[3 * i + k] - lo[k]) / cw[k]), -1e9, 1e9));
      if (box.periodic[k]) ck = ((ck % nc[k]) + nc[k]) % nc[k];
      c[k] = std::clamp(ck, 0, nc[k] - 1);
    }
    const int id = (c[0] * nc[1] + c[1]) * nc[2] + c[2];
    w.particle_cell[i] = id;
    ++w.cell_count[id + 1];
  }
  w.cell_start.resize(total + 1);
  w.cell_start[0] = 0;
  for (int c = 0; c < total; ++c) w.cell_start[c + 1] = w.cell_start[c] + w.cell_count[c + 1];
  w.xs.resize(3 * n);
  w.rs.resize(n);
  w.index_of_slot.resize(n);
  w.rank_of_slot.resize(n);
  {
    std::vector<int>& fill = w.cell_count;  // reused as the fill pointer of each bin
    for (int c = 0; c < total; ++c) fill[c] = w.cell_start[c];
    for (int i = 0; i < n; ++i) {
      const int slot = fill[w.particle_cell[i]]++;
      for (int k = 0; k < 3; ++k) w.xs[3 * slot + k] = x[3 * i + k];
      w.rs[slot] = p.radius[i];
      w.index_of_slot[slot] = i;
      w.rank_of_slot[slot] = p.rank[i];
    }
  }
  // The distinct neighbour cells of each cell (a periodic axis with fewer than three cells maps
  // several offsets onto one cell: it is visited once).
  w.cell_neighbors.assign(27 * static_cast<std::size_t>(total), -1);
  for (int c0 = 0; c0 < nc[0]; ++c0)
    for (int c1 = 0; c1 < nc[1]; ++c1)
      for (int c2 = 0; c2 < nc[2]; ++c2) {
        const int id = (c0 * nc[1] + c1) * nc[2] + c2;
        int* nb = &w.cell_neighbors[27 * static_cast<std::size_t>(id)];
        int m = 0;
        for (int a = -1; a <= 1; ++a)
          for (int b = -1; b <= 1; ++b)
            for (int c = -1; c <= 1; ++c) {
              int q[3] = {c0 + a, c1 + b, c2 + c};
              bool ok = true;
              for (int k = 0; k < 3; ++k) {
                if (box.periodic[k]) q[k] = ((q[k] % nc[k]) + nc[k]) % nc[k];
                else if (q[k] < 0 || q[k] >= nc[k]) ok = false;
              }
              if (!ok) continue;
              const int cid = (q[0] * nc[1] + q[1]) * nc[2] + q[2];
              bool seen = false;
              for (int u = 0; u < m; ++u) seen = seen || nb[u] == cid;
              if (!seen) nb[m++] = cid;
            }
      }
  const double L[3] = {box.length(0), box.length(1), box.length(2)};
  const bool per[3] = {box.periodic[0], box.periodic[1], box.periodic[2]};
  threads = std::max(1, std::min(threads, n / 256 + 1));
  w.pairs.resize(threads);
  w.images.resize(threads);
  // Each particle i emits its pairs with larger-rank partners, in partner-rank order; particles are
  // visited in index order, in `threads` contiguous ranges whose outputs are joined in order.
#if defined(SIEVEDEM_HAVE_OPENMP)
#pragma omp parallel num_threads(threads) if (threads > 1)
#endif
  {
#if defined(SIEVEDEM_HAVE_OPENMP)
    const int t = threads > 1 ? omp_get_thread_num() : 0;
#else
    const int t = 0;
#endif
    std::vector<IndexPair>& mine = w.pairs[t];
    std::vector<uint8_t>& mine_img = w.images[t];
    mine.clear();
    mine_img.clear();
    const int i0 = static_cast<int>(int64_t(n) * t / threads), i1 = static_cast<int>(int64_t(n) * (t + 1) / threads);
    for (int i = i0; i < i1; ++i) {
      const double xi0 = x[3 * i], xi1 = x[3 * i + 1], xi2 = x[3 * i + 2];
      const double ri = p.radius[i] + skin;
      const int64_t rank_i = p.rank[i];
      const std::size_t first = mine.size();
      const int* nb = &w.cell_neighbors[27 * static_cast<std::size_t>(w.particle_cell[i])];
      for (int u = 0; u < 27 && nb[u] >= 0; ++u) {
        const int cid = nb[u];
        for (int slot = w.cell_start[cid]; slot < w.cell_start[cid + 1]; ++slot) {
          if (w.rank_of_slot[slot] <= rank_i) continue;
          double d[3] = {w.xs[3 * slot] - xi0, w.xs[3 * slot + 1] - xi1, w.xs[3 * slot + 2] - xi2};
          int code = 0;
          for (int k = 0; k < 3; ++k) {
            int kk = 0;
            if (per[k]) {
              kk = static_cast<int>(std::nearbyint(d[k] / L[k]));
              d[k] -= L[k] * kk;
            }
            code = 3 * code + kk + 1;
          }
          const double cut = ri + w.rs[slot];
          if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < cut * cut) {
            const int j = w.index_of_slot[slot];
            mine.push_back({i, j, pair_key(rank_i, w.rank_of_slot[slot])});
            mine_img.push_back(static_cast<uint8_t>(code));
          }
        }
      }
      // Insertion sort of i's few partners by key.
      for (std::size_t a = first + 1; a < mine.size(); ++a)
        for (std::size_t b = a; b > first && mine[b - 1].key > mine[b].key; --b) {
          std::swap(mine[b - 1], mine[b]);
          std::swap(mine_img[b - 1], mine_img[b]);
        }
    }
  }
  std::size_t total_pairs = 0;
  for (int t = 0; t < threads; ++t) total_pairs += w.pairs[t].size();
  out.reserve(total_pairs);
  out_img.reserve(total_pairs);
  for (int t = 0; t < threads; ++t) {
    out.insert(out.end(), w.pairs[t].begin(), w.pairs[t].end());
    out_img.insert(out_img.end(), w.images[t].begin(), w.images[t].end());
  }
  // Sorted already: ranks increase with the index (core/state.hpp).
  sort_with_images(out, out_img);
}

std::vector<IndexPair> cell_list_pairs(const State& s, const Particles& p, const PeriodicBox& box,
                                       double skin) {
  std::vector<IndexPair> out;
  std::vector<uint8_t> img;
  CellListWork w;
  cell_list_pairs(s, p, box, skin, out, img, w, 1);
  return out;
}

BumpGrid make_bump_grid(const PeriodicBox& box, const std::vector<Vec3>& c, double reach) {
  BumpGrid g;
  if (c.empty()) return g;
  g.reach = reach;
  g.ymin = g.ymax = c[0].y();
  double lo[2] = {c[0].x(), c[0].z()}, hi[2] = {lo[0], lo[1]};
  for (const auto& b : c) {
    g.ymin = std::min(g.ymin, b.y()), g.ymax = std::max(g.ymax, b.y());
    lo[0] = std::min(lo[0], b.x()), hi[0] = std::max(hi[0], b.x());
    lo[1] = std::min(lo[1], b.z()), hi[1] = std::max(hi[1], b.z());
  }
  // Bins at least `reach` wide, so that the 3 × 3 bins around a particle's bin hold every bump
  // within reach; on a periodic axis the bins tile the box.
  const int axes[2] = {0, 2};
  int nb[2];
  double l0[2], wd[2];
  for (int a = 0; a < 2; ++a) {
    const int k = axes[a];
    if (box.periodic[k]) {
      l0[a] = box.lo[k];
      nb[a] = static_cast<int>(std::clamp(std::floor(box.length(k) / reach), 1.0, 1024.0));
      wd[a] = box.length(k) / nb[a];
    } else {
      l0[a] = lo[a] - reach;
      wd[a] = reach;
      nb[a] = static_cast<int>(std::clamp(std::floor((hi[a] - lo[a] + 2 * reach) / reach) + 1.0, 1.0, 1024.0));
    }
  }
  g.nx = nb[0], g.nz = nb[1], g.lo_x = l0[0], g.lo_z = l0[1], g.width_x = wd[0], g.width_z = wd[1];
  auto bin = [&](double v, int a) {
    int q = static_cast<int>(std::clamp(std::floor((v - l0[a]) / wd[a]), -1e9, 1e9));
    if (box.periodic[axes[a]]) q = ((q % nb[a]) + nb[a]) % nb[a];
    return std::clamp(q, 0, nb[a] - 1);
  };
  std::vector<int> count(g.nx * g.nz + 1, 0);
  std::vector<int> which(c.size());
  for (std::size_t b = 0; b < c.size(); ++b) {
    which[b] = bin(c[b].x(), 0) * g.nz + bin(c[b].z(), 1);
    ++count[which[b] + 1];
  }
  g.start.assign(g.nx * g.nz + 1, 0);
  for (int q = 0; q < g.nx * g.nz; ++q) g.start[q + 1] = g.start[q] + count[q + 1];
  g.items.resize(c.size());
  std::vector<int> fill(g.start.begin(), g.start.end() - 1);
  for (std::size_t b = 0; b < c.size(); ++b) g.items[fill[which[b]]++] = static_cast<int>(b);
  return g;
}

void bump_pairs(const State& s, const Particles& p, const PeriodicBox& box, const std::vector<Vec3>& bump_centre,
                double bump_radius, double skin, const BumpGrid& g, std::vector<IndexPair>& out,
                std::vector<uint8_t>& out_img) {
  out.clear();
  out_img.clear();
  if (bump_centre.empty()) return;
  const auto x = s.pos();
  const int n = static_cast<int>(s.size());
  const double reach = p.max_radius() + bump_radius + skin;
  const bool grid_ok = g.reach >= reach && !g.empty();
  const bool per[2] = {box.periodic[0], box.periodic[2]};
  int bins[9];
  for (int i = 0; i < n; ++i) {
    if (x(1, i) > g.ymax + reach || x(1, i) < g.ymin - reach) continue;  // far from the mesh plane
    const std::size_t first = out.size();
    auto visit = [&](int b) {
      Vec3 d = bump_centre[b] - x.col(i);
      const uint8_t code = image_code(box, d);
      box.min_image(d);
      const double cut = p.radius[i] + bump_radius + skin;
      if (d.squaredNorm() < cut * cut) {
        out.push_back({i, b, pair_key(p.rank[i], static_cast<int64_t>(b))});
        out_img.push_back(code);
      }
    };
    if (!grid_ok) {
      for (int b = 0; b < static_cast<int>(bump_centre.size()); ++b) visit(b);
    } else {
      const int qa = static_cast<int>(std::clamp(std::floor((x(0, i) - g.lo_x) / g.width_x), -1e9, 1e9));
      const int qc = static_cast<int>(std::clamp(std::floor((x(2, i) - g.lo_z) / g.width_z), -1e9, 1e9));
      int m = 0;
      for (int da = -1; da <= 1; ++da)
        for (int dc = -1; dc <= 1; ++dc) {
          int a = qa + da, c = qc + dc;
          if (per[0]) a = ((a % g.nx) + g.nx) % g.nx;
          if (per[1]) c = ((c % g.nz) + g.nz) % g.nz;
          if (a < 0 || a >= g.nx || c < 0 || c >= g.nz) continue;
          const int q = a * g.nz + c;
          bool seen = false;
          for (int u = 0; u < m; ++u) seen = seen || bins[u] == q;
          if (!seen) bins[m++] = q;
        }
      for (int u = 0; u < m; ++u)
        for (int k = g.start[bins[u]]; k < g.start[bins[u] + 1]; ++k) visit(g.items[k]);
    }
    for (std::size_t a = first + 1; a < out.size(); ++a)
      for (std::size_t b = a; b > first && out[b - 1].key > out[b].key; --b) {
        std::swap(out[b - 1], out[b]);
        std::swap(out_img[b - 1], out_img[b]);
      }
  }
  sort_with_images(out, out_img);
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
        out.push_back({i, b, pair_key(p.rank[i], static_cast<int64_t>(b))});
    }
  }
  sort_by_key(out);
  return out;
}

}  // namespace sievedem
