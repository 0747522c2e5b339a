// Reading a sweep's outputs in the tests (docs/sweeps.md): sweep.csv as rows of named
// fields (RFC 4180 quoting), a JSON file.
#pragma once

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace remedi::test {

using CsvRow = std::map<std::string, std::string>;

inline std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> out{""};
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

inline std::vector<CsvRow> readSweepCsv(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::string line;
  std::vector<CsvRow> rows;
  if (!std::getline(in, line)) return rows;
  const auto head = splitCsvLine(line);
  while (std::getline(in, line)) {
    const auto f = splitCsvLine(line);
    CsvRow r;
    for (std::size_t i = 0; i < head.size() && i < f.size(); ++i) r[head[i]] = f[i];
    rows.push_back(r);
  }
  return rows;
}

inline nlohmann::json readJsonFile(const std::filesystem::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

}  // namespace remedi::test
