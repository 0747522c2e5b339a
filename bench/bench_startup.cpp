// Start-up (issue 16): what a `remedi run` of a 1 s scenario without video costs besides its
// ticks, the price every run of a sweep pays. Each iteration runs the remedi command as its
// own process (faults_drive.yaml, --no-report --quiet) and takes the CPU the kernel counted
// for it (user + system, wait4) less the CPU of its ticks (summary.json cpu_time_s). The
// iteration's time is that start-up and shut-down CPU [ms]; the counters give the whole
// process, the ticks and the process's minor page faults (medians: scripts/bench.sh).
//   scripts/bench.sh --filter BM_Startup
#include <benchmark/benchmark.h>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "exam_window.hpp"

namespace {

double seconds(const timeval& t) {
  return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
}

// summary.json's cpu_time_s, or a negative value when it cannot be read.
double ticksCpu(const std::string& summary) {
  std::ifstream in(summary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const std::string key = "\"cpu_time_s\":";
  const std::size_t at = text.find(key);
  if (at == std::string::npos) return -1.0;
  return std::strtod(text.c_str() + at + key.size(), nullptr);
}

}  // namespace

static void BM_Startup(benchmark::State& state) {
  const char* env = std::getenv("REMEDI_BENCH_REMEDI");  // another build's remedi, if set
  const std::string remedi = env && env[0] ? env : REMEDI_BENCH_REMEDI;
  const std::string root = remedi::bench::projectRoot();
  const std::string scenario = root + "/scenarios/faults_drive.yaml";
  const std::string out = (std::filesystem::temp_directory_path() /
                           ("remedi_bench_startup_" + std::to_string(::getpid())))
                              .string();
  double process_sum = 0.0, ticks_sum = 0.0, faults_sum = 0.0;
  for (auto _ : state) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 1);
      ::dup2(null, 2);
      ::execl(remedi.c_str(), "remedi", "--root", root.c_str(), "run", scenario.c_str(), "--out",
              out.c_str(), "--no-report", "--quiet", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    int status = 0;
    rusage ru{};
    if (pid < 0 || ::wait4(pid, &status, 0, &ru) != pid || !WIFEXITED(status) ||
        WEXITSTATUS(status) != 0) {
      state.SkipWithError(("cannot run " + remedi + " run " + scenario).c_str());
      break;
    }
    const double process = seconds(ru.ru_utime) + seconds(ru.ru_stime);
    const double ticks = ticksCpu(out + "/summary.json");
    if (ticks < 0.0) {
      state.SkipWithError(("no cpu_time_s in " + out + "/summary.json").c_str());
      break;
    }
    state.SetIterationTime(process - ticks);
    process_sum += process;
    ticks_sum += ticks;
    faults_sum += static_cast<double>(ru.ru_minflt);
  }
  std::filesystem::remove_all(out);
  const double n = static_cast<double>(state.iterations());
  if (n > 0) {
    state.counters["process_cpu_ms"] = 1e3 * process_sum / n;
    state.counters["ticks_cpu_ms"] = 1e3 * ticks_sum / n;
    state.counters["startup_cpu_ms"] = 1e3 * (process_sum - ticks_sum) / n;
    state.counters["minor_faults"] = faults_sum / n;
  }
}
BENCHMARK(BM_Startup)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(20);
