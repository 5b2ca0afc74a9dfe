#include "contact/registry.hpp"

namespace sievedem {

namespace {

template <class List, class Model>
std::vector<std::pair<std::string, Model>> choices(List list) {
  std::vector<std::pair<std::string, Model>> out;
  for_each_row([&](auto row) {
    for (const auto& n : decltype(row)::kNames) out.emplace_back(n.name, n.model);
  }, list);
  return out;
}

template <class List, class Model>
std::optional<Model> parse(const std::string& name, List list) {
  for (const auto& [n, m] : choices<List, Model>(list))
    if (n == name) return m;
  return std::nullopt;
}

template <class List, class Model>
const char* name_of(Model m, List list) {
  const char* out = "?";
  for_each_row([&](auto row) {
    for (const auto& n : decltype(row)::kNames)
      if (n.model == m) out = n.name;
  }, list);
  return out;
}

}  // namespace

std::vector<std::pair<std::string, NormalModel>> normal_model_choices() {
  return choices<NormalLaws, NormalModel>(NormalLaws{});
}
std::vector<std::pair<std::string, TangentialModel>> tangential_model_choices() {
  return choices<TangentialLaws, TangentialModel>(TangentialLaws{});
}
std::optional<NormalModel> parse_normal_model(const std::string& name) {
  return parse<NormalLaws, NormalModel>(name, NormalLaws{});
}
std::optional<TangentialModel> parse_tangential_model(const std::string& name) {
  return parse<TangentialLaws, TangentialModel>(name, TangentialLaws{});
}
const char* to_string(NormalModel m) { return name_of(m, NormalLaws{}); }
const char* to_string(TangentialModel m) { return name_of(m, TangentialLaws{}); }

const char* describe(NormalModel m) {
  return with_row(m, [](auto row) { return decltype(row)::kDescription; }, NormalLaws{});
}

}  // namespace sievedem
