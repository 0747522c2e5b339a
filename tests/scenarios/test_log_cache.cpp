// log.csv's writer keeps, per column, the last value's bits and its text, and copies the
// text when the bits repeat (CsvLogWriter::appendColumn). The file must be the one a plain
// writer would give: every row's text built here independently, each number by the
// standard library (std::to_chars general 9, i.e. %.9g; "nan" for every NaN), on rows where
// the values repeat, change, flip between 0.0 and -0.0 (and 1.5 and -1.5: only the sign bit
// differs), become NaN (two payloads, both signs) or infinite, and come back to an earlier
// value after others; and on rows held for stretches, one column changing and coming back.
// Through the tick's thread and through the writer thread, with and without imaging.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "remedi/scenarios/log.hpp"
#include "support/run_command.hpp"
#include "support/scenario_cli.hpp"

using namespace remedi;
using namespace remedi::scenarios;
namespace fs = std::filesystem;

namespace {

fs::path tmpDir() {
  return test::tmpDirOf("remedi_log_cache");
}

std::string plainNumber(double v) {
  if (std::isnan(v)) return "nan";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 9);
  return std::string(buf, r.ptr);
}

// The file a writer without any cache gives: the header, then each row's numbers one by one.
std::string plainFile(const std::vector<LogRow>& rows, bool imaging) {
  std::string f = csvHeader();
  if (imaging) {
    f += ",us_coupled";
    for (const char* v : kUsViews) f += std::string(",us_view_") + v;
  }
  f += "\n";
  for (const LogRow& r : rows) {
    f += plainNumber(r.v[col::kT]) + "," + r.state;
    for (int i = 1; i < col::kCount; ++i) f += "," + plainNumber(r.v[i]);
    f += std::string(",") + r.fault.data();
    if (imaging) {
      for (int i = 0; i < kNumUsColumns; ++i) f += "," + plainNumber(r.v[col::kUs + i]);
    }
    f += "\n";
  }
  return f;
}

