// The law registry: every row's names round-trip through the scene names, the CVODE capability
// is the rows' kRateForm, and every normal × tangential pair of rows, through the compiled form
// the force loop uses, rebounds a head-on contact as its restitution says for the three contact
// kinds (sphere–sphere: m* = m/2, R* = R/2; sphere–bump: m* = m, R* = R·R_b/(R + R_b);
// sphere–wall: m* = m, R* = R).
#include "contact/registry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "contact/contact_law.hpp"
#include "integrate/cvode.hpp"

namespace sievedem {
namespace {

TEST(Registry, NamesRoundTrip) {
  const auto normal = normal_model_choices();
  ASSERT_EQ(normal.size(), 4u);
  for (const auto& [name, m] : normal) {
    EXPECT_EQ(parse_normal_model(name), m);
    EXPECT_EQ(to_string(m), name);
  }
  const auto tangential = tangential_model_choices();
  ASSERT_EQ(tangential.size(), 4u);
  for (const auto& [name, m] : tangential) {
    EXPECT_EQ(parse_tangential_model(name), m);
    EXPECT_EQ(to_string(m), name);
  }
  EXPECT_FALSE(parse_normal_model("Walton"));
  EXPECT_FALSE(parse_tangential_model(""));
  EXPECT_EQ(std::string(describe(NormalModel::walton_thesis_reset)), describe(NormalModel::walton));
}

// Every (normal name, tangential name) pair: the capability is the rows'; only the Walton laws
// with walton_braun or none have a rate form.
TEST(Registry, RateFormIsTheRowsCapability) {
  for (const auto& [nname, nm] : normal_model_choices())
    for (const auto& [tname, tm] : tangential_model_choices()) {
      ContactLaw law;
      law.normal_model = nm;
      law.tangential_model = tm;
      const bool walton = nm == NormalModel::walton || nm == NormalModel::walton_thesis_reset;
      const bool expected = walton && (tm == TangentialModel::none || tm == TangentialModel::walton_braun);
      EXPECT_EQ(has_rate_form(law), expected) << nname << " + " << tname;
      EXPECT_EQ(cvode_supports(law), expected) << nname << " + " << tname;
    }
}

constexpr double kDensity = 1200.0, kDiameter = 0.01, kSpeed = 0.5;

Material material_for(NormalModel nm, TangentialModel tm, double e, double m_eff) {
  Material m;
  m.name = "m";
  m.density = kDensity;
  m.normal_model = nm;
  m.tangential_model = tm;
  m.stiffness = 1.55e5;
  m.restitution = e;
  m.gamma_n = hooke_gamma_n_for_restitution(m.stiffness, e, m_eff);
  m.youngs_modulus = 1e8;
  m.poisson_ratio = 0.3;
  m.friction = 0.5;
  m.tangential_stiffness_ratio = 0.773;
  m.gamma_t = 1.0;
  m.tangential_damping_ratio = 0.5;
  return m;
}

struct Rebound {
  double restitution = 0.0;  // −v_out/v_in
  double duration = 0.0;     // s, while the normal force acts (Walton: to F2 = 0, before δ = 0)
};

// Head-on impact at kSpeed in the relative coordinate δ (m* δ̈ = −F_n), symplectic Euler with
// 20000 steps per contact; the tangential law is evaluated too (v_t = 0: it must add nothing).
template <class NL, class TL>
Rebound head_on(const ContactLaw& law, double m_eff, double r_eff, double tc_guess) {
  const double dt = tc_guess / 20000;
  ContactGeometry g;
  g.n = Vec3::UnitX();
  g.m_eff = m_eff;
  g.r_eff = r_eff;
  g.dt = dt;
  ContactHistory h;
  double delta = 0.0, v = kSpeed, t = 0.0;
  for (int k = 0; k < 1000000 && (k == 0 || delta > 0.0); ++k) {
    g.overlap = delta;
    g.v = Vec3(v, 0, 0);
    const ContactResult r = evaluate_contact_as<NL, TL>(law, g, h);
    EXPECT_EQ(r.tangential.squaredNorm(), 0.0);
    v += r.force.x() / m_eff * dt;
    delta += v * dt;
    if (r.normal_force != 0.0) t += dt;
  }
  return {-v / kSpeed, t};
}

TEST(Registry, EveryPairOfRowsReboundsAsItsRestitutionSays) {
  const double r = 0.5 * kDiameter, m = kDensity * M_PI * kDiameter * kDiameter * kDiameter / 6, rb = 0.4 * r;
  const struct {
    const char* kind;
    double m_eff, r_eff;
  } kinds[] = {{"pair", 0.5 * m, 0.5 * r}, {"bump", m, r * rb / (r + rb)}, {"wall", m, r}};
  int cases = 0;
  for_each_row([&](auto nl) {
    using NL = decltype(nl);
    for_each_row([&](auto tl) {
      using TL = decltype(tl);
      for (const auto& kind : kinds)
        for (double e : {1.0, 0.8}) {
          const Material mat = material_for(NL::kNames[0].model, TL::kNames[0].model, e, kind.m_eff);
          const ContactLaw law = mix_contact_law(mat, mat);
          const double tc = contact_duration(law, kind.m_eff);
          const HertzNormalLaw& hz = law.params<HertzNormal>();
          const double tc_guess = tc > 0 ? tc : hertz_contact_time(hz.e_eff, kind.r_eff, kind.m_eff, kSpeed);
          const Rebound out = head_on<NL, TL>(law, kind.m_eff, kind.r_eff, tc_guess);
          const std::string what = std::string(NL::kNames[0].name) + " + " + TL::kNames[0].name + " " + kind.kind +
                                   " e=" + std::to_string(e);
          if (tc > 0) {
            // The exact-duration laws give e back (Walton: √(K1/K2); hooke: exp(−β t_c)).
            EXPECT_NEAR(out.restitution, e, 1e-3) << what;
            EXPECT_NEAR(out.duration, tc, 1e-3 * tc) << what;
          } else if (e == 1.0) {
            EXPECT_NEAR(out.restitution, 1.0, 1e-3) << what;  // Tsuji's α(1) ≈ 3e-4
          } else {
            EXPECT_GT(out.restitution, 0.5) << what;  // Tsuji's fit: 0.853 for e = 0.8
            EXPECT_LT(out.restitution, 0.9) << what;
          }
          ++cases;
        }
    }, TangentialLaws{});
  }, NormalLaws{});
  EXPECT_EQ(cases, 3 * 4 * 3 * 2);
}

// The stability bound's springs: each row's linear stiffness, 0 where it grows with the overlap.
TEST(Registry, StiffnessBoundsAreTheLinearSprings) {
  Material w = material_for(NormalModel::walton, TangentialModel::walton_braun, 0.5, 1.0);
  const ContactLaw lw = mix_contact_law(w, w);
  EXPECT_EQ(normal_stiffness_bound(lw).k, lw.normal.k2);
  EXPECT_EQ(tangential_stiffness_bound(lw).k, lw.tangential.k0);
  EXPECT_EQ(loading_stiffness(lw), lw.normal.k1);
  Material hz = material_for(NormalModel::hertz, TangentialModel::mindlin, 0.5, 1.0);
  const ContactLaw lh = mix_contact_law(hz, hz);
  EXPECT_EQ(normal_stiffness_bound(lh).k, 0.0);
  EXPECT_EQ(tangential_stiffness_bound(lh).k, 0.0);
  EXPECT_EQ(loading_stiffness(lh), 0.0);
  w.friction = 0.0;  // μ = 0: no tangential law
  EXPECT_EQ(mix_contact_law(w, w).tangential_model, TangentialModel::none);
}

}  // namespace
}  // namespace sievedem
