// The keys of a parameter file (models/plant.yaml, patient.yaml, firmware.yaml,
// controller.yaml), each declared once in a field list that both the unknown-key check and
// the reader walk:
//
//   template <class A> void serialize(A& a) {
//     a.perJoint("gear_ratio", gear_ratio, {.min = 1.0});
//     a.map("ft", [&](auto& ft) { ft.number("noise_force", ft_noise_force); ... });
//   }
//
// ParamKeys collects the keys of one mapping (a nested map's name, not its keys); ParamReader
// reads them, with the errors "FILE:LINE: KEY: expected X, got Y" of scenarios/src/
// params_yaml.cpp and controller_params_yaml.cpp.
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <functional>
#include <limits>
#include <set>
#include <string>

#include "remedi/controller/types.hpp"

namespace remedi::scenarios {

/// What a value may be. Ranges in the file's unit (before `scale`).
struct ParamSpec {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool open_min = false, open_max = false;
  bool allow_inf = false;          ///< .inf / inf is +infinity
  bool positive = false;           ///< > 0 first ("a positive number"), then the range
  double scale = 1.0;              ///< to SI: the file's value times this (kDeg for _deg)
  const char* expected = nullptr;  ///< the error's "expected" when the range is broken
};

/// How a parameter file's mappings are checked: kUnknownKeys refuses unknown keys (a missing
/// one is an error when it is read); kExactKeys also wants every key (models/controller.yaml).
enum class KeyCheck : std::uint8_t { kUnknownKeys, kExactKeys };

/// The keys a field list declares at one level.
class ParamKeys {
 public:
  std::set<std::string> keys;
  template <class M>
  void perJoint(const char* key, M&, const ParamSpec& = {}) {
    keys.insert(key);
  }
  template <class M>
  void number(const char* key, M&, const ParamSpec& = {}) {
    keys.insert(key);
  }
  template <class M>
  void wholeNumber(const char* key, M&, const ParamSpec& = {}) {
    keys.insert(key);
  }
  template <class M>
  void boolean(const char* key, M&) {
    keys.insert(key);
  }
  template <class M>
  void numbers(const char* key, M&) {
    keys.insert(key);
  }
  template <class F>
  void custom(const char* key, F&&) {
    keys.insert(key);
  }
  template <class F>
  void map(const char* key, F&&) {
    keys.insert(key);  // its own keys are checked when the reader gets there
  }
  template <class F>
  void check(F&&) {}
};

/// Reads a field list from one mapping of a parameter tree.
class ParamReader {
 public:
  /// `prefix` names the mapping in messages ("ft." for plant.yaml's ft, "" at the top).
  ParamReader(const YAML::Node& node, const std::string& source, std::string prefix,
              KeyCheck check);

  /// One number for every joint, or a list of 7; each within the spec.
  void perJoint(const char* key, std::array<double, kNumJoints>& out, const ParamSpec& spec = {});
  void number(const char* key, double& out, const ParamSpec& spec = {});
  void wholeNumber(const char* key, int& out, const ParamSpec& spec = {});
  void boolean(const char* key, bool& out);
  /// A list of as many numbers as `out` has.
  void numbers(const char* key, Vector6d& out);
  /// A value read by `read(node, key path)`.
  void custom(const char* key,
              const std::function<void(const YAML::Node&, const std::string&)>& read);
  /// A rule between keys, at its place in the list: `rule(*this)` (which calls fail()).
  template <class F>
  void check(F&& rule) {
    rule(*this);
  }
  /// "FILE:LINE: PREFIX.KEY: expected X, got <the key's value>"; failHere(): at the mapping's
  /// line with `got` as given (a rule about several keys: "noise_*").
  [[noreturn]] void fail(const char* key, const std::string& expected) const;
  [[noreturn]] void fail(const char* key, const std::string& expected,
                         const std::string& got) const;
  [[noreturn]] void failHere(const char* key, const std::string& expected,
                             const std::string& got) const;
  /// A nested mapping: its keys checked, then `fields(reader of the mapping)`.
  template <class F>
  void map(const char* key, F&& fields) {
    ParamKeys keys;
    fields(keys);
    ParamReader inner(node_[key], source_, prefix_ + key + ".", check_);
    inner.checkKeys(keys.keys);
    fields(inner);
  }

  /// Checks the mapping's keys against `keys` (the field list's, ParamKeys): a mapping, no
  /// unknown key, and with KeyCheck::kExactKeys every key.
  void checkKeys(const std::set<std::string>& keys) const;
  const YAML::Node& node() const { return node_; }
  const std::string& source() const { return source_; }
  std::string path(const char* key) const { return prefix_ + key; }

 private:
  YAML::Node node_;
  std::string source_;
  std::string prefix_;
  KeyCheck check_;
};

/// Reads a field list (a function of the archive) from the top of a parameter tree: checks
/// its keys, then reads them.
template <class F>
void readParams(const YAML::Node& tree, const std::string& source, KeyCheck check, F&& fields) {
  ParamKeys keys;
  fields(keys);
  ParamReader r(tree, source, "", check);
  r.checkKeys(keys.keys);
  fields(r);
}

}  // namespace remedi::scenarios
