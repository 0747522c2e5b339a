#include "remedi/scenarios/yaml_util.hpp"

#include <cmath>
#include <filesystem>

namespace remedi::scenarios {

YAML::Node loadYamlFile(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) {
    throw InputError(path + ": expected a readable YAML file, got " +
                     (std::filesystem::exists(path) ? "something that is not a file"
                                                    : "no such file"));
  }
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::ParserException& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) +
                     ": expected valid YAML, got a syntax error: " + e.msg);
  } catch (const YAML::BadFile&) {
    throw InputError(path + ": expected a readable YAML file, got one that cannot be read");
  }
}

std::string where(const std::string& file, const YAML::Node& node, const std::string& key) {
  std::string out = file;
  if (node.IsDefined() && node.Mark().line >= 0) {
    out += ':';
    out += std::to_string(node.Mark().line + 1);
  }
  out += ": ";
  out += key;
  return out;
}

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined()) return "nothing (the key is missing)";
  switch (node.Type()) {
    case YAML::NodeType::Null: return "null";
    case YAML::NodeType::Scalar: return "'" + node.Scalar() + "'";
    case YAML::NodeType::Sequence: return "a list of " + std::to_string(node.size());
    case YAML::NodeType::Map: return "a mapping";
    default: return "an undefined value";
  }
}

void fail(const std::string& file, const YAML::Node& node, const std::string& key,
          const std::string& expected, const std::string& got) {
  throw InputError(where(file, node, key) + ": expected " + expected + ", got " + got);
}

double readNumber(const std::string& file, const YAML::Node& node, const std::string& key) {
  if (!node.IsDefined() || !node.IsScalar()) fail(file, node, key, "a number", describe(node));
  const std::string& s = node.Scalar();
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v)) {
    fail(file, node, key, "a finite number", describe(node));
  }
  return v;
}

std::vector<double> readNumbers(const std::string& file, const YAML::Node& node,
                                const std::string& key, size_t count) {
  if (!node.IsDefined() || !node.IsSequence() || node.size() != count) {
    fail(file, node, key, "a list of " + std::to_string(count) + " numbers", describe(node));
  }
  std::vector<double> out;
  for (size_t i = 0; i < count; ++i) {
    out.push_back(readNumber(file, node[i], key + "[" + std::to_string(i) + "]"));
  }
  return out;
}

}  // namespace remedi::scenarios
