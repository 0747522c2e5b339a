// Keys declared once (scenario_fields.hpp): how they are written and listed.
#include "remedi/scenarios/scenario_fields.hpp"

namespace remedi::scenarios {
namespace {

const char* dimensionName(Dimension d) {
  switch (d) {
    case Dimension::kAngle:
      return "angle";
    case Dimension::kLength:
      return "length";
    case Dimension::kForce:
      return "force";
    case Dimension::kTorque:
      return "torque";
    case Dimension::kNone:
    case Dimension::kTime:
      break;
  }
  return "";
}

}  // namespace

std::string keyDisplay(const Key& k) {
  const char* dim = dimensionName(k.dim);
  return dim[0] ? std::string(k.name) + "_<" + dim + ">" : std::string(k.name);
}

std::string keySpec(const Key& k) {
  const char* dim = dimensionName(k.dim);
  return dim[0] ? std::string(k.name) + "@" + dim : std::string(k.name);
}

std::vector<std::string> KeyLister::specs(std::initializer_list<const char*> leading) const {
  std::vector<std::string> out(leading.begin(), leading.end());
  for (const Key& k : keys) out.push_back(keySpec(k));
  return out;
}

}  // namespace remedi::scenarios
