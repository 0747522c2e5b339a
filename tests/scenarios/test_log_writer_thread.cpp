// log.csv formatted on a writer thread (LogThread::kWriter) must be the file the tick's own
// thread writes (LogThread::kCaller), byte for byte, with every row given: through a full
// ring (the caller waits), many buffer flushes on the writer's side, flush() in the middle
// of a run, and a file that cannot be written.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include "remedi/scenarios/log.hpp"
#include "support/alloc_counter.hpp"
#include "support/run_command.hpp"
#include "support/scenario_cli.hpp"

using namespace remedi;
using namespace remedi::scenarios;
namespace fs = std::filesystem;

namespace {

fs::path tmpDir() {
  return test::tmpDirOf("remedi_log_thread");
}

// Rows of random numbers (all magnitudes, nan, integers), states and faults.
std::vector<LogRow> randomRows(std::size_t n) {
  std::mt19937_64 rng(16);
  std::uniform_real_distribution<double> mantissa(-10.0, 10.0);
  std::uniform_int_distribution<int> exponent(-12, 12), pick(0, 9);
  std::vector<LogRow> rows(n);
  for (std::size_t k = 0; k < n; ++k) {
    LogRow& r = rows[k];
    for (double& v : r.v) {
      const int p = pick(rng);
      v = p == 0   ? std::numeric_limits<double>::quiet_NaN()
          : p == 1 ? static_cast<double>(k)
                   : mantissa(rng) * std::pow(10.0, exponent(rng));
    }
    r.setState(k % 3 == 0 ? ArmState::kRemoteExamination : ArmState::kHoldPose);
    r.setFault(k % 7 == 0 ? "following_error:j3" : "", k % 7 == 0 ? 3 : kNoFaultCode);
  }
  return rows;
}

}  // namespace

TEST_CASE("log.csv from the writer thread is the caller's file byte for byte") {
  // 10000 rows: more than the ring holds (the caller waits for the writer), and an 8 kB
  // buffer, flushed by the writer about every ten rows.
  const std::vector<LogRow> rows = randomRows(10000);
  const fs::path a = tmpDir() / "caller.csv", b = tmpDir() / "writer.csv";
  {
    CsvLogWriter w(a.string(), 8192, LogThread::kCaller);
    REQUIRE_FALSE(w.threaded());
    for (const LogRow& r : rows) w.write(r);
  }
  {
    CsvLogWriter w(b.string(), 8192, LogThread::kWriter);
    REQUIRE(w.threaded());
    // The tick's side allocates nothing (the writer thread is not the tick).
    test::AllocationCounter counter(test::AllocationScope::kThisThread);
    for (const LogRow& r : rows) w.write(r);
    CHECK(counter.count() == 0);
    CHECK(w.rows() == rows.size());
  }
  const std::string caller = test::slurp(a), writer = test::slurp(b);
  CHECK(std::count(caller.begin(), caller.end(), '\n') == 10001);
  CHECK(writer.size() == caller.size());
  CHECK(writer == caller);
}

TEST_CASE("flush() of the threaded log writes every row given so far") {
  const std::vector<LogRow> rows = randomRows(3000);
  const fs::path a = tmpDir() / "caller_part.csv", b = tmpDir() / "writer_part.csv";
  CsvLogWriter wa(a.string(), std::size_t{1} << 20, LogThread::kCaller);
  CsvLogWriter wb(b.string(), std::size_t{1} << 20, LogThread::kWriter);
  for (std::size_t part : {std::size_t{1}, std::size_t{2000}, std::size_t{3000}}) {
    for (std::size_t k = wb.rows(); k < part; ++k) {
      wa.write(rows[k]);
      wb.write(rows[k]);
    }
    wa.flush();
    wb.flush();
    INFO(part << " rows");
    CHECK(wb.rowsWritten() == part);
    CHECK(wb.ok());
    CHECK(test::slurp(b) == test::slurp(a));  // the file itself, while the writer still runs
  }
}

TEST_CASE("The threaded log loses rows as the caller's does when the disk is full") {
  if (!fs::exists("/dev/full")) return;
  const std::vector<LogRow> rows = randomRows(500);
  CsvLogWriter wa("/dev/full", 8192, LogThread::kCaller);
  CsvLogWriter wb("/dev/full", 8192, LogThread::kWriter);
  for (const LogRow& r : rows) {
    wa.write(r);
    wb.write(r);
  }
  wa.flush();
  wb.flush();
  CHECK_FALSE(wb.ok());
  CHECK(wb.ok() == wa.ok());
  CHECK(wb.error() == wa.error());
  CHECK(wb.rows() == wa.rows());
  CHECK(wb.rowsWritten() == wa.rowsWritten());
}
