// Contact-law composition: mixing of the peers' parameters, and evaluate_contact against
// hand-derived forces for hooke/history (LAMMPS sign conventions) and the Walton laws called directly.
#include "contact/contact_law.hpp"

#include <gtest/gtest.h>

namespace sievedem {
namespace {

Material hooke_material() {
  Material m;
  m.name = "h";
  m.density = 1000;
  m.normal_model = NormalModel::hooke;
  m.stiffness = 1000.0;
  m.gamma_n = 10.0;
  m.gamma_t = 4.0;
  m.friction = 0.5;
  m.tangential_model = TangentialModel::history;
  m.tangential_stiffness_ratio = 2.0 / 7.0;
  return m;
}

TEST(ContactLaw, HookeHistoryMixAndDampflag) {
  Material a = hooke_material();
  const ContactLaw law = mix_contact_law(a, a);
  EXPECT_EQ(law.normal_model, NormalModel::hooke);
  EXPECT_EQ(law.tangential_model, TangentialModel::history);
  EXPECT_NEAR(law.params<ShearHistoryTangential>().kt, 1000.0 * 2.0 / 7.0, 1e-12);
  EXPECT_EQ(law.params<ShearHistoryTangential>().gamma_t, 4.0);
  a.tangential_damping = false;  // dampflag = 0
  EXPECT_EQ(mix_contact_law(a, a).params<ShearHistoryTangential>().gamma_t, 0.0);
  EXPECT_NEAR(contact_duration(law, 0.5), hooke_contact_time(law.params<HookeNormal>(), 0.5), 0.0);
}

TEST(ContactLaw, HertzMindlinMix) {
  Material g;
  g.normal_model = NormalModel::hertz;
  g.youngs_modulus = 48e9;
  g.poisson_ratio = 0.2;
  g.restitution = 0.5;
  g.friction = 0.092;
  g.tangential_model = TangentialModel::mindlin;
  Material rigid = g;
  rigid.youngs_modulus = HUGE_VAL;
  const ContactLaw gg = mix_contact_law(g, g), gr = mix_contact_law(g, rigid);
  EXPECT_NEAR(gg.params<HertzNormal>().e_eff, 25e9, 1.0);
  EXPECT_NEAR(gr.params<HertzNormal>().e_eff, 50e9, 1.0);
  EXPECT_NEAR(gg.params<HertzNormal>().alpha, tsuji_alpha(0.5), 0.0);
  EXPECT_NEAR(gg.params<MindlinTangential>().k_per_a, 8 * 48e9 / 8.64, 10.0);
  EXPECT_EQ(contact_duration(gg, 1.0), 0.0);  // depends on the impact speed
}

TEST(ContactLaw, GeneralEvaluationHookeHistoryByHand) {
  // n = x, δ = 1e-3, v = (0.2, 0.1, 0), m_eff = 0.5, dt = 1e-3:
  //   F_n = 1000·1e-3 + 0.5·10·0.2 = 2 N (on i along −n);
  //   spring = −k_t·v_t·dt = −(2000/7)·1e-4 ŷ, dashpot −0.5·4·0.1 ŷ = −0.2 ŷ; |F_t| < 0.5·2.
  const ContactLaw law = mix_contact_law(hooke_material(), hooke_material());
  ContactGeometry g;
  g.n = Vec3::UnitX();
  g.overlap = 1e-3;
  g.v = Vec3(0.2, 0.1, 0);
  g.dt = 1e-3;
  g.m_eff = 0.5;
  ContactHistory h;
  const ContactResult r = evaluate_contact(law, g, h);
  EXPECT_TRUE(r.started);
  EXPECT_NEAR(r.normal_force, 2.0, 1e-14);
  EXPECT_NEAR(r.force.x(), -2.0, 1e-14);
  EXPECT_NEAR(r.force.y(), -2000.0 / 7.0 * 1e-4 - 0.2, 1e-14);
  EXPECT_NEAR(r.tangential.y(), r.force.y(), 0.0);
  g.overlap = -1e-6;  // separation clears the history
  evaluate_contact(law, g, h);
  EXPECT_FALSE(h.touching);
  EXPECT_EQ(h.tangential.force.squaredNorm(), 0.0);
}

TEST(ContactLaw, WaltonGeneralFormEqualsTheLawsCalledDirectly) {
  Material w;
  w.stiffness = 1.55e5;
  w.restitution = 0.9;
  w.friction = 0.8;
  w.tangential_stiffness_ratio = 0.773;
  const ContactLaw law = mix_contact_law(w, w);
  ContactGeometry g;
  g.n = Vec3(0, 1, 0);
  g.overlap = 2e-5;
  g.v = Vec3(0.3, -0.1, 0.2);
  g.dt = 1e-6;
  ContactHistory h1, h2;
  for (int k = 0; k < 3; ++k) {
    const ContactResult a = evaluate_contact(law, g, h1);
    const NormalResult nr = walton_normal(law.normal, g.overlap, h2.alpha_max);
    h2.alpha_max = nr.alpha_max;
    const TangentialResult tr = walton_braun(law.tangential, nr.force, g.n, g.v * g.dt, h2.tangential);
    EXPECT_EQ(a.force, Vec3(-nr.force * g.n + tr.force));
    g.overlap += 1e-6;
  }
}

}  // namespace
}  // namespace sievedem
