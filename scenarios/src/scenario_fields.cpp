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
  if (!dim[0]) return k.name;
  const auto units = unitsOf(k.dim);  // one unit only: the key itself ("force_N")
  return std::string(k.name) + "_" +
         (units.size() == 1 ? units[0].suffix : "<" + std::string(dim) + ">");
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

std::vector<std::string> specsOf(std::span<const KeyDoc> keys) {
  std::vector<std::string> out;
  for (const KeyDoc& k : keys) out.emplace_back(k.spec);
  return out;
}

}  // namespace remedi::scenarios
