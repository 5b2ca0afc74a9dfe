#include "model/material.hpp"

namespace sievedem {

const char* to_string(NormalModel m) {
  switch (m) {
    case NormalModel::walton: return "walton";
    case NormalModel::walton_thesis_reset: return "walton_thesis_reset";
  }
  return "?";
}

}  // namespace sievedem
