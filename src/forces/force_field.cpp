#include "forces/force_field.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

#if defined(SIEVEDEM_HAVE_OPENMP)
#include <omp.h>
#endif

#include "forces/contact_geometry.hpp"

namespace sievedem {

namespace {

// Carries histories from an old sorted list into a new sorted list (linear merge by key).
template <class KeyOf>
std::vector<ContactHistory> carry_histories(std::size_t n_new, KeyOf new_key, std::size_t n_old,
                                            const std::vector<uint64_t>& old_keys,
                                            const std::vector<ContactHistory>& old_hist) {
  std::vector<ContactHistory> out(n_new);
  std::size_t o = 0;
  for (std::size_t k = 0; k < n_new; ++k) {
    const uint64_t key = new_key(k);
    while (o < n_old && old_keys[o] < key) ++o;
    if (o < n_old && old_keys[o] == key) out[k] = old_hist[o];
  }
  return out;
}

// The same merge from one IndexPair list to another, into `out` (capacity kept between builds).
void carry_histories(const std::vector<IndexPair>& fresh, const std::vector<IndexPair>& old,
                     const std::vector<ContactHistory>& old_hist, std::vector<ContactHistory>& out) {
  out.assign(fresh.size(), ContactHistory{});
  std::size_t o = 0;
  for (std::size_t k = 0; k < fresh.size(); ++k) {
    const uint64_t key = fresh[k].key;
    while (o < old.size() && old[o].key < key) ++o;
    if (o < old.size() && old[o].key == key) out[k] = old_hist[o];
  }
}

// The law's view of a touching contact: the kernel's frame and the time its history advances by.
SIEVEDEM_INLINE ContactGeometry law_geometry(const ContactFrame& f, double dt) {
  ContactGeometry g;
  g.n = f.n;
  g.overlap = f.alpha;
  g.dt = dt;
  return g;
}

int thread_id() {
#if defined(SIEVEDEM_HAVE_OPENMP)
  return omp_get_thread_num();
#else
  return 0;
#endif
}

void barrier() {
#if defined(SIEVEDEM_HAVE_OPENMP)
#pragma omp barrier
#endif
}

// The contact law as the force loop sees it. FixedLaw: every contact has the registry rows NL, TL
// (every scene: it allows one contact model), so the loop is compiled for them and computes only
// the geometry they need; with one material the parameters are a local copy. AnyLaw: rows looked
// up per contact (models built in code that mix them).
template <class NL, class TL, bool kOneMaterial>
struct FixedLaw {
  static constexpr bool kTangential = TL::kActive;
  static constexpr bool kVelocity = NL::kVelocity || TL::kVelocity;
  static constexpr bool kMass = NL::kMass || TL::kMass;
  static constexpr bool kRadius = NL::kRadius || TL::kRadius;
  const ContactLaw one;
  const std::vector<ContactLaw>& table;
  const std::size_t nm;
  SIEVEDEM_INLINE const ContactLaw& get(int a, int b) const {
    if constexpr (kOneMaterial) return one;
    else return table[a * nm + b];
  }
  SIEVEDEM_INLINE ContactResult eval(const ContactLaw& law, const ContactGeometry& g, ContactHistory& h) const {
    return evaluate_contact_as<NL, TL>(law, g, h);
  }
};

struct AnyLaw {
  static constexpr bool kTangential = true, kVelocity = true, kMass = true, kRadius = true;
  const std::vector<ContactLaw>& table;
  const std::size_t nm;
  const ContactLaw& get(int a, int b) const { return table[a * nm + b]; }
  ContactResult eval(const ContactLaw& law, const ContactGeometry& g, ContactHistory& h) const {
    return evaluate_contact(law, g, h);
  }
};

}  // namespace

ForceField::ForceField(Model model, Particles particles, NeighborSettings neighbors)
    : model_(std::move(model)), particles_(std::move(particles)), settings_(neighbors) {
  if (model_.laws.empty()) model_.build_laws();
  rotation_ = model_.needs_rotation();
  skin_ = settings_.skin > 0 ? settings_.skin : 0.2 * particles_.min_radius();
  if (model_.sieve) {
    bump_centre_ = model_.sieve->centres();
    bump_radius_ = 0.5 * model_.sieve->bump_diameter;
    bump_margin_ = model_.sieve->motion.max_excursion();
  }
  wall_hist_.assign(particles_.size() * model_.walls.size(), ContactHistory{});
  if (particles_.rank.size() != particles_.id.size()) {  // built field by field: ranks as add() gives them
    particles_.rank.clear();
    for (int64_t pid : particles_.id) particles_.rank.push_back(particles_.next_rank(pid));
  }
  wall_point_.resize(model_.walls.size());
  wall_velocity_.resize(model_.walls.size());
  shifts_ = ImageShifts(model_.box);
}

void ForceField::build_lists(const State& s) {
  int build_threads = 1;
#if defined(SIEVEDEM_HAVE_OPENMP)
  // As many threads as the force loop will use (an idle OpenMP thread spins for a while after a
  // parallel region: a small scene keeps to one).
  const int n_now = static_cast<int>(s.size());
  build_threads = requested_threads_ > 0 ? requested_threads_ : std::min(omp_get_max_threads(), std::max(1, n_now / 2000));
#endif
  if (settings_.brute_force) {
    fresh_pairs_ = brute_force_pairs(s, particles_, model_.box, skin_);
    fresh_image_.resize(fresh_pairs_.size());
    const double* x = s.pos_ptr();
    for (std::size_t k = 0; k < fresh_pairs_.size(); ++k)
      fresh_image_[k] = image_code(model_.box, load3(x, fresh_pairs_[k].j) - load3(x, fresh_pairs_[k].i));
  } else {
    cell_list_pairs(s, particles_, model_.box, skin_, fresh_pairs_, fresh_image_, cell_work_, build_threads);
  }
  carry_histories(fresh_pairs_, pairs_, pair_hist_, carried_);
  pair_hist_.swap(carried_);
  pairs_.swap(fresh_pairs_);
  pair_image_.swap(fresh_image_);
  if (!bump_centre_.empty()) {
    const double bump_skin = skin_ + bump_margin_;
    const double reach = particles_.max_radius() + bump_radius_ + bump_skin;
    if (bump_grid_.reach < reach) bump_grid_ = make_bump_grid(model_.box, bump_centre_, reach);
    bump_pairs(s, particles_, model_.box, bump_centre_, bump_radius_, bump_skin, bump_grid_, fresh_pairs_,
               fresh_image_);
    carry_histories(fresh_pairs_, bump_pairs_, bump_hist_, carried_);
    bump_hist_.swap(carried_);
    bump_pairs_.swap(fresh_pairs_);
    bump_image_.swap(fresh_image_);
  }
  plan_threads(static_cast<int>(s.size()));
  mark_touching();
}

// The force loop's marks (pair_was_, bump_was_): 1 where a contact may hold a history or a slot
// value from the last evaluation. After a build or a restore, every history that says touching
// (the slots are cleared: a slot is written afresh by every touching evaluation).
void ForceField::mark_touching() {
  pair_was_.resize(pairs_.size());
  for (std::size_t k = 0; k < pairs_.size(); ++k) pair_was_[k] = pair_hist_[k].touching ? 1 : 0;
  bump_was_.resize(bump_pairs_.size());
  for (std::size_t k = 0; k < bump_pairs_.size(); ++k) bump_was_[k] = bump_hist_[k].touching ? 1 : 0;
  std::fill(slots_.value.begin(), slots_.value.end(), 0.0);
}

// The threads' shares: contiguous runs of the pair list (cut where the first particle changes,
// so that a particle's pairs stay with one thread), and of the bump list (cut likewise: a
// particle's bumps never straddle two threads). A particle belongs to the thread whose run first
// holds it as a pair's first member (else to the thread of its index range); a thread leaves the
// force on a particle it does not own in a slot, and the owner adds its slots after a barrier in
// slot order. Nothing here depends on timing: the same thread count gives the same sums.
void ForceField::plan_threads(int n) {
  int T = 1;
#if defined(SIEVEDEM_HAVE_OPENMP)
  T = requested_threads_ > 0 ? requested_threads_ : std::min(omp_get_max_threads(), std::max(1, n / 2000));
#endif
  T = std::max(1, std::min(T, std::max(1, n)));
  threads_ = T;
  thread_stats_.resize(T);
  auto cut = [&](const std::vector<IndexPair>& list, std::vector<std::size_t>& chunk) {
    chunk.assign(T + 1, list.size());
    chunk[0] = 0;
    for (int t = 1; t < T; ++t) {
      std::size_t b = std::max(chunk[t - 1], list.size() * t / T);
      while (b > chunk[t - 1] && b < list.size() && list[b].i == list[b - 1].i) ++b;
      chunk[t] = b;
    }
  };
  cut(pairs_, pair_chunk_);
  cut(bump_pairs_, bump_chunk_);
  ContactSlots& sl = slots_;
  sl.incoming_slot.resize(T);
  sl.incoming_particle.resize(T);
  for (int t = 0; t < T; ++t) sl.incoming_slot[t].clear(), sl.incoming_particle[t].clear();
  if (T == 1) {
    sl.slot_j.clear(), sl.value.clear();
    return;
  }
  std::vector<int> owner(n, -1);
  for (int t = 0; t < T; ++t)
    for (std::size_t k = pair_chunk_[t]; k < pair_chunk_[t + 1]; ++k)
      if (owner[pairs_[k].i] < 0) owner[pairs_[k].i] = t;
  for (int p = 0; p < n; ++p)
    if (owner[p] < 0) owner[p] = static_cast<int>(int64_t(p) * T / n);
  sl.slot_j.assign(pairs_.size(), -1);
  int32_t slots = 0;
  for (int t = 0; t < T; ++t)
    for (std::size_t k = pair_chunk_[t]; k < pair_chunk_[t + 1]; ++k) {
      // The first particle's run never straddles two threads, so it is always the thread's own.
      const int p = pairs_[k].j;
      if (owner[p] == t) continue;
      sl.slot_j[k] = slots;
      sl.incoming_slot[owner[p]].push_back(slots);
      sl.incoming_particle[owner[p]].push_back(p);
      ++slots;
    }
  sl.value.assign(6 * static_cast<std::size_t>(slots), 0.0);
}

void ForceField::rebuild_neighbors(State& s, double t) {
  const int n = static_cast<int>(s.size());
  for (int i = 0; i < n; ++i) model_.box.wrap(s.pos_ptr() + 3 * i);
  build_lists(s);
  x_at_build_.assign(s.pos_ptr(), s.pos_ptr() + 3 * n);
  last_build_t_ = t;
  ++rebuilds_;
}

namespace {

// Spreads the low 21 bits of v to every third bit (Morton interleave).
uint64_t spread3(uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffull;
  v = (v | v << 16) & 0x1f0000ff0000ffull;
  v = (v | v << 8) & 0x100f00f00f00f00full;
  v = (v | v << 4) & 0x10c30c30c30c30c3ull;
  v = (v | v << 2) & 0x1249249249249249ull;
  return v;
}

}  // namespace

// Reorders the particles along a Morton (Z-order) curve of cells of one largest diameter plus
// the skin, ties in the present order, so that a particle's partners lie near it in memory:
// a bed mixed by its motion (or fed in id order) otherwise loads most partners from far apart
// (issue 15, item 1; LAMMPS's atom_modify sort does the same with bins of half the cutoff).
// Histories are carried by the new ranks (the new indices): a pair whose bodies change order
// is seen from the other body (ContactHistory::swap_bodies). Only touching histories carry
// anything; the others are cleared ones.
void ForceField::sort_particles(State& s) {
  const int n = static_cast<int>(s.size());
  if (n < 2) return;
  const double* x = s.pos_ptr();
  const double cell = 2.0 * particles_.max_radius() + skin_;
  double lo[3];
  for (int k = 0; k < 3; ++k) {
    lo[k] = x[k];
    for (int i = 1; i < n; ++i) lo[k] = std::min(lo[k], x[3 * i + k]);
  }
  std::vector<std::pair<uint64_t, int>> key(n);
  for (int i = 0; i < n; ++i) {
    uint64_t code = 0;
    for (int k = 0; k < 3; ++k) {
      const double c = std::clamp(std::floor((x[3 * i + k] - lo[k]) / cell), 0.0, double(0x1fffff));
      code |= spread3(static_cast<uint64_t>(c)) << k;
    }
    key[i] = {code, i};
  }
  std::sort(key.begin(), key.end());
  sort_order_.resize(n);
  bool same = true;
  for (int k = 0; k < n; ++k) sort_order_[k] = key[k].second, same = same && key[k].second == k;
  if (same) return;
  sort_inverse_.resize(n);
  for (int k = 0; k < n; ++k) sort_inverse_[sort_order_[k]] = k;

  s.permute(sort_order_);
  particles_.permute(sort_order_);
  const std::size_t nw = model_.walls.size();
  if (nw > 0) {
    std::vector<ContactHistory> w(wall_hist_.size());
    for (int k = 0; k < n; ++k)
      std::copy_n(wall_hist_.begin() + sort_order_[k] * nw, nw, w.begin() + k * nw);
    wall_hist_.swap(w);
  }
  // The lists as the build will carry them from: touching entries, new indices, by new key.
  auto renumber_list = [&](std::vector<IndexPair>& list, std::vector<ContactHistory>& hist, bool pairs) {
    std::vector<std::pair<IndexPair, ContactHistory>> kept;
    for (std::size_t k = 0; k < list.size(); ++k) {
      if (!hist[k].touching) continue;
      int a = sort_inverse_[list[k].i], b = pairs ? sort_inverse_[list[k].j] : list[k].j;
      ContactHistory h = hist[k];
      if (pairs && a > b) std::swap(a, b), h.swap_bodies();
      kept.push_back({IndexPair{a, b, pair_key(a, b)}, h});
    }
    std::sort(kept.begin(), kept.end(), [](const auto& p, const auto& q) { return p.first.key < q.first.key; });
    list.resize(kept.size());
    hist.resize(kept.size());
    for (std::size_t k = 0; k < kept.size(); ++k) list[k] = kept[k].first, hist[k] = kept[k].second;
  };
  renumber_list(pairs_, pair_hist_, true);
  renumber_list(bump_pairs_, bump_hist_, false);
  ++sorts_;
}

void ForceField::reorder(Forces& f) const {
  for (auto* v : {&f.force, &f.torque}) {
    if (v->size() != 3 * sort_order_.size()) continue;
    std::vector<double> out(v->size());
    for (std::size_t k = 0; k < sort_order_.size(); ++k)
      for (int c = 0; c < 3; ++c) out[3 * k + c] = (*v)[3 * sort_order_[k] + c];
    v->swap(out);
  }
}

void ForceField::renumber(EvaluationStats& st) const {
  auto to = [&](int i) { return i >= 0 && i < static_cast<int>(sort_inverse_.size()) ? sort_inverse_[i] : i; };
  for (ContactEvent& e : st.started) {
    e.i = to(e.i);
    if (e.kind == ContactEvent::pair) e.j = to(e.j);
  }
  st.max_overlap_particle = to(st.max_overlap_particle);
  for (int kind = 0; kind < 3; ++kind) {
    st.overlap[kind].particle = to(st.overlap[kind].particle);
    if (kind == ContactEvent::pair) st.overlap[kind].partner = to(st.overlap[kind].partner);
  }
}

void ForceField::restore_neighbors(const State& s, const std::vector<double>& x_at_build, double t_build) {
  State at_build = s;
  std::copy(x_at_build.begin(), x_at_build.end(), at_build.pos_ptr());
  build_lists(at_build);
  x_at_build_ = x_at_build;
  last_build_t_ = t_build;
}

void ForceField::set_radii(State& s, const std::vector<double>& radius, double t) {
  particles_.radius = radius;
  rebuild_neighbors(s, t);
}

bool ForceField::maintain_neighbors(State& s, double t, double dt) {
  const int n = static_cast<int>(s.size());
  if (x_at_build_.size() != static_cast<std::size_t>(3 * n)) {
    rebuild_neighbors(s, t);
    return true;
  }
  bool rebuild = false;
  if (settings_.rule == NeighborRule::safe) {
    // Displacements since the build, Δ_i, are measured against references that move no contact
    // closer (issue 15, item 2: a bed shaken as a whole keeps its lists).
    // Pairs: a common translation c changes no pair distance, and |Δ_i − Δ_j| ≤ |Δ_i − c| +
    // |Δ_j − c| ≤ a1 + a2, the two largest |Δ_k − c|; the pair list (gap < skin at the build)
    // holds while a1 + a2 ≤ skin (one fast sphere among slow ones may use most of the skin, as a
    // sphere falling through the mesh does). c = the bed's mean Δ.
    // Bumps: listed against their rest centres c_b with skin + M, M ≥ |u(t)| the mesh's largest
    // excursion; an unlisted sphere has |x_i(t_b) − c_b| ≥ R_i + r_b + skin + M, and
    // |x_i(t_b) − c_b| ≤ |x_i(t) − c_b − u(t)| + |Δ_i − u(t)|, so it cannot touch while
    // |Δ_i − u(t)| ≤ skin + M (a sphere riding on the mesh has |Δ_i − u(t)| = |u(t_b)| ≤ M).
    // c depends on the state and the build positions only (a restarted run decides as an
    // uninterrupted one): a first pass sums Δ, a second takes the maxima.
    const double* x = s.pos_ptr();
    const double* x0 = x_at_build_.data();
    // Small beds scan on one thread (a parallel region costs more than 2000 spheres' scan).
    const int T = std::min(threads_ > 1 && n >= 4000 ? threads_ : 1, 64);
    const bool check_bumps = !bump_centre_.empty();
    const Vec3 u = check_bumps ? model_.sieve->motion.displacement(t) : Vec3::Zero();
    // Per share (fixed, summed in order: the same thread count, the same bits): the sum of Δ, the
    // two largest |Δ_i − c|², the largest |Δ_i − u|².
    struct Scan {
      double sum[3] = {0, 0, 0};
      double a1 = 0, a2 = 0, b = 0;
    } scan[64];
    double c[3] = {0, 0, 0};
    auto share_sum = [&](int t) {
      const int i0 = static_cast<int>(int64_t(n) * t / T), i1 = static_cast<int>(int64_t(n) * (t + 1) / T);
      double sx = 0, sy = 0, sz = 0;
      for (int i = i0; i < i1; ++i) sx += x[3 * i] - x0[3 * i], sy += x[3 * i + 1] - x0[3 * i + 1], sz += x[3 * i + 2] - x0[3 * i + 2];
      scan[t].sum[0] = sx, scan[t].sum[1] = sy, scan[t].sum[2] = sz;
    };
    auto mean = [&] {
      for (int q = 0; q < T; ++q)
        for (int k = 0; k < 3; ++k) c[k] += scan[q].sum[k];
      for (int k = 0; k < 3; ++k) c[k] = n > 0 ? c[k] / n : 0.0;
    };
    auto share_scan = [&](int t) {
      const int i0 = static_cast<int>(int64_t(n) * t / T), i1 = static_cast<int>(int64_t(n) * (t + 1) / T);
      double a1 = 0, a2 = 0, bmax = 0;
      for (int i = i0; i < i1; ++i) {
        const double dx = x[3 * i] - x0[3 * i], dy = x[3 * i + 1] - x0[3 * i + 1], dz = x[3 * i + 2] - x0[3 * i + 2];
        const double px = dx - c[0], py = dy - c[1], pz = dz - c[2];
        const double q = px * px + py * py + pz * pz;
        if (q > a2) {  // rare once the first spheres are seen
          if (q > a1) a2 = a1, a1 = q;
          else a2 = q;
        }
        const double bx = dx - u[0], by = dy - u[1], bz = dz - u[2];
        bmax = std::max(bmax, bx * bx + by * by + bz * bz);
      }
      scan[t].a1 = a1, scan[t].a2 = a2, scan[t].b = bmax;
    };
#if defined(SIEVEDEM_HAVE_OPENMP)
    if (T > 1) {
#pragma omp parallel num_threads(T)
      {
        const int t = omp_get_thread_num();
        share_sum(t);
#pragma omp barrier
#pragma omp single
        mean();
        share_scan(t);
      }
    } else
#endif
    {
      share_sum(0);
      mean();
      share_scan(0);
    }
    // The two largest over the shares (max is exact: the answer does not depend on the threads).
    double a1 = 0, a2 = 0, bmax = 0;
    for (int q = 0; q < T; ++q) {
      for (double v : {scan[q].a1, scan[q].a2})
        if (v > a2) {
          if (v > a1) a2 = a1, a1 = v;
          else a2 = v;
        }
      bmax = std::max(bmax, scan[q].b);
    }
    if (check_bumps) rebuild = bmax > (skin_ + bump_margin_) * (skin_ + bump_margin_);
    rebuild = rebuild || std::sqrt(a1) + std::sqrt(a2) > skin_;
  } else {
    // Thesis eq. 2-6-4: dtup = search/(2·vmax), vmax the rms deviatoric speed, at most 200·dt.
    // Not safe: the fastest particle outruns the rms one; kept to measure what it costs.
    const auto v = s.vel();
    double vmax = 0.0;
    if (n > 0) {
      const Vec3 mean = v.rowwise().mean();
      vmax = std::sqrt((v.colwise() - mean).squaredNorm() / n);
    }
    const double dtup = std::min(vmax > 0 ? skin_ / (2.0 * vmax) : HUGE_VAL, 200.0 * dt);
    rebuild = t - last_build_t_ >= dtup * (1.0 - 1e-12);
  }
  if (rebuild) {
    // The first rebuild of a run (its last build the one at t = 0) and the first after each
    // multiple of the interval: decided from t and the last build's time only.
    if (sort_interval_ > 0 && (last_build_t_ <= 0 || std::floor(t / sort_interval_) > std::floor(last_build_t_ / sort_interval_)))
      sort_particles(s);
    rebuild_neighbors(s, t);
  }
  return rebuild;
}

// r's sign, exponent and top two mantissa bits, as one integer: monotone in r ≥ 0 (IEEE 754),
// one step per quarter of an octave.
namespace {
constexpr uint64_t kQuarterShift = 50;                                  // 52 mantissa bits − 2
constexpr uint64_t kLowestQuarter = uint64_t(1023 - 26) << 2;           // 2^-26
}  // namespace

int OverlapKindStats::bin(double r) {
  if (!(r >= 0x1p-26)) return 0;
  uint64_t bits;
  std::memcpy(&bits, &r, sizeof bits);
  const uint64_t q = (bits >> kQuarterShift) - kLowestQuarter;
  return static_cast<int>(std::min<uint64_t>(q + 1, kBins - 1));
}

double OverlapKindStats::upper_edge(int b) {
  if (b <= 0) return 0x1p-26;
  if (b >= kBins - 1) return HUGE_VAL;
  const uint64_t bits = (kLowestQuarter + static_cast<uint64_t>(b)) << kQuarterShift;
  double r;
  std::memcpy(&r, &bits, sizeof r);
  return r;
}

void ForceField::evaluate(double t, double t_mid, double dt_inc, const State& s, Forces& out,
                        EvaluationStats* stats) {
  const std::vector<ContactLaw>& laws = model_.laws;
  const std::size_t nm = model_.materials.size();
  bool uniform = true;
  for (const ContactLaw& l : laws)
    uniform = uniform && l.normal_model == laws[0].normal_model && l.tangential_model == laws[0].tangential_model;
  if (laws.empty() || !uniform) {
    evaluate_with(AnyLaw{laws, nm}, t, t_mid, dt_inc, s, out, stats);
    return;
  }
  dispatch_contact_law(laws[0], [&](auto nl, auto tl) {
    using NL = decltype(nl);
    using TL = decltype(tl);
    if (laws.size() == 1) evaluate_with(FixedLaw<NL, TL, true>{laws[0], laws, nm}, t, t_mid, dt_inc, s, out, stats);
    else evaluate_with(FixedLaw<NL, TL, false>{laws[0], laws, nm}, t, t_mid, dt_inc, s, out, stats);
  });
}

// One evaluation: sphere–sphere pairs (half list: each pair once, equal and opposite forces),
// then the slots other threads left, sphere–bump contacts (the sieve mesh: fixed spheres moving
// with the floor), sphere–plane contacts and gravity. A thread's work is fixed by the plan of the
// last build; with one thread the loop adds in exactly this order.
template <class Law>
void ForceField::evaluate_with(const Law& L, double t, double t_mid, double dt_inc, const State& s, Forces& out,
                             EvaluationStats* stats) {
  const int n = static_cast<int>(s.size());
  if (static_cast<int>(thread_stats_.size()) != threads_ || (threads_ > 1 && slots_.slot_j.size() != pairs_.size()))
    plan_threads(n);
  if (pair_was_.size() != pairs_.size() || bump_was_.size() != bump_pairs_.size()) mark_touching();
  const int T = threads_;
  out.force.resize(3 * static_cast<std::size_t>(n));
  out.torque.resize(3 * static_cast<std::size_t>(n));
  double* F = out.force.data();
  double* Tq = out.torque.data();
  const double* x = s.pos_ptr();
  const double* v = s.vel_ptr();
  const double* w = s.omega_ptr();
  const double* R = particles_.radius.data();
  const double* mass = particles_.mass.data();
  const int* mat = particles_.material.data();
  const bool rot = Law::kTangential && rotation_;
  const bool want = stats != nullptr;
  const int nw = static_cast<int>(model_.walls.size());
  const bool bumps = !bump_pairs_.empty();
  Vec3 bump_u = Vec3::Zero(), bump_v = Vec3::Zero();
  int bump_material = 0;
  if (bumps) {
    bump_u = model_.sieve->motion.displacement(t);
    bump_v = model_.sieve->motion.velocity(t_mid);
    bump_material = model_.sieve->material;
  }

  for (int wi = 0; wi < nw; ++wi) {
    wall_point_[wi] = model_.walls[wi].point + model_.walls[wi].motion.displacement(t);
    wall_velocity_[wi] = model_.walls[wi].motion.velocity(t_mid);
  }

  auto note = [&](ThreadStats& st, int phase, const ContactResult& r, double alpha, double d, ContactEvent ev) {
    if (r.started) st.started[phase].push_back(ev);
    ++st.contacts;
    st.elastic_energy += r.elastic_energy;
    st.overlap[phase].add(alpha / d, ev.i, ev.j);
  };

  auto body = [&](int tid) {
    ThreadStats& st = thread_stats_[tid];
    for (auto& e : st.started) e.clear();
    st.elastic_energy = 0.0, st.contacts = 0;
    if (want)
      for (auto& o : st.overlap) o.clear();
    const int i0 = static_cast<int>(int64_t(n) * tid / T), i1 = static_cast<int>(int64_t(n) * (tid + 1) / T);
    std::fill(F + 3 * i0, F + 3 * i1, 0.0);
    std::fill(Tq + 3 * i0, Tq + 3 * i1, 0.0);
    if (T > 1) barrier();

    // Sphere–sphere (the thread's share of the half list), in two passes: most listed pairs are
    // within the skin but not touching.
    const int32_t* slot_j = T > 1 ? slots_.slot_j.data() : nullptr;
    double* slot_value = T > 1 ? slots_.value.data() : nullptr;
    const IndexPair* pr = pairs_.data();
    const uint8_t* img = pair_image_.data();
    const double* shift = shifts_.shift[0].data();
    ContactHistory* hist = pair_hist_.data();
    uint8_t* was = pair_was_.data();
    const std::size_t k0 = pair_chunk_[tid], k_end = pair_chunk_[tid + 1];
    // Blocks of kBlock listed pairs, each in two passes, so that pass 2 finds in cache what pass 1
    // loaded (one pass over the whole list first lost that on a 10⁴-sphere bed).
    // Pass 1, the cheap test for every listed pair: d = x_j − x_i + s and |d|² in the same
    // operations and order as separation() and Eigen's squaredNorm() (so the same bits decide),
    // no branches; kept are the touching pairs and those that touched at the last evaluation
    // (their histories and slots are reset in pass 2, exactly as the one-pass loop did: a pair
    // left out is one that neither touches nor touched, whose history and slot are already clear).
    // Pass 2, the law for the kept pairs, by runs with the same first particle i (the list is
    // sorted by key, so each particle's run is contiguous and, the plan never cutting a run, one
    // thread's; a run may span blocks): i's state is loaded once and its force and torque summed
    // in registers, added in list order as before (a run with nothing kept would add +0: skipping
    // it changes no bit). The partner j may belong to another thread: then its share goes to the
    // pair's slot.
    constexpr std::size_t kBlock = 256;
    std::vector<uint32_t>& touch = st.touch;
    if (touch.size() < kBlock) touch.resize(kBlock);
    uint32_t* buf = touch.data();
    int i = -1;
    Vec3 xi = Vec3::Zero(), vi = Vec3::Zero(), wi = Vec3::Zero(), fi = Vec3::Zero(), ti = Vec3::Zero();
    double Ri = 0.0;
    for (std::size_t kb = k0; kb < k_end; kb += kBlock) {
      const std::size_t kb_end = std::min(k_end, kb + kBlock);
      std::size_t m = 0;
      for (std::size_t k = kb; k < kb_end; ++k) {
        const int a = pr[k].i, j = pr[k].j;
        const double* s3 = shift + 3 * img[k];
        const double dx = x[3 * j] - x[3 * a] + s3[0], dy = x[3 * j + 1] - x[3 * a + 1] + s3[1],
                     dz = x[3 * j + 2] - x[3 * a + 2] + s3[2];
        const double dist2 = dx * dx + dy * dy + dz * dz;
        const double rsum = R[a] + R[j];
        buf[m] = static_cast<uint32_t>(k);
        m += static_cast<std::size_t>((dist2 < rsum * rsum) | (was[k] != 0));
      }
      for (std::size_t q = 0; q < m; ++q) {
        const std::size_t k = buf[q];
        // The kept pairs reach their partners' arrays and their histories at strides no hardware
        // prefetcher follows; on a bed larger than the caches, asking six pairs ahead hides part
        // of that latency (twelve ahead was slower).
        if (q + 6 < m) {
          const std::size_t kp = buf[q + 6];
          const int jp = pr[kp].j;
          __builtin_prefetch(&hist[kp], 1);
          __builtin_prefetch(v + 3 * jp);
          __builtin_prefetch(w + 3 * jp);
          __builtin_prefetch(F + 3 * jp, 1);
          __builtin_prefetch(Tq + 3 * jp, 1);
        }
        if (pr[k].i != i) {
          if (i >= 0) {
            add3(F, i, fi);
            if (rot) add3(Tq, i, Ri * ti);
          }
          i = pr[k].i;
          xi = load3(x, i);
          Ri = R[i];
          if constexpr (Law::kVelocity) {
            vi = load3(v, i);
            if (rot) wi = Ri * load3(w, i);
          }
          fi = Vec3::Zero(), ti = Vec3::Zero();
        }
        const int j = pr[k].j;
        const Vec3& sh = shifts_[img[k]];
        const Vec3 d = separation(load3(x, j), xi, sh);
        const double dist2 = d.squaredNorm();
        const double rsum = Ri + R[j];
        ContactHistory& h = hist[k];
        if (dist2 >= rsum * rsum) {
          was[k] = 0;
          if (h.touching) h = ContactHistory{};
          if (slot_j != nullptr && slot_j[k] >= 0) std::fill_n(slot_value + 6 * static_cast<std::size_t>(slot_j[k]), 6, 0.0);
          continue;
        }
        was[k] = 1;
        ContactGeometry g = law_geometry(sphere_frame(d, dist2, rsum), dt_inc);
        const ContactLaw& law = L.get(mat[i], mat[j]);
        if constexpr (Law::kVelocity) {
          g.v = vi - load3(v, j);
          if (rot) add_rolling(g.v, wi + R[j] * load3(w, j), g.n);
        }
        if constexpr (Law::kMass) g.m_eff = mass[i] * mass[j] / (mass[i] + mass[j]);
        if constexpr (Law::kRadius) g.r_eff = Ri * R[j] / rsum;
        const ContactResult r = L.eval(law, g, h);
        fi += r.force;
        Vec3 tq = Vec3::Zero();
        if (rot) {
          tq = cross(g.n, r.tangential);
          ti += tq;
        }
        if (slot_j == nullptr || slot_j[k] < 0) {
          add3(F, j, -r.force);
          if (rot) add3(Tq, j, R[j] * tq);
        } else {
          double* sv = slot_value + 6 * static_cast<std::size_t>(slot_j[k]);
          const Vec3 tj = R[j] * tq;
          sv[0] = -r.force[0], sv[1] = -r.force[1], sv[2] = -r.force[2];
          sv[3] = tj[0], sv[4] = tj[1], sv[5] = tj[2];
        }
        if (want) note(st, 0, r, g.overlap, 2 * std::min(Ri, R[j]), {ContactEvent::pair, i, j});
      }
    }
    if (i >= 0) {
      add3(F, i, fi);
      if (rot) add3(Tq, i, Ri * ti);
    }
    if (T > 1) {
      barrier();
      const auto& in_slot = slots_.incoming_slot[tid];
      const auto& in_particle = slots_.incoming_particle[tid];
      for (std::size_t q = 0; q < in_slot.size(); ++q) {
        const double* d = slot_value + 6 * static_cast<std::size_t>(in_slot[q]);
        const int p = in_particle[q];
        F[3 * p] += d[0], F[3 * p + 1] += d[1], F[3 * p + 2] += d[2];
        if (rot) Tq[3 * p] += d[3], Tq[3 * p + 1] += d[4], Tq[3 * p + 2] += d[5];
      }
      if (bumps || nw > 0 || model_.gravity) barrier();
    }

    // Sphere–bump, in the same two passes (pass 1: c = c_b + u, d = c − x_i + s as in pass 2).
    if (bumps) {
      const IndexPair* bp = bump_pairs_.data();
      const uint8_t* bimg = bump_image_.data();
      const double* shift = shifts_.shift[0].data();
      const double* bc = bump_centre_[0].data();
      ContactHistory* bh = bump_hist_.data();
      uint8_t* bwas = bump_was_.data();
      const double rb = bump_radius_;
      const double u0 = bump_u[0], u1 = bump_u[1], u2 = bump_u[2];
      const std::size_t b0 = bump_chunk_[tid], b_end = bump_chunk_[tid + 1];
      constexpr std::size_t kBlock = 256;  // as for the pairs: pass 2 in the cache pass 1 filled
      std::vector<uint32_t>& touch = st.touch;
      if (touch.size() < kBlock) touch.resize(kBlock);
      uint32_t* buf = touch.data();
      for (std::size_t kb = b0; kb < b_end; kb += kBlock) {
        const std::size_t kb_end = std::min(b_end, kb + kBlock);
        std::size_t m = 0;
        for (std::size_t k = kb; k < kb_end; ++k) {
          const int i = bp[k].i, b = bp[k].j;
          const double* s3 = shift + 3 * bimg[k];
          const double dx = (bc[3 * b] + u0) - x[3 * i] + s3[0], dy = (bc[3 * b + 1] + u1) - x[3 * i + 1] + s3[1],
                       dz = (bc[3 * b + 2] + u2) - x[3 * i + 2] + s3[2];
          const double dist2 = dx * dx + dy * dy + dz * dz;
          const double rsum = R[i] + rb;
          buf[m] = static_cast<uint32_t>(k);
          m += static_cast<std::size_t>((dist2 < rsum * rsum) | (bwas[k] != 0));
        }
        for (std::size_t q = 0; q < m; ++q) {
          const std::size_t k = buf[q];
          const int i = bp[k].i, b = bp[k].j;
          const Vec3& sh = shifts_[bimg[k]];
          const Vec3 c = bump_centre_[b] + bump_u;
          const Vec3 d = separation(c, load3(x, i), sh);
          const double rsum = R[i] + rb;
          const double dist2 = d.squaredNorm();
          ContactHistory& h = bh[k];
          if (dist2 >= rsum * rsum) {
            bwas[k] = 0;
            if (h.touching) h = ContactHistory{};
            continue;
          }
          bwas[k] = 1;
          ContactGeometry g = law_geometry(sphere_frame(d, dist2, rsum), dt_inc);
          const ContactLaw& law = L.get(mat[i], bump_material);
          if constexpr (Law::kVelocity) {
            g.v = load3(v, i) - bump_v;
            if (rot) add_rolling(g.v, R[i], load3(w, i), g.n);
          }
          if constexpr (Law::kMass) g.m_eff = mass[i];
          if constexpr (Law::kRadius) g.r_eff = R[i] * rb / rsum;
          const ContactResult r = L.eval(law, g, h);
          add3(F, i, r.force);
          if (rot) add3(Tq, i, R[i] * cross(g.n, r.tangential));
          // The flowing sphere's diameter: the watchdog's limit is a fraction of the bed's spheres,
          // not of the 3.34 mm bumps (issue 14).
          if (want) note(st, 1, r, g.overlap, 2 * R[i], {ContactEvent::bump, i, b});
        }
      }
      if (T > 1 && (nw > 0 || model_.gravity)) barrier();
    }

    // Sphere–plane contacts, then gravity, particle by particle.
    if (nw > 0 || model_.gravity) {
      const Vec3 g0 = model_.gravity ? *model_.gravity : Vec3::Zero();
      for (int i = i0; i < i1; ++i) {
        for (int wi = 0; wi < nw; ++wi) {
          const PlaneWall& wall = model_.walls[wi];
          const Vec3& p0 = wall_point_[wi];
          ContactHistory& h = wall_hist_[static_cast<std::size_t>(i) * nw + wi];
          const ContactFrame f = plane_frame(load3(x, i), R[i], p0, wall.normal);
          if (f.alpha <= 0) {
            if (h.touching) h = ContactHistory{};
            continue;
          }
          ContactGeometry g = law_geometry(f, dt_inc);
          const ContactLaw& law = L.get(mat[i], wall.material);
          if constexpr (Law::kVelocity) {
            g.v = load3(v, i) - wall_velocity_[wi];
            if (rot) add_rolling(g.v, R[i], load3(w, i), g.n);
          }
          if constexpr (Law::kMass) g.m_eff = mass[i];
          if constexpr (Law::kRadius) g.r_eff = R[i];
          const ContactResult r = L.eval(law, g, h);
          add3(F, i, r.force);
          if (rot) add3(Tq, i, R[i] * cross(g.n, r.tangential));
          if (want) note(st, 2, r, f.alpha, 2 * R[i], {ContactEvent::wall, i, wi});
        }
        if (model_.gravity) add3(F, i, mass[i] * g0);
      }
    }
  };

  if (T == 1) {
    body(0);
  } else {
#if defined(SIEVEDEM_HAVE_OPENMP)
#pragma omp parallel num_threads(T)
    body(thread_id());
#else
    body(0);
#endif
  }

  if (stats) {
    stats->started.clear();
    for (int phase = 0; phase < 3; ++phase)
      for (int tid = 0; tid < T; ++tid)
        stats->started.insert(stats->started.end(), thread_stats_[tid].started[phase].begin(),
                              thread_stats_[tid].started[phase].end());
    stats->elastic_energy = 0.0;
    stats->contacts = 0;
    stats->max_overlap_ratio = 0.0;
    stats->max_overlap_particle = -1;
    for (auto& o : stats->overlap) o.clear();
    for (int tid = 0; tid < T; ++tid) {
      const ThreadStats& st = thread_stats_[tid];
      stats->elastic_energy += st.elastic_energy;
      stats->contacts += st.contacts;
      for (int kind = 0; kind < 3; ++kind) {
        const OverlapKindStats& a = st.overlap[kind];
        OverlapKindStats& o = stats->overlap[kind];
        if (a.max_ratio > o.max_ratio) o.max_ratio = a.max_ratio, o.particle = a.particle, o.partner = a.partner;
        for (int b = 0; b < OverlapKindStats::kBins; ++b) o.histogram[b] += a.histogram[b];
      }
    }
    for (const auto& o : stats->overlap)
      if (o.max_ratio > stats->max_overlap_ratio) stats->max_overlap_ratio = o.max_ratio, stats->max_overlap_particle = o.particle;
  }
}

void ForceField::remove_particle(State& s, std::size_t k) {
  const std::size_t nw = model_.walls.size();
  if (nw > 0) wall_hist_.erase(wall_hist_.begin() + k * nw, wall_hist_.begin() + (k + 1) * nw);
  s.remove(k);
  particles_.remove(k);
  // Indices above k shift down; keys (ids) do not, so a rebuild carries every history over.
  rebuild_neighbors(s, last_build_t_);
}

void ForceField::add_particle(State& s, int64_t id, int material, double diameter, const Vec3& x, const Vec3& v) {
  wall_hist_.resize(wall_hist_.size() + model_.walls.size());
  s.append(x, v, Vec3::Zero());
  particles_.add(id, material, diameter, model_.materials[material].density);
  rebuild_neighbors(s, last_build_t_);
}

void ForceField::restore_histories(const std::vector<uint64_t>& pk, const std::vector<ContactHistory>& ph,
                                 const std::vector<uint64_t>& bk, const std::vector<ContactHistory>& bh,
                                 const std::vector<ContactHistory>& wh) {
  pair_hist_ = carry_histories(
      pairs_.size(), [&](std::size_t k) { return pairs_[k].key; }, pk.size(), pk, ph);
  bump_hist_ = carry_histories(
      bump_pairs_.size(), [&](std::size_t k) { return bump_pairs_[k].key; }, bk.size(), bk, bh);
  if (wh.size() == wall_hist_.size()) wall_hist_ = wh;
  mark_touching();
}

double kinetic_energy(const State& s, const Particles& p) {
  double e = 0;
  const auto v = s.vel();
  for (std::size_t i = 0; i < s.size(); ++i) e += 0.5 * p.mass[i] * v.col(i).squaredNorm();
  return e;
}

double rotational_energy(const State& s, const Particles& p) {
  double e = 0;
  const auto w = s.omega();
  for (std::size_t i = 0; i < s.size(); ++i) e += 0.5 / p.inv_inertia[i] * w.col(i).squaredNorm();
  return e;
}

}  // namespace sievedem
