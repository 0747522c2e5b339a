#include "remedi/scenarios/scenario_reader.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <set>

#include "remedi/scenarios/yaml_util.hpp"

namespace remedi::scenarios {
namespace {

constexpr std::array<Unit, 1> kNoUnit{{{"", 1.0}}};
constexpr std::array<Unit, 1> kTimeUnits{{{"s", 1.0}}};
constexpr std::array<Unit, 3> kAngleUnits{
    {{"rad", 1.0}, {"deg", std::numbers::pi / 180.0}, {"mrad", 1e-3}}};
constexpr std::array<Unit, 2> kLengthUnits{{{"m", 1.0}, {"mm", 1e-3}}};
constexpr std::array<Unit, 1> kForceUnits{{{"N", 1.0}}};
constexpr std::array<Unit, 1> kTorqueUnits{{{"Nm", 1.0}}};

// Which dimension a "name@dim" spec names; "any" is resolved later by the caller.
bool parseDimension(const std::string& text, Dimension& dim) {
  if (text == "angle")
    dim = Dimension::kAngle;
  else if (text == "length")
    dim = Dimension::kLength;
  else if (text == "force")
    dim = Dimension::kForce;
  else if (text == "torque")
    dim = Dimension::kTorque;
  else
    return false;
  return true;
}

std::string rangeText(double min, double max, const Unit& unit) {
  const std::string u = unit.suffix[0] ? std::string(" ") + unit.suffix : "";
  const double lo = min / unit.to_si, hi = max / unit.to_si;
  if (std::isinf(min) && std::isinf(max)) return "a finite number";
  if (std::isinf(max)) return "a number >= " + formatNumber(lo) + u;
  if (std::isinf(min)) return "a number <= " + formatNumber(hi) + u;
  return "a number in [" + formatNumber(lo) + ", " + formatNumber(hi) + "]" + u;
}

}  // namespace

std::span<const Unit> unitsOf(Dimension dim) {
  switch (dim) {
    case Dimension::kNone:
      return kNoUnit;
    case Dimension::kTime:
      return kTimeUnits;
    case Dimension::kAngle:
      return kAngleUnits;
    case Dimension::kLength:
      return kLengthUnits;
    case Dimension::kForce:
      return kForceUnits;
    case Dimension::kTorque:
      return kTorqueUnits;
  }
  return kNoUnit;
}

std::string unitSuffixList(Dimension dim) {
  const auto units = unitsOf(dim);
  std::string out;
  for (std::size_t i = 0; i < units.size(); ++i) {
    if (i > 0) out += i + 1 == units.size() ? " or " : ", ";
    out += std::string("_") + units[i].suffix;
  }
  return out;
}

const char* siSuffix(Dimension dim) {
  return unitsOf(dim)[0].suffix;
}

std::string formatNumber(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string joinKey(const std::string& path, const std::string& key) {
  if (path.empty()) return key;
  if (key.empty()) return path;
  return path + "." + key;
}

void Source::addOrigin(const YAML::Node& node, const std::string& origin) {
  origins_.emplace_back(node, origin);
  // Elements of a list or mapping given on the command line come from there too.
  if (node.IsSequence() || node.IsMap()) {
    for (const auto& child : node) {
      if (node.IsMap()) {
        addOrigin(child.first, origin);
        addOrigin(child.second, origin);
      } else {
        addOrigin(child, origin);
      }
    }
  }
}

std::string Source::where(const YAML::Node& node, const std::string& key) const {
  if (node.IsDefined()) {
    for (const auto& [n, origin] : origins_) {
      if (n.is(node)) return origin + ": " + key;
    }
  }
  return scenarios::where(file_, node, key);
}

void Source::fail(const YAML::Node& node, const std::string& key, const std::string& expected,
                  const std::string& got) const {
  throw InputError(where(node, key) + ": expected " + expected + ", got " + got);
}

double readScalarNumber(const Source& src, const YAML::Node& node, const std::string& key,
                        double min, double max, const Unit& unit) {
  if (!node.IsDefined() || !node.IsScalar()) {
    src.fail(node, key, rangeText(min, max, unit), describe(node));
  }
  double v = 0.0;
  if (!isUntagged(node) || !parseDecimal(node.Scalar(), v)) {
    src.fail(node, key, rangeText(min, max, unit) + " (a decimal number, unquoted)",
             describeNumber(node));
  }
  const double si = v * unit.to_si;
  if (si < min || si > max) src.fail(node, key, rangeText(min, max, unit), describe(node));
  return si;
}

MapReader::MapReader(const Source& src, const YAML::Node& node, std::string path,
                     std::initializer_list<const char*> keys)
    : MapReader(src, node, std::move(path), std::vector<std::string>(keys.begin(), keys.end())) {}

MapReader::MapReader(const Source& src, const YAML::Node& node, std::string path,
                     const std::vector<std::string>& keys)
    : src_(src), node_(node), path_(std::move(path)) {
  for (const std::string& s : keys) {
    const auto at = s.find('@');
    Allowed a{s.substr(0, at), Kind::kPlain, Dimension::kNone};
    if (at != std::string::npos) {
      const std::string dim = s.substr(at + 1);
      a.kind = dim == "any" ? Kind::kAnyUnit : Kind::kQuantity;
      if (a.kind == Kind::kQuantity && !parseDimension(dim, a.dim)) {
        throw std::logic_error("MapReader: bad key spec " + s);
      }
    }
    allowed_.push_back(a);
  }
  std::string list;
  for (const auto& a : allowed_) {
    list += (list.empty() ? "" : ", ") + a.name + (a.kind == Kind::kQuantity ? "_<unit>" : "");
  }
  const std::string where_name = path_.empty() ? "(top level)" : path_;
  if (!node.IsMap()) src.fail(node, where_name, "a mapping with keys " + list, describe(node));
  std::set<std::string> bases;
  for (const auto& kv : node) {
    const std::string key = kv.first.Scalar();
    const Allowed* match = nullptr;
    for (const auto& a : allowed_) {
      const bool prefixed = key.size() > a.name.size() + 1 &&
                            key.compare(0, a.name.size(), a.name) == 0 && key[a.name.size()] == '_';
      if (key == a.name || (a.kind != Kind::kPlain && prefixed)) {
        match = &a;
        if (key == a.name) break;  // an exact name wins over a prefix
      }
    }
    if (!match) src.fail(kv.first, joinKey(path_, key), "one of: " + list, "unknown key");
    if (match->kind == Kind::kQuantity) unitOfKey(kv.first, key, *match, match->dim);
    if (!bases.insert(match->name).second) {
      src.fail(kv.first, joinKey(path_, key), "a single '" + match->name + "' key", "a second one");
    }
  }
}

const MapReader::Allowed* MapReader::findBase(const std::string& base) const {
  for (const auto& a : allowed_) {
    if (a.name == base) return &a;
  }
  throw std::logic_error("MapReader: key not declared: " + base);
}

YAML::Node MapReader::keyNode(const std::string& key) const {
  for (const auto& kv : node_) {
    if (kv.first.Scalar() == key) return kv.first;
  }
  return YAML::Node();
}

Unit MapReader::unitOfKey(const YAML::Node& key_node, const std::string& key, const Allowed& a,
                          Dimension dim) const {
  const auto units = unitsOf(dim);
  const bool unitless = dim == Dimension::kNone || dim == Dimension::kTime;
  if (key == a.name) {
    if (unitless) return units[0];
    std::string keys;
    for (std::size_t i = 0; i < units.size(); ++i) {
      if (i > 0) keys += i + 1 == units.size() ? " or " : ", ";
      keys += a.name + "_" + units[i].suffix;
    }
    src_.fail(key_node, keyPath(key), "a unit in the key: " + keys, "no unit");
  }
  const std::string suffix = key.substr(a.name.size() + 1);
  for (const auto& u : units) {
    if (suffix == u.suffix && suffix[0] != '\0') return u;
  }
  const std::string expected = dim == Dimension::kNone
                                   ? "no unit (a dimensionless value): '" + a.name + "'"
                                   : "a unit of " +
                                         std::string(dim == Dimension::kAngle    ? "angle"
                                                     : dim == Dimension::kLength ? "length"
                                                     : dim == Dimension::kForce  ? "force"
                                                     : dim == Dimension::kTorque ? "torque"
                                                                                 : "time") +
                                         ": " + unitSuffixList(dim);
  src_.fail(key_node, keyPath(key), expected, "'_" + suffix + "'");
}

bool MapReader::has(const std::string& key) const {
  const Allowed* a = findBase(key);
  if (a->kind == Kind::kPlain) return node_[key].IsDefined();
  return !quantityKey(key).empty();
}

YAML::Node MapReader::get(const std::string& key) const {
  findBase(key);
  return node_[key];
}

std::string MapReader::quantityKey(const std::string& base) const {
  for (const auto& kv : node_) {
    const std::string key = kv.first.Scalar();
    if (key == base || (key.size() > base.size() + 1 && key.compare(0, base.size(), base) == 0 &&
                        key[base.size()] == '_')) {
      return key;
    }
  }
  return "";
}

void MapReader::fail(const std::string& key, const std::string& expected,
                     const std::string& got) const {
  YAML::Node n = node_[key];
  if (!n.IsDefined()) n = node_;
  src_.fail(n, keyPath(key), expected, got);
}

void MapReader::failMissing(const std::string& key, const std::string& expected) const {
  src_.fail(node_, keyPath(key), expected, "nothing (the key is missing)");
}

double MapReader::number(const std::string& key, double min, double max) const {
  if (!has(key)) failMissing(key, rangeText(min, max, kNoUnit[0]));
  return readScalarNumber(src_, get(key), keyPath(key), min, max, kNoUnit[0]);
}

double MapReader::numberOr(const std::string& key, double fallback, double min, double max) const {
  return has(key) ? number(key, min, max) : fallback;
}

std::uint64_t MapReader::unsignedInt(const std::string& key, std::uint64_t max) const {
  const YAML::Node n = get(key);
  const std::string expected = "a whole number in [0, " + std::to_string(max) + "]";
  if (!n.IsDefined()) failMissing(key, expected);
  if (!n.IsScalar() || !isUntagged(n)) src_.fail(n, keyPath(key), expected, describeNumber(n));
  const std::string& s = n.Scalar();
  std::uint64_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || v > max) {
    src_.fail(n, keyPath(key), expected, describe(n));
  }
  return v;
}

bool MapReader::boolean(const std::string& key) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined()) failMissing(key, "true or false");
  if (n.IsScalar() && isUntagged(n) && n.Scalar() == "true") return true;
  if (n.IsScalar() && isUntagged(n) && n.Scalar() == "false") return false;
  src_.fail(n, keyPath(key), "true or false", describe(n));
}

