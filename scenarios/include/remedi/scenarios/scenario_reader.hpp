// Strict reading of a scenario document: every key is checked against a list, every value
// against a type and a range, and every error names the file, line, key, what was expected
// and what was found. Values with a physical dimension carry their unit in the key's suffix
// (amplitude_deg, tolerance_mrad, z_mm); they are converted to SI once, here.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <initializer_list>
#include <span>
#include <string>
#include <vector>

namespace remedi::scenarios {

/// Physical dimension of a value, which decides the unit suffixes its key accepts.
enum class Dimension : std::uint8_t { kNone, kTime, kAngle, kLength, kForce, kTorque };

struct Unit {
  const char* suffix;  ///< key suffix without the underscore: "deg"
  double to_si;        ///< value in the file times this is the SI value
};
/// Units of a dimension, SI first (kNone and kTime have their SI unit only).
std::span<const Unit> unitsOf(Dimension dim);
/// "_rad, _deg or _mrad"
std::string unitSuffixList(Dimension dim);
/// The SI suffix: "rad", "m", "N", "Nm", "s", "" for kNone.
const char* siSuffix(Dimension dim);

/// Where a scenario's text came from: the file, plus the nodes that --set put in, so that a
/// message can point at "--set duration=-1" instead of a line of the file.
class Source {
 public:
  explicit Source(std::string file) : file_(std::move(file)) {}
  const std::string& file() const { return file_; }
  void addOrigin(const YAML::Node& node, const std::string& origin);
  /// "file:line: key" or "--set k=v: key"
  std::string where(const YAML::Node& node, const std::string& key) const;
  [[noreturn]] void fail(const YAML::Node& node, const std::string& key,
                         const std::string& expected, const std::string& got) const;

 private:
  std::string file_;
  std::vector<std::pair<YAML::Node, std::string>> origins_;
};

/// "a.b" + "c" -> "a.b.c"; "" + "c" -> "c"; "t[2]" + "x" -> "t[2].x"
std::string joinKey(const std::string& path, const std::string& key);
/// Number formatting for messages: shortest form that reads back the same.
std::string formatNumber(double v);

/// Reads one mapping. The constructor checks that `node` is a mapping without duplicate or
/// unknown keys. `keys` lists the accepted keys: "name" a plain key, "name@angle" (also
/// @length, @force, @torque) a quantity whose key must carry a unit suffix (name_deg ...),
/// "name@any" a quantity whose dimension the caller knows later (quantityAs()).
class MapReader {
 public:
  MapReader(const Source& src, const YAML::Node& node, std::string path,
            std::initializer_list<const char*> keys);
  MapReader(const Source& src, const YAML::Node& node, std::string path,
            const std::vector<std::string>& keys);

  const Source& source() const { return src_; }
  const YAML::Node& node() const { return node_; }
  /// Path of a key in messages: "timeline[2].amplitude_deg"
  std::string keyPath(const std::string& key) const { return joinKey(path_, key); }
  /// For a plain key or a quantity's base name.
  bool has(const std::string& key) const;
  /// The value node of a plain key (undefined when absent).
  YAML::Node get(const std::string& key) const;
  /// The key actually written for a quantity ("amplitude_deg"), "" when absent.
  std::string quantityKey(const std::string& base) const;
  [[noreturn]] void fail(const std::string& key, const std::string& expected,
                         const std::string& got) const;
  [[noreturn]] void failMissing(const std::string& key, const std::string& expected) const;

  // Plain values; the *Or variants return `fallback` when the key is absent.
  double number(const std::string& key, double min, double max) const;
  double numberOr(const std::string& key, double fallback, double min, double max) const;
  std::uint64_t unsignedInt(const std::string& key, std::uint64_t max) const;
  bool boolean(const std::string& key) const;
  std::string string(const std::string& key) const;
  std::string stringOr(const std::string& key, const std::string& fallback) const;
  /// One of `choices`.
  std::string choice(const std::string& key, std::initializer_list<const char*> choices) const;

  /// A quantity in SI (range given in SI, printed in the file's unit).
  double quantity(const std::string& base, double min, double max) const;
  double quantityOr(const std::string& base, double fallback, double min, double max) const;
  /// A quantity given as one number or a list of `count` numbers, in SI.
  std::vector<double> quantities(const std::string& base, std::size_t count, double min,
                                 double max) const;
  /// A "name@any" quantity read as dimension `dim` (dimensionless and time: bare key or
  /// the SI suffix; others: a unit suffix is required).
  double quantityAs(const std::string& base, Dimension dim, double min, double max) const;

 private:
  enum class Kind : std::uint8_t { kPlain, kQuantity, kAnyUnit };
  struct Allowed {
    std::string name;
    Kind kind;
    Dimension dim;
  };
  const Allowed* findBase(const std::string& base) const;
  // The unit of `key` for quantity `a`; fails on a missing or bad unit.
  Unit unitOfKey(const YAML::Node& key_node, const std::string& key, const Allowed& a,
                 Dimension dim) const;
  YAML::Node keyNode(const std::string& key) const;

  const Source& src_;
  YAML::Node node_;
  std::string path_;
  std::vector<Allowed> allowed_;
};

/// A number from a scalar node, `key` naming it in messages; `unit` is printed in ranges.
double readScalarNumber(const Source& src, const YAML::Node& node, const std::string& key,
                        double min, double max, const Unit& unit);

}  // namespace remedi::scenarios
