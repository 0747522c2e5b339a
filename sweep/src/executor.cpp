#include "remedi/sweep/executor.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "remedi/scenarios/yaml_util.hpp"
#include "remedi/sweep/files.hpp"

namespace remedi::sweep {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

std::string runDir(const std::string& dir, const Run& run) {
  return (fs::path(dir) / "runs" / run.id).string();
}

namespace {

std::string lastLine(const fs::path& p) {
  std::ifstream in(p);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  if (last.size() > 2000) last = last.substr(0, 2000) + "...";
  return last;
}

// Starts `remedi --root ROOT run ARGS --out RUNDIR --quiet --no-report --log-thread off` in a
// process group of its own (a Ctrl-C reaches the sweep, which passes it on), stdout to /dev/null
// and stderr to RUNDIR/stderr.txt.
pid_t launch(const std::string& dir, const Run& run, const ExecOptions& o) {
  const std::string rd = runDir(dir, run);
  fs::create_directories(rd);
  // Nothing of an earlier attempt may speak for this one: a summary left by an interrupted
  // attempt would make a run that now fails before writing one look interrupted again.
  std::error_code ec;
  fs::remove(fs::path(rd) / "status.json", ec);
  fs::remove(fs::path(rd) / "summary.json", ec);
  std::vector<std::string> args{"remedi", "--root", o.root, "run"};
  for (const auto& a : run.args()) args.push_back(a);
  // One thread per run: the runs fill the CPUs themselves, and a log writer thread per run
  // would make two runs on two cores compete for them (remedi run --log-thread).
  for (const char* a : {"--out", rd.c_str(), "--quiet", "--no-report", "--log-thread", "off"}) {
    args.emplace_back(a);
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string err_path = rd + "/stderr.txt";
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::setpgid(0, 0);
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    const int null_fd = ::open("/dev/null", O_RDWR);
    const int err_fd = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (null_fd >= 0) {
      ::dup2(null_fd, STDIN_FILENO);
      ::dup2(null_fd, STDOUT_FILENO);
    }
    if (err_fd >= 0) ::dup2(err_fd, STDERR_FILENO);
    ::execv(o.binary.c_str(), argv.data());
    std::fprintf(stderr, "remedi sweep: cannot start %s: %s\n", o.binary.c_str(),
                 std::strerror(errno));
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also from here: no race with a signal before the child's own call
  return pid;
}

// The run's outcome from its wait status; false when it was interrupted (SIGINT/SIGTERM
// from the sweep, or the child wrote "interrupted": true): no status, it runs again.
bool record(const std::string& dir, const Run& run, int wait_status, double wall_s) {
  const fs::path rd = runDir(dir, run);
  const json summary = readJsonFile(rd / "summary.json");
  if (summary.is_object() && summary.value("interrupted", false)) return false;
  json st;
  st["id"] = run.id;
  st["index"] = run.index;
  st["wall_s"] = wall_s;
  st["exit"] = nullptr;
  st["signal"] = nullptr;
  std::string outcome;
  if (WIFEXITED(wait_status)) {
    const int code = WEXITSTATUS(wait_status);
    st["exit"] = code;
    outcome = code == 0   ? "passed"
              : code == 1 ? "failed"
              : code == 2 ? "invalid"
              : code == 3 ? "io_error"
                          : "crashed";
  } else if (WIFSIGNALED(wait_status)) {
    const int sig = WTERMSIG(wait_status);
    if (sig == SIGINT || sig == SIGTERM) return false;
    st["signal"] = sig;
    outcome = "crashed";
  } else {
    outcome = "crashed";
  }
  st["outcome"] = outcome;
  st["message"] = lastLine(rd / "stderr.txt");
  writeTextFile(rd / "status.json", st.dump(1) + "\n");
  return true;
}

std::string duration(double s) {
  char buf[32];
  const long t = static_cast<long>(s + 0.5);
  if (t >= 3600) {
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  }
  return buf;
}

}  // namespace

bool runFinished(const std::string& dir, const Run& run) {
  const json st = readJsonFile(fs::path(runDir(dir, run)) / "status.json");
  return st.is_object() && st.contains("outcome");
}

LocalResult runLocal(const std::string& dir, const Plan& plan, const ExecOptions& o) {
  LocalResult res;
  std::vector<std::size_t> todo;
  for (const Run& r : plan.runs) {
    if (runFinished(dir, r)) {
      ++res.skipped;
    } else {
      todo.push_back(r.index);
    }
  }
  struct Child {
    std::size_t index;
    Clock::time_point start;
  };
  std::map<pid_t, Child> running;
  const auto t0 = Clock::now();
  auto last_draw = t0 - std::chrono::hours(1);
  const bool tty = ::isatty(STDERR_FILENO);
  std::size_t next = 0;
  bool forwarded = false;
  auto stopping = [&] { return o.stop && o.stop->load(); };
  auto draw = [&](bool final) {
    if (!o.progress) return;
    const auto now = Clock::now();
    if (!final && !tty && now - last_draw < std::chrono::seconds(5)) return;
    last_draw = now;
    const double el = std::chrono::duration<double>(now - t0).count();
    const std::size_t remaining = todo.size() - res.ran;
    std::string eta = "?";
    if (res.ran > 0)
      eta = duration(el / static_cast<double>(res.ran) * static_cast<double>(remaining));
    char line[256];
    std::snprintf(
        line, sizeof line,
        "sweep %s: %zu/%zu done (%zu failed), %zu running, %zu remaining, %s elapsed, ETA %s",
        plan.spec.name.c_str(), res.ran + res.skipped, plan.runs.size(), res.failed, running.size(),
        remaining, duration(el).c_str(), eta.c_str());
    std::fprintf(stderr, tty ? "\r\033[K%s" : "%s\n", line);
    if (tty && final) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  };
  while (true) {
    while (!stopping() && static_cast<int>(running.size()) < std::max(1, o.jobs) &&
           next < todo.size()) {
      const std::size_t i = todo[next++];
      running[launch(dir, plan.runs[i], o)] = {i, Clock::now()};
    }
    draw(false);
    if (running.empty()) break;
    int st = 0;
    const pid_t pid = ::waitpid(-1, &st, 0);
    if (pid < 0) {
      if (errno == EINTR) {
        if (stopping() && !forwarded) {
          for (const auto& [p, c] : running) ::kill(p, SIGINT);
          forwarded = true;
        }
        continue;
      }
      break;  // ECHILD: nothing left
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const Child c = it->second;
    running.erase(it);
    const double wall = std::chrono::duration<double>(Clock::now() - c.start).count();
    if (record(dir, plan.runs[c.index], st, wall)) {
      ++res.ran;
      const bool ok = WIFEXITED(st) && WEXITSTATUS(st) == 0;
      ok ? ++res.passed : ++res.failed;
    }
  }
  res.interrupted = stopping() && res.ran < todo.size();
  draw(true);
  return res;
}

int runTask(const std::string& dir, const Plan& plan, std::size_t index, const ExecOptions& o) {
  if (index >= plan.runs.size()) {
    throw scenarios::InputError("index: expected a run of the sweep, 0 ... " +
                                std::to_string(plan.runs.size() - 1) + ", got " +
                                std::to_string(index));
  }
  const Run& run = plan.runs[index];
  const auto start = Clock::now();
  const pid_t pid = launch(dir, run, o);
  int st = 0;
  bool forwarded = false;
  while (::waitpid(pid, &st, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
    if (o.stop && o.stop->load() && !forwarded) {
      ::kill(pid, SIGINT);
      forwarded = true;
    }
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  record(dir, run, st, wall);
  if (WIFEXITED(st)) return WEXITSTATUS(st) > 3 ? 4 : WEXITSTATUS(st);
  return 4;
}

}  // namespace remedi::sweep
