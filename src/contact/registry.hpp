// The contact laws: one row per law, each a type declared in its own file (contact/normal_*.hpp,
// contact/tangential_*.hpp) on a LawRow base (contact/contact.hpp) that gives
//   Params, Model     its parameters (a struct of its own) and its family's enum
//   kVelocity, kMass, kRadius   what it needs of ContactGeometry: v, m_eff, r_eff
//   kRateForm         whether CVODE has its rate form (integrate/cvode_contact.hpp)
// and holds
//   kNames            its scene name(s) (`normal_model` / `tangential_model`) and enum value(s)
//   mix(a, b)         Params between two Materials (tangential: nullopt when it has no spring)
//   evaluate          the force; stiffness_bound (for the stability limit, 0 where the spring
//                     stiffens with the overlap) and kStiffnessSpring, the spring's label
// normal rows also: kDescription, loading_stiffness, duration(params, m_eff) (0 where it depends
// on the impact speed); tangential rows: kActive (false for `none`: no force, no rotation).
// Adding a law: its file, its enum value (contact/material.hpp) and its row in a list below;
// dispatch, names, mixing, durations, bounds and the CVODE capability follow from the lists.
#pragma once
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "contact/normal_hertz.hpp"
#include "contact/normal_hooke.hpp"
#include "contact/normal_walton.hpp"
#include "contact/tangential_mindlin.hpp"
#include "contact/tangential_shear_history.hpp"
#include "contact/tangential_walton_braun.hpp"

namespace sievedem {

// tangential_model = "none": no tangential force, no rotation.
struct NoTangentialLaw {};
struct NoTangential : LawRow<NoTangentialLaw, TangentialModel, kNeedsOverlapOnly | kHasRateForm> {
  static constexpr Named<TangentialModel> kNames[] = {{"none", TangentialModel::none}};
  static constexpr bool kActive = false;
  static constexpr const char* kStiffnessSpring = "";
  static std::optional<Params> mix(const Material&, const Material&) { return std::nullopt; }
  static double stiffness_bound(const Params&) { return 0.0; }
};

template <class... Rows>
struct LawList {};

// The rows. Their order is the order of the names in a scene error's "allowed:" list.
using NormalLaws = LawList<WaltonNormal, HookeNormal, HertzNormal>;
using TangentialLaws = LawList<NoTangential, WaltonBraunTangential, ShearHistoryTangential, MindlinTangential>;

template <class Row>
constexpr bool serves(typename Row::Model m) {
  for (const auto& n : Row::kNames)
    if (n.model == m) return true;
  return false;
}

// f(Row{}) for the row of model m (the last row where none names m, which a valid enum rules out).
template <class F, class Row, class... Rest>
SIEVEDEM_INLINE decltype(auto) with_row(typename Row::Model m, F&& f, LawList<Row, Rest...>) {
  if constexpr (sizeof...(Rest) == 0) {
    return f(Row{});
  } else {
    if (serves<Row>(m)) return f(Row{});
    return with_row(m, std::forward<F>(f), LawList<Rest...>{});
  }
}

// f(Row{}) for every row of the list.
template <class F, class... Rows>
void for_each_row(F&& f, LawList<Rows...>) {
  (f(Rows{}), ...);
}

// Every row's parameters side by side, one base class per row, so that a law reaches its own as
// params<Row>() and the Walton laws' keep their short paths (law.normal.k1, law.tangential.mu).
template <class List>
struct ParametersOf;
template <class... Rows>
struct ParametersOf<LawList<Rows...>> : Rows::Params... {};

// The scene names of every law, in the rows' order, for a scene reader's choice of key.
std::vector<std::pair<std::string, NormalModel>> normal_model_choices();
std::vector<std::pair<std::string, TangentialModel>> tangential_model_choices();
std::optional<NormalModel> parse_normal_model(const std::string& name);
std::optional<TangentialModel> parse_tangential_model(const std::string& name);
// One line on the normal law, for `sievedem describe`.
const char* describe(NormalModel m);

}  // namespace sievedem
