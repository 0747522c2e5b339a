// The keys of a scenario's mappings, each declared once. A struct of the format lists its
// fields in a visitor (Drake's examples/hardware_sim/scenario.h does the same):
//
//   template <class Archive> void serialize(Archive& a) {
//     a.joints({.name = "joints", .doc = "..."}, joints);
//     a.perJoint({.name = "q", .dim = Dimension::kAngle, .presence = Presence::kRequired,
//                 .min = -2 * kPi, .max = 2 * kPi, ...}, q, joints);
//     a.time({.name = "duration", ...}, duration_s);
//   }
//
// and every archive walks that one list: the reader (scenario_timeline.cpp: the value, its
// unit, range and presence, with the "FILE:LINE: KEY: expected X, got Y" errors), the writer
// of the resolved scenario.yaml (scenario_emit.cpp), the unknown-key checker (KeyLister, for
// MapReader) and the docs' key tables (scenario_docs.cpp). An archive offers one method per
// kind of value below, and says when a field is there: `when(mode, value, fields)` (the
// fields select a mode), `writtenIf(cond, fields)` (written back only when cond),
// `onlyIf(cond, fields)` (read and written only when cond, which earlier fields decide),
// `exclusive(key, other, expected)` (not both; reported on `key`).
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "remedi/scenarios/scenario_reader.hpp"

namespace remedi::scenarios {

/// What a left-out key means.
enum class Presence : std::uint8_t {
  kDefault,   ///< the member keeps its default; always written back
  kRequired,  ///< an error ("expected <missing>, got nothing (the key is missing)")
  /// the member keeps its "unset" value (nan for a number, -1 for a flag or a joint, 0 for a
  /// time or a scalar quantity) and is written back only when set
  kOptional,
};

/// One key: how it is read, written and documented. The value's range [min, max] is in SI.
struct Key {
  const char* name;  ///< the key, or a quantity's base name ("q" for q_deg, q_rad ...)
  /// Angle, length, force, torque: the key carries a unit suffix (unitsOf()); kNone and
  /// kTime: a bare key (frequency_hz, mass_kg carry their unit in the name).
  Dimension dim = Dimension::kNone;
  Presence presence = Presence::kDefault;
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool open_min = false;          ///< (min, max]: min itself is refused
  bool min_one_tick = false;      ///< min is one tick (kTickSeconds): a duration > 0
  const char* missing = nullptr;  ///< kRequired: what the error says is expected
  const char* what = nullptr;     ///< choices and quaternions: what the value is, in errors
  const char* doc = "";           ///< the docs' text after the key (type, range, default)
};

/// A choice's value and how it is written.
template <class T>
struct Named {
  const char* name;
  T value;
};

/// How the key is written in the file: "q_<angle>" for a quantity with a unit suffix.
std::string keyDisplay(const Key& k);
/// The key as MapReader accepts it: "q@angle", or the plain name.
std::string keySpec(const Key& k);

/// Lists the keys a struct's visitor declares, in order, for MapReader (the unknown-key
/// check) and for messages that name them.
class KeyLister {
 public:
  std::vector<Key> keys;

  template <class M>
  void joints(const Key& k, M&) {
    keys.push_back(k);
  }
  template <class M, class J>
  void perJoint(const Key& k, M&, J) {
    keys.push_back(k);
  }
  template <class M>
  void boolean(const Key& k, M&) {
    keys.push_back(k);
  }
  template <class M>
  void flag(const Key& k, M&) {
    keys.push_back(k);
  }
  template <class M>
  void number(const Key& k, M&) {
    keys.push_back(k);
  }
  template <class M>
  void time(const Key& k, M&) {
    keys.push_back(k);
  }
  template <class M>
  void quantity(const Key& k, M&) {
    keys.push_back(k);
  }
  template <class M>
  void jointNumber(const Key& k, M&) {
    keys.push_back(k);
  }
  template <class M>
  void vector3(const Key& k, M&) {
    keys.push_back(k);
  }
  template <class M>
  void quaternion(const Key& k, M&) {
    keys.push_back(k);
  }
  template <class T>
  void choice(const Key& k, T&, std::span<const Named<T>>) {
    keys.push_back(k);
  }
  template <class M, class F>
  void when(M&, M, F&& fields) {
    fields();
  }
  template <class F>
  void writtenIf(bool, F&& fields) {
    fields();
  }
  template <class F>
  void onlyIf(bool, F&& fields) {
    fields();
  }
  void exclusive(const char*, const char*, const char*) {}

  /// keySpec() of every key, after `leading` ("t", "event").
  std::vector<std::string> specs(std::initializer_list<const char*> leading = {}) const;
};

/// A key of a mapping whose reader is written by hand (the top level, an expectation),
/// declared once for the unknown-key check (MapReader) and the docs' table.
struct KeyDoc {
  const char* spec;      ///< as MapReader takes it: "name", "name@angle", "name@any"
  const char* shown;     ///< the docs' key column ("`below_<unit>`"); nullptr: `name`
  const char* type;      ///< the docs' type column
  const char* fallback;  ///< the docs' default column
  const char* meaning;   ///< the docs' meaning column
};
/// The specs of `keys`, in order, for MapReader.
std::vector<std::string> specsOf(std::span<const KeyDoc> keys);

/// The keys of a struct with a visitor.
template <class S>
std::vector<Key> keysOf() {
  S s{};
  KeyLister l;
  s.serialize(l);
  return l.keys;
}

}  // namespace remedi::scenarios
