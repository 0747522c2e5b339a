// log.csv as the tests read it: numbers by column name, the text columns kept as text.
// The tests' own reader, independent of the runner's writer.
#pragma once

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace remedi::test {

// log.csv, numbers by column name; the text columns kept as text.
struct Log {
  std::vector<std::string> header;
  std::map<std::string, int> index;
  std::vector<std::vector<double>> num;
  std::vector<std::string> state, fault;

  double operator()(std::size_t row, const std::string& col) const {
    const auto it = index.find(col);
    if (it == index.end()) FAIL("no column " << col);
    return num[row][static_cast<std::size_t>(it->second)];
  }
  std::size_t rows() const { return num.size(); }
  // Row of time t (1 kHz, no decimation).
  std::size_t at(double t) const { return static_cast<std::size_t>(std::lround(t * 1000.0)); }
  double norm3(std::size_t r, const std::string& g) const {
    const double x = (*this)(r, g + "_x"), y = (*this)(r, g + "_y"), z = (*this)(r, g + "_z");
    return std::sqrt(x * x + y * y + z * z);
  }
  double dist3(std::size_t r, const std::string& a, const std::string& b) const {
    double s = 0.0;
    for (const char* c : {"_x", "_y", "_z"}) {
      const double d = (*this)(r, a + c) - (*this)(r, b + c);
      s += d * d;
    }
    return std::sqrt(s);
  }
  // First row at or after `from` where pred holds; rows() if none.
  template <class Pred>
  std::size_t first(std::size_t from, Pred pred) const {
    for (std::size_t r = from; r < rows(); ++r) {
      if (pred(r)) return r;
    }
    return rows();
  }
};

inline std::vector<std::string> splitComma(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::stringstream ss(line);
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

inline Log readLog(const std::filesystem::path& p) {
  std::ifstream in(p);
  Log log;
  std::string line;
  std::getline(in, line);
  log.header = splitComma(line);
  for (std::size_t i = 0; i < log.header.size(); ++i)
    log.index[log.header[i]] = static_cast<int>(i);
  const std::size_t state = static_cast<std::size_t>(log.index.at("state"));
  const std::size_t fault = static_cast<std::size_t>(log.index.at("fault"));
  while (std::getline(in, line)) {
    const auto cells = splitComma(line);
    std::vector<double> v(cells.size(), std::nan(""));
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (i == state || i == fault) continue;
      v[i] = std::stod(cells[i]);
    }
    log.state.push_back(cells[state]);
    log.fault.push_back(cells[fault]);
    log.num.push_back(std::move(v));
  }
  return log;
}

/// The press equilibrium of eq (8) at rest, f_s = -K (x_d - x_sd): the worst
/// |f_s + K (x_d - x_sd)| / (5 % |f_s| + 0.2 N) over the log's rows [from, to).
inline double equilibriumRatio(const Log& log, double K, std::size_t from, std::size_t to) {
  double ratio = 0.0;
  for (std::size_t r = from; r < to; ++r) {
    double res2 = 0.0, f2 = 0.0;
    for (const char* c : {"x", "y", "z"}) {
      const std::string s(c);
      const double f = log(r, "f_" + s);
      const double res = f + K * (log(r, "ref_" + s) - log(r, "sd_" + s));
      res2 += res * res;
      f2 += f * f;
    }
    ratio = std::max(ratio, std::sqrt(res2) / (0.05 * std::sqrt(f2) + 0.2));
  }
  return ratio;
}

}  // namespace remedi::test