std::string MapReader::string(const std::string& key) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined()) failMissing(key, "a string");
  if (!n.IsScalar()) src_.fail(n, keyPath(key), "a string", describe(n));
  return n.Scalar();
}

std::string MapReader::stringOr(const std::string& key, const std::string& fallback) const {
  return has(key) ? string(key) : fallback;
}

std::string MapReader::choice(const std::string& key,
                              std::initializer_list<const char*> choices) const {
  std::string list;
  for (const char* c : choices) list += (list.empty() ? "" : ", ") + std::string(c);
  const YAML::Node n = get(key);
  if (!n.IsDefined()) failMissing(key, "one of: " + list);
  if (n.IsScalar()) {
    for (const char* c : choices) {
      if (n.Scalar() == c) return c;
    }
  }
  src_.fail(n, keyPath(key), "one of: " + list, describe(n));
}

double MapReader::quantity(const std::string& base, double min, double max) const {
  const Allowed* a = findBase(base);
  const std::string key = quantityKey(base);
  if (key.empty()) {
    failMissing(base + "_<unit>",
                rangeText(min, max, unitsOf(a->dim)[0]) + " with a unit " + unitSuffixList(a->dim));
  }
  const Unit u = unitOfKey(keyNode(key), key, *a, a->dim);
  return readScalarNumber(src_, node_[key], keyPath(key), min, max, u);
}

