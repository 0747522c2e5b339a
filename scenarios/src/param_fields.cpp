// Reading a parameter file's field list (param_fields.hpp), with the errors of the files'
// readers: params_yaml.cpp (KeyCheck::kUnknownKeys) and controller_params_yaml.cpp
// (KeyCheck::kExactKeys).
#include "remedi/scenarios/param_fields.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "remedi/scenarios/yaml_util.hpp"

namespace remedi::scenarios {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string list(const std::set<std::string>& keys) {
  std::string out;
  for (const auto& k : keys) out += (out.empty() ? "" : ", ") + k;
  return out;
}

std::string rangeText(const ParamSpec& s) {
  auto n = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return std::string(buf);
  };
  if (std::isinf(s.max)) return std::string("a number ") + (s.open_min ? "> " : ">= ") + n(s.min);
  return std::string("a number in ") + (s.open_min ? "(" : "[") + n(s.min) + ", " + n(s.max) +
         (s.open_max ? ")" : "]");
}

bool hasRange(const ParamSpec& s) {
  return !std::isinf(s.min) || !std::isinf(s.max) || s.open_min || s.open_max;
}

bool inRange(const ParamSpec& s, double v) {
  return (s.open_min ? v > s.min : v >= s.min) && (s.open_max ? v < s.max : v <= s.max);
}

}  // namespace

ParamReader::ParamReader(const YAML::Node& node, const std::string& source, std::string prefix,
                         KeyCheck check)
    : node_(node), source_(source), prefix_(std::move(prefix)), check_(check) {}

void ParamReader::checkKeys(const std::set<std::string>& keys) const {
  if (check_ == KeyCheck::kUnknownKeys) {
    if (!node_.IsMap()) {
      scenarios::fail(source_, node_, prefix_.empty() ? "(top level)" : prefix_, "a mapping",
                      describe(node_));
    }
  } else if (!node_.IsMap()) {
    const std::string where_name =
        prefix_.empty() ? "(top level)" : prefix_.substr(0, prefix_.size() - 1);
    scenarios::fail(source_, node_, where_name, "a mapping of " + list(keys), describe(node_));
  }
  for (const auto& kv : node_) {
    const std::string key = kv.first.as<std::string>();
    if (!keys.count(key)) {
      scenarios::fail(source_, kv.first, prefix_ + key, "one of: " + list(keys), "unknown key");
    }
  }
  if (check_ != KeyCheck::kExactKeys) return;
  for (const auto& k : keys) {
    if (!node_[k].IsDefined()) {
      scenarios::fail(source_, node_, prefix_ + k, "a value", "nothing (the key is missing)");
    }
  }
}

void ParamReader::fail(const char* key, const std::string& expected) const {
  fail(key, expected, describe(node_[key]));
}

void ParamReader::fail(const char* key, const std::string& expected, const std::string& got) const {
  scenarios::fail(source_, node_[key], path(key), expected, got);
}

void ParamReader::failHere(const char* key, const std::string& expected,
                           const std::string& got) const {
  scenarios::fail(source_, node_, path(key), expected, got);
}

void ParamReader::perJoint(const char* key, std::array<double, kNumJoints>& out,
                           const ParamSpec& spec) {
  const YAML::Node node = node_[key];
  const std::string k = path(key);
  if (node.IsDefined() && node.IsScalar()) {
    out.fill(readNumber(source_, node, k) * spec.scale);
  } else {
    const auto values = readNumbers(source_, node, k, kNumJoints);
    for (int i = 0; i < kNumJoints; ++i) out[i] = values[i] * spec.scale;
  }
  for (int i = 0; i < kNumJoints; ++i) {
    if (out[i] < spec.min * spec.scale) {
      scenarios::fail(
          source_, node, k, "values >= " + std::to_string(spec.min),
          "joint " + std::to_string(i + 1) + " = " + std::to_string(out[i] / spec.scale));
    }
  }
}

void ParamReader::number(const char* key, double& out, const ParamSpec& spec) {
  const YAML::Node node = node_[key];
  const std::string k = path(key);
  double v = 0.0;
  if (spec.allow_inf && node.IsScalar() && isUntagged(node) &&
      (node.Scalar() == ".inf" || node.Scalar() == "inf" || node.Scalar() == ".Inf")) {
    v = kInf;
  } else {
    v = readNumber(source_, node, k);
  }
  if (spec.positive && !(v > 0.0)) {
    scenarios::fail(source_, node, k, "a positive number", describe(node));
  }
  if (hasRange(spec) && !inRange(spec, v)) {
    scenarios::fail(source_, node, k,
                    spec.expected ? std::string(spec.expected)
                                  : rangeText(spec) + (spec.allow_inf ? " (or .inf)" : ""),
                    describe(node));
  }
  out = v * spec.scale;
}

void ParamReader::wholeNumber(const char* key, int& out, const ParamSpec& spec) {
  const YAML::Node node = node_[key];
  const std::string k = path(key);
  const double v = readNumber(source_, node, k);
  if (spec.positive && !(v > 0.0)) {
    scenarios::fail(source_, node, k, "a positive number", describe(node));
  }
  const double lo = std::max(spec.min, -2147483648.0), hi = std::min(spec.max, 2147483647.0);
  if (v != std::floor(v) || v < lo || v > hi) {
    scenarios::fail(source_, node, k,
                    spec.expected ? std::string(spec.expected)
                                  : "a whole number in [" + std::to_string(static_cast<int>(lo)) +
                                        ", " + std::to_string(static_cast<int>(hi)) + "]",
                    describe(node));
  }
  out = static_cast<int>(v);
}

void ParamReader::boolean(const char* key, bool& out) {
  const YAML::Node node = node_[key];
  if (node.IsScalar()) {
    const std::string& v = node.Scalar();
    if (v == "true" || v == "false") {
      out = v == "true";
      return;
    }
  }
  scenarios::fail(source_, node, path(key), "true or false", describe(node));
}

void ParamReader::numbers(const char* key, Vector6d& out) {
  const auto values = readNumbers(source_, node_[key], path(key), 6);
  for (int i = 0; i < 6; ++i) out[i] = values[i];
}

void ParamReader::custom(const char* key,
                         const std::function<void(const YAML::Node&, const std::string&)>& read) {
  read(node_[key], path(key));
}

}  // namespace remedi::scenarios
