#include "contact/material.hpp"

namespace sievedem {

const char* to_string(NormalModel m) {
  switch (m) {
    case NormalModel::walton: return "walton";
    case NormalModel::walton_thesis_reset: return "walton_thesis_reset";
    case NormalModel::hooke: return "hooke";
    case NormalModel::hertz: return "hertz";
  }
  return "?";
}

const char* to_string(TangentialModel m) {
  switch (m) {
    case TangentialModel::none: return "none";
    case TangentialModel::walton_braun: return "walton_braun";
    case TangentialModel::history: return "history";
    case TangentialModel::mindlin: return "mindlin";
  }
  return "?";
}

}  // namespace sievedem