double MapReader::quantityOr(const std::string& base, double fallback, double min,
                             double max) const {
  return has(base) ? quantity(base, min, max) : fallback;
}

std::vector<double> MapReader::quantities(const std::string& base, std::size_t count, double min,
                                          double max) const {
  const Allowed* a = findBase(base);
  const std::string key = quantityKey(base);
  const std::string expected = "one number or a list of " + std::to_string(count) + " numbers";
  if (key.empty()) failMissing(base + "_<unit>", expected);
  const Unit u = unitOfKey(keyNode(key), key, *a, a->dim);
  const YAML::Node n = node_[key];
  if (n.IsScalar()) {
    return std::vector<double>(count, readScalarNumber(src_, n, keyPath(key), min, max, u));
  }
  if (!n.IsSequence() || n.size() != count) src_.fail(n, keyPath(key), expected, describe(n));
  std::vector<double> out;
  for (std::size_t i = 0; i < count; ++i) {
    out.push_back(
        readScalarNumber(src_, n[i], keyPath(key) + "[" + std::to_string(i) + "]", min, max, u));
  }
  return out;
}

double MapReader::quantityAs(const std::string& base, Dimension dim, double min, double max) const {
  const Allowed* a = findBase(base);
  const std::string key = quantityKey(base);
  if (key.empty()) failMissing(base, "a number");
  const Unit u = unitOfKey(keyNode(key), key, *a, dim);
  return readScalarNumber(src_, node_[key], keyPath(key), min, max, u);
}

}  // namespace remedi::scenarios
