// Strict YAML reading helpers: every error names the file, line, key, what was expected and
// what was found ("file:line: key: expected X, got Y").
#pragma once

#include <yaml-cpp/yaml.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace remedi::scenarios {

/// Invalid input (exit status 2 at the command line).
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Loads a YAML file; a missing file or a syntax error is an InputError.
YAML::Node loadYamlFile(const std::string& path);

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
