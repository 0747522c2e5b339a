// Strict YAML reading helpers: every error names the file, line, key, what was expected and
// what was found ("file:line: key: expected X, got Y").
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace remedi::scenarios {

/// Invalid input (exit status 2 at the command line).
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bounds of what the readers accept: a file of at most 1 MB (1,000,000 bytes), and at
/// most 100,000 values in its tree, an alias counting each time it is used.
inline constexpr std::uintmax_t kMaxYamlFileBytes = 1000000;
inline constexpr std::size_t kMaxYamlNodes = 100000;

/// Loads a YAML file; a missing, empty, oversized or non-regular file, a syntax error, a second
/// document, a duplicate or complex key, an unterminated quote or an alias expansion past
/// kMaxYamlNodes is an InputError "FILE:LINE[:COL]: KEY: expected ..., got ...".
YAML::Node loadYamlFile(const std::string& path);
/// The same checks on a value given on the command line; errors start with `origin`.
YAML::Node loadYamlValue(const std::string& text, const std::string& origin);

/// describe(), and says when a scalar is quoted or tagged (for a number that must be plain).
std::string describeNumber(const YAML::Node& node);
/// True for a plain scalar without a tag (not quoted, no !!str).
bool isUntagged(const YAML::Node& node);
/// A decimal number ([+-]digits[.digits][e[+-]digits]), finite: no hex, inf, nan or spaces.
bool parseDecimal(const std::string& text, double& value);

/// "file:line: key: expected X, got Y" (line is 1-based; node may be undefined).
std::string where(const std::string& file, const YAML::Node& node, const std::string& key);
[[noreturn]] void fail(const std::string& file, const YAML::Node& node, const std::string& key,
                       const std::string& expected, const std::string& got);
/// A short description of what a node holds, for "got ...".
std::string describe(const YAML::Node& node);

double readNumber(const std::string& file, const YAML::Node& node, const std::string& key);
std::vector<double> readNumbers(const std::string& file, const YAML::Node& node,
                                const std::string& key, size_t count);

}  // namespace remedi::scenarios
