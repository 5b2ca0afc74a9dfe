#include "model/model.hpp"

namespace sievedem {

void Model::build_laws() {
  const std::size_t nm = materials.size();
  laws.clear();
  for (std::size_t a = 0; a < nm; ++a)
    for (std::size_t b = 0; b < nm; ++b) laws.push_back(mix_contact_law(materials[a], materials[b]));
}

bool Model::needs_rotation() const {
  for (const auto& l : laws)
    if (l.needs_rotation()) return true;
  return false;
}

}  // namespace sievedem