double withBits(std::uint64_t bits) {
  double v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

// Per column a sequence of values whose neighbours are equal, equal but for the sign bit,
// NaN, infinite, or an earlier value again; columns shifted against each other, so that a
// row mixes repeats and changes.
std::vector<LogRow> trickyRows() {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> seq = {0.0,
                                   0.0,
                                   -0.0,
                                   -0.0,
                                   0.0,
                                   1.5,
                                   1.5,
                                   -1.5,
                                   1.5,
                                   nan,
                                   nan,
                                   -nan,
                                   withBits(0x7ff8000000000001u),
                                   2.0,
                                   inf,
                                   inf,
                                   -inf,
                                   0.1,
                                   std::nextafter(0.1, 1.0),
                                   0.1,
                                   1.5,
                                   0.0,
                                   -2.0,
                                   -2.0,
                                   1e-300,
                                   -1e-300,
                                   1e-300,
                                   5e-324,
                                   -5e-324,
                                   123456789.0,
                                   1234567890.0,
                                   1e22,
                                   -1e22,
                                   0.25,
                                   0.25,
                                   2.0,
                                   -0.0};
  std::vector<LogRow> rows(3 * seq.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    LogRow& r = rows[k];
    for (std::size_t c = 0; c < r.v.size(); ++c) r.v[c] = seq[(k + c) % seq.size()];
    r.v[col::kT] = static_cast<double>(k) * 0.001;
    r.setState(k % 5 < 3 ? ArmState::kRemoteExamination : ArmState::kHoldPose);
    r.setFault(k % 4 == 0 ? "following_error:j3" : "", k % 4 == 0 ? 3 : kNoFaultCode);
  }
  return rows;
}

// Slowly varying values like a run's (most of them held from row to row, the others
// drifting by a few units of their last digits, some returning to where they were).
std::vector<LogRow> driftingRows(std::size_t n) {
  std::mt19937_64 rng(616);
  std::uniform_int_distribution<int> pick(0, 9), step(-3, 3);
  std::vector<LogRow> rows(n);
  std::vector<double> base(rows[0].v.size());
  for (std::size_t c = 0; c < base.size(); ++c)
    base[c] = std::ldexp(1.0 + 0.37 * static_cast<double>(c), static_cast<int>(c % 40) - 20);
  for (std::size_t k = 0; k < n; ++k) {
    LogRow& r = rows[k];
    for (std::size_t c = 0; c < base.size(); ++c) {
      const int p = pick(rng);
      if (p < 5) {
        // held
      } else if (p < 8) {
        base[c] =
            std::nextafter(base[c], step(rng) > 0 ? 1e300 : -1e300) * (1.0 + 1e-9 * step(rng));
      } else if (p == 8) {
        base[c] = -base[c];
      }
      r.v[c] = base[c];
    }
    r.v[col::kT] = static_cast<double>(k) * 0.001;
    r.setState(ArmState::kRemoteExamination);
    r.setFault("", kNoFaultCode);
  }
  return rows;
}

// Rows like a run's flags, drives and brakes and imaging columns: held for stretches, then
// one column flipping (1 <-> 0, 0 <-> -0, to NaN, to a count of two digits) and, some rows
// later, flipping back, so that a run of columns comes back to a text it had before.
std::vector<LogRow> heldRows(std::size_t n) {
  std::mt19937_64 rng(1616);
  std::uniform_int_distribution<int> pick(0, 19), column(0, col::kCount + kNumUsColumns - 1),
      value(0, 4);
  const double choices[] = {0.0, 1.0, -0.0, std::numeric_limits<double>::quiet_NaN(), 12.0};
  std::vector<LogRow> rows(n);
  std::vector<double> now(rows[0].v.size(), 1.0);
  for (std::size_t k = 0; k < n; ++k) {
    LogRow& r = rows[k];
    if (pick(rng) == 0) {  // one column changes, and may come back later
      now[static_cast<std::size_t>(column(rng))] = choices[value(rng)];
    }
    for (std::size_t c = 0; c < now.size(); ++c) r.v[c] = now[c];
    r.v[col::kT] = static_cast<double>(k) * 0.001;
    r.setState(k < n / 2 ? ArmState::kRemoteExamination : ArmState::kHoldPose);
    r.setFault(k % 50 == 0 ? "drive_fault:j7" : "", k % 50 == 0 ? 5 : kNoFaultCode);
  }
  return rows;
}

std::string written(const std::vector<LogRow>& rows, LogThread thread, bool imaging,
                    const std::string& name) {
  const fs::path p = tmpDir() / name;
  {
    CsvLogWriter w(p.string(), 8192, thread, imaging);
    for (const LogRow& r : rows) w.write(r);
  }
  return test::slurp(p);
}

}  // namespace

TEST_CASE("log.csv's cached columns give the bytes of a plain writer") {
  for (const bool imaging : {false, true}) {
    for (const LogThread thread : {LogThread::kCaller, LogThread::kWriter}) {
      INFO("imaging " << imaging << ", writer thread " << (thread == LogThread::kWriter));
      const std::vector<LogRow> tricky = trickyRows();
      const std::string expected_tricky = plainFile(tricky, imaging);
      const std::string got_tricky = written(tricky, thread, imaging, "tricky.csv");
      CHECK(got_tricky.size() == expected_tricky.size());
      CHECK(got_tricky == expected_tricky);

      const std::vector<LogRow> drifting = driftingRows(3000);
      const std::string expected_drifting = plainFile(drifting, imaging);
      const std::string got_drifting = written(drifting, thread, imaging, "drifting.csv");
      CHECK(got_drifting.size() == expected_drifting.size());
      CHECK(got_drifting == expected_drifting);

      const std::vector<LogRow> held = heldRows(5000);
      const std::string expected_held = plainFile(held, imaging);
      const std::string got_held = written(held, thread, imaging, "held.csv");
      CHECK(got_held.size() == expected_held.size());
      CHECK(got_held == expected_held);
    }
  }
}
