// remedi sweep: many runs of a scenario over parameters (docs/sweeps.md).
//   remedi sweep SWEEP.yaml --out DIR [--jobs N]      runs them here, N at a time
//   remedi sweep SWEEP.yaml --out DIR --slurm [...]   submits one Slurm job array
//   remedi sweep collect DIR                          sweep.csv, sweep.json, sweep.html
//   remedi sweep task DIR INDEX                       one run (what each array task does)
// Each run is a `remedi run` child process (this binary, /proc/self/exe) writing
// DIR/runs/<id>/; a failed, invalid or crashed run is recorded in its status.json and never
// hides the others; a second call skips the finished runs. Exit 0 when every run passed,
// 1 when one did not (or the sweep was interrupted), 2 on invalid input, 3 when an output
// could not be written.
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "remedi/report/report.hpp"
#include "remedi/report/sweep_report.hpp"
#include "remedi/scenarios/output_files.hpp"
#include "remedi/scenarios/yaml_util.hpp"
#include "remedi/sweep/collect.hpp"
#include "remedi/sweep/executor.hpp"
#include "remedi/sweep/files.hpp"
#include "remedi/sweep/sweep.hpp"

namespace remedi::app {

using sweep::readJsonFile;
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::atomic<bool> g_sweep_stop{false};
extern "C" void onSweepSignal(int) {
  g_sweep_stop.store(true);
}

// SIGINT and SIGTERM (a Ctrl-C, scancel) set the stop flag; without SA_RESTART, so that the
// executor's waitpid returns and passes the signal on to its children.
class SweepSignals {
 public:
  SweepSignals() {
    struct sigaction sa {};
    sa.sa_handler = onSweepSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;
    sigaction(SIGINT, &sa, &int_);
    sigaction(SIGTERM, &sa, &term_);
  }
  ~SweepSignals() {
    sigaction(SIGINT, &int_, nullptr);
    sigaction(SIGTERM, &term_, nullptr);
  }
  SweepSignals(const SweepSignals&) = delete;
  SweepSignals& operator=(const SweepSignals&) = delete;

 private:
  struct sigaction int_ {};
  struct sigaction term_ {};
};

std::string selfExe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("/proc/self/exe") : p.string();
}

std::string jsDir() {
  const char* env = std::getenv("REMEDI_JS_DIR");
  return env && *env ? env : "/usr/share/javascript";
}

std::string shellQuote(const std::string& s) {
  std::string o = "'";
  for (char c : s) {
    if (c == '\'') {
      o += "'\\''";
    } else {
      o += c;
    }
  }
  return o + "'";
}

sweep::Plan readPlan(const std::string& dir) {
  const fs::path p = fs::path(dir) / "sweep.plan.json";
  const json j = readJsonFile(p);
  if (j.is_null()) {
    throw scenarios::InputError(dir +
                                ": expected a sweep's output folder (remedi sweep ... --out " +
                                dir + "), got no readable sweep.plan.json");
  }
  return sweep::planFromJson(j, p.string());
}

// The plan in DIR: written by the first call; a second call must plan the same runs
// (resume), else DIR belongs to another sweep.
void writeOrCheckPlan(const std::string& dir, const sweep::Plan& plan) {
  const fs::path p = fs::path(dir) / "sweep.plan.json";
  json mine = sweep::toJson(plan);
  const json old = readJsonFile(p);
  if (!old.is_null()) {
    json a = mine, b = old;
    a.erase("file");
    a.erase("description");
    if (b.is_object()) {
      b.erase("file");
      b.erase("description");
    }
    if (a != b) {
      throw scenarios::InputError(
          "--out " + dir +
          ": expected a new folder or one of this same sweep (to resume it), got the folder of "
          "another sweep (its sweep.plan.json plans other runs)");
    }
    return;
  }
  const fs::path tmp = p.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << mine.dump(1) << "\n";
    if (!out)
      throw scenarios::OutputError(p.string() + ": expected a writable file, got a write error");
  }
  fs::rename(tmp, p);
}

// sweep.csv, sweep.json, the failed runs' own reports and sweep.html.
int collectAll(const GlobalOptions& global, const std::string& dir, const sweep::Plan& plan,
               bool run_reports, bool quiet) {
  sweep::Collected c = sweep::collect(dir, plan);
  if (run_reports) {
    for (const auto& r : plan.runs) {
      const fs::path rd = sweep::runDir(dir, r);
      const json st = readJsonFile(rd / "status.json");
      std::error_code ec;
      if (!st.is_object() || st.value("outcome", std::string()) != "failed" ||
          fs::exists(rd / "report.html", ec) || !fs::exists(rd / "log.csv", ec)) {
        continue;
      }
      report::ReportOptions o;
      o.dir = rd.string();
      o.scene_path = global.scene();
      o.js_dir = jsDir();
      o.generator = std::string("remedi ") + REMEDI_VERSION;
      try {
        report::writeReport(o);
      } catch (const std::exception& e) {
        std::cerr << "remedi sweep: " << rd.string() << "/report.html: not written: " << e.what()
                  << "\n";
      }
    }
    c = sweep::collect(dir, plan);  // with the report links
  }
  report::SweepReportOptions ro;
  ro.path = (fs::path(dir) / "sweep.html").string();
  ro.js_dir = jsDir();
  ro.generator = std::string("remedi ") + REMEDI_VERSION;
  ro.sweep = c.sweep;
  ro.runs = c.runs_table;
  try {
    report::writeSweepReport(ro);
  } catch (const report::ReportOutputError& e) {
    throw scenarios::OutputError(e.what());
  }
  if (!quiet) {
    std::ostringstream line;
    line << "sweep " << plan.spec.name << ": " << c.passed << "/" << c.finished
         << " finished runs passed";
    const json& w = c.sweep["wilson95"];
    if (w.is_array()) {
      char buf[96];
      std::snprintf(buf, sizeof buf, " (%.1f %%, Wilson 95 %% [%.1f, %.1f] %%)",
                    100.0 * c.sweep["pass_rate"].get<double>(), 100.0 * w[0].get<double>(),
                    100.0 * w[1].get<double>());
      line << buf;
    }
    if (c.not_run) line << ", " << c.not_run << " not run";
    std::cout << line.str() << "\n"
              << "outputs: " << dir << "/sweep.csv, sweep.json, sweep.html\n";
  }
  return c.not_run == 0 && c.passed == c.finished ? kExitOk : kExitFailed;
}

// "0-3,5,7-9": the indices of the runs not finished yet, as sbatch --array takes them.
std::string arrayList(const std::vector<std::size_t>& idx) {
  std::string s;
  for (std::size_t i = 0; i < idx.size();) {
    std::size_t j = i;
    while (j + 1 < idx.size() && idx[j + 1] == idx[j] + 1) ++j;
    if (!s.empty()) s += ",";
    s += std::to_string(idx[i]);
    if (j > i) s += "-" + std::to_string(idx[j]);
    i = j + 1;
  }
  return s;
}

struct SweepOptions {
  std::string file, out;
  int jobs = 0;
  bool slurm = false, wait = false, quiet = false, no_run_reports = false, dry_run = false;
  std::string partition, time, binary, sbatch = "sbatch";
  int max_running = 0;  // --max-running: sbatch --array=...%N
  std::vector<std::string> sbatch_args;
};

int submitSlurm(const GlobalOptions& global, const std::string& dir, const sweep::Plan& plan,
                const SweepOptions& o) {
  std::vector<std::size_t> todo;
  for (const auto& r : plan.runs) {
    if (!sweep::runFinished(dir, r)) todo.push_back(r.index);
  }
  if (todo.empty()) {
    if (!o.quiet) std::cout << "sweep " << plan.spec.name << ": every run is finished\n";
    return collectAll(global, dir, plan, !o.no_run_reports, o.quiet);
  }
  fs::create_directories(fs::path(dir) / "slurm");
  const std::string binary = o.binary.empty() ? selfExe() : o.binary;
  std::ostringstream sh;
  sh << "#!/bin/sh\n"
     << "# One run of the sweep '" << plan.spec.name << "' per array task (docs/sweeps.md):\n"
     << "# the task runs `remedi run` for its index into the shared folder below and records\n"
     << "# its outcome in runs/<id>/status.json. Written by remedi sweep --slurm.\n"
     << "#SBATCH --job-name=remedi-" << plan.spec.name << "\n"
     << "#SBATCH --output=" << dir << "/slurm/%A_%a.out\n"
     << "#SBATCH --ntasks=1\n"
     << "#SBATCH --cpus-per-task=1\n";
  if (!o.partition.empty()) sh << "#SBATCH --partition=" << o.partition << "\n";
  if (!o.time.empty()) sh << "#SBATCH --time=" << o.time << "\n";
  sh << "exec " << shellQuote(binary) << " --root " << shellQuote(global.root) << " sweep task "
     << shellQuote(dir) << " \"$SLURM_ARRAY_TASK_ID\"\n";
  const fs::path script = fs::path(dir) / "sweep.sbatch";
  {
    std::ofstream out(script, std::ios::trunc);
    out << sh.str();
    if (!out)
      throw scenarios::OutputError(script.string() +
                                   ": expected a writable file, got a write error");
  }
  fs::permissions(script, fs::perms::owner_all | fs::perms::group_read | fs::perms::others_read);
  std::string cmd = shellQuote(o.sbatch) + " --parsable --array=" + arrayList(todo);
  if (o.max_running > 0) cmd += "%" + std::to_string(o.max_running);
  for (const auto& a : o.sbatch_args) cmd += " " + shellQuote(a);
  cmd += " " + shellQuote(script.string());
  if (!o.quiet) {
    std::cout << "sweep " << plan.spec.name << ": submitting " << todo.size() << " of "
              << plan.runs.size() << " runs: " << cmd << "\n"
              << std::flush;
  }
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) throw scenarios::InputError("--slurm: expected to run sbatch, got no process");
  std::string output;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p)) output += buf;
  const int st = ::pclose(p);
  const std::string job = output.substr(0, output.find_first_of(";\n"));
  if (job.empty() || job.find_first_not_of("0123456789") != std::string::npos) {
    throw scenarios::InputError(
        "--slurm: expected sbatch to submit the job array (is Slurm "
        "running? scripts/slurm-local.sh start), got exit status " +
        std::to_string(WEXITSTATUS(st)) + " and '" + output + "'");
  }
  {
    std::ofstream(fs::path(dir) / "slurm" / "jobs.txt", std::ios::app)
        << job << " " << arrayList(todo) << "\n";
  }
  if (!o.quiet) std::cout << "submitted job array " << job << " (" << todo.size() << " tasks)\n";
  if (!o.wait) {
    if (!o.quiet) {
      std::cout << "when it is done (squeue -j " << job << " is empty): remedi sweep collect "
                << dir << "\n";
    }
    return kExitOk;
  }
  // Wait until squeue no longer lists the job (sbatch --wait polls at up to 32 s apart).
  // A node that died leaves its runs without status: collect reports them as not run.
  const std::string poll = "squeue -h -j " + job + " -o %i 2>/dev/null";
  while (!g_sweep_stop.load()) {
    FILE* q = ::popen(poll.c_str(), "r");
    if (!q) break;
    std::string listed;
    while (std::fgets(buf, sizeof buf, q)) listed += buf;
    const int qs = ::pclose(q);
    if (qs != 0 || listed.find_first_not_of(" \n") == std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  return collectAll(global, dir, plan, !o.no_run_reports, o.quiet);
}

}  // namespace

void addSweepCommand(CLI::App& app, const GlobalOptions& global, Runner& selected) {
  auto o = std::make_shared<SweepOptions>();
  auto* cmd = app.add_subcommand(
      "sweep",
      "many runs of a scenario over parameters (docs/sweeps.md): here on every core, or as a "
      "Slurm job array; `sweep collect DIR` aggregates");
  cmd->add_option("sweep", o->file, "sweep file (YAML; see docs/sweeps.md)");
  cmd->add_option("--out", o->out, "output folder (default: <root>/renders/sweeps/<name>/)");
  cmd->add_option("--jobs,-j", o->jobs, "runs at a time (default: every core)")
      ->check(CLI::Range(1, 4096));
  cmd->add_flag("--slurm", o->slurm, "submit the runs as one Slurm job array (sbatch --array)");
  cmd->add_option("--partition", o->partition, "with --slurm: the partition (sbatch --partition)");
  cmd->add_option("--time", o->time, "with --slurm: each task's time limit (sbatch --time)");
  cmd->add_option("--binary", o->binary,
                  "with --slurm: the remedi binary the tasks run (default: this one; it must be "
                  "at that path on the compute nodes)");
  cmd->add_option("--max-running", o->max_running,
                  "with --slurm: at most N tasks of the array at a time (sbatch --array=...%N)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--sbatch-arg", o->sbatch_args,
                  "with --slurm: one more sbatch argument; repeatable")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_flag("--wait", o->wait,
                "with --slurm: wait for the job array (sbatch --wait), then collect");
  cmd->add_flag("--quiet", o->quiet, "no progress line and no summary");
  cmd->add_flag("--dry-run", o->dry_run,
                "check the sweep file and print its runs' count and cells; run and write nothing");
  cmd->add_flag("--no-run-reports", o->no_run_reports,
                "do not write the failed runs' own report.html");

  struct CollectOptions {
    std::string dir;
    bool quiet = false, no_run_reports = false;
  };
  auto co = std::make_shared<CollectOptions>();
  auto* collect = cmd->add_subcommand(
      "collect",
      "aggregate a sweep's runs (also a partial one): DIR/sweep.csv, sweep.json, sweep.html");
  collect->add_option("dir", co->dir, "the sweep's output folder")->required();
  collect->add_flag("--quiet", co->quiet, "print nothing");
  collect->add_flag("--no-run-reports", co->no_run_reports,
                    "do not write the failed runs' own report.html");
  collect->callback([&global, &selected, co] {
    selected = [&global, co]() -> int {
      const sweep::Plan plan = readPlan(co->dir);
      return collectAll(global, co->dir, plan, !co->no_run_reports, co->quiet);
    };
  });

  struct TaskOptions {
    std::string dir;
    std::size_t index = 0;
  };
  auto to = std::make_shared<TaskOptions>();
  auto* task = cmd->add_subcommand(
      "task", "run one run of a planned sweep, by its index (what each Slurm array task does)");
  task->add_option("dir", to->dir, "the sweep's output folder")->required();
  task->add_option("index", to->index, "the run's index (SLURM_ARRAY_TASK_ID)")->required();
  task->callback([&global, &selected, to] {
    selected = [&global, to]() -> int {
      const sweep::Plan plan = readPlan(to->dir);
      sweep::ExecOptions e;
      e.binary = "/proc/self/exe";  // the child's own: this very binary, even if rebuilt since
      e.root = global.root;
      e.progress = false;
      e.stop = &g_sweep_stop;
      SweepSignals signals;
      return sweep::runTask(to->dir, plan, to->index, e);
    };
  });

  cmd->callback([&global, &selected, o, cmd, collect, task] {
    if (cmd->got_subcommand(collect) || cmd->got_subcommand(task)) return;
    selected = [&global, o]() -> int {
      if (o->file.empty()) {
        throw scenarios::InputError(
            "sweep: expected a sweep file (or `collect DIR`, `task DIR INDEX`), got none");
      }
      if (!o->slurm && (!o->partition.empty() || !o->time.empty() || o->wait ||
                        o->max_running > 0 || !o->sbatch_args.empty() || !o->binary.empty())) {
        throw scenarios::InputError(
            "--partition/--time/--wait/--binary/--sbatch-arg: expected --slurm, got the local "
            "executor");
      }
      if (o->slurm && o->jobs > 0) {
        throw scenarios::InputError(
            "--jobs: expected the local executor, got --slurm (Slurm schedules the tasks)");
      }
      const sweep::SweepSpec spec = sweep::loadSweep(o->file, global.root);
      const sweep::Plan plan = sweep::planSweep(spec);
      if (o->dry_run) {
        std::cout << "sweep " << spec.name << ": " << plan.runs.size() << " runs in " << plan.cells
                  << " cells";
        for (const auto& a : plan.cell_axes)
          std::cout << (&a == &plan.cell_axes[0] ? " over " : " x ") << a;
        std::cout << "\n";
        if (!plan.runs.empty()) {
          std::cout << "first run: remedi run";
          for (const auto& a : plan.runs[0].args()) std::cout << " " << shellQuote(a);
          std::cout << "\n";
        }
        return kExitOk;
      }
      std::string dir = o->out.empty() ? global.root + "/renders/sweeps/" + spec.name : o->out;
      fs::create_directories(dir);
      dir = fs::absolute(dir).lexically_normal().string();
      if (!dir.empty() && dir.back() == '/') dir.pop_back();
      scenarios::FolderLock lock(dir);  // one sweep command per folder at a time
      writeOrCheckPlan(dir, plan);
      if (o->slurm) {
        SweepSignals signals;  // a Ctrl-C ends --wait (the job array runs on)
        return submitSlurm(global, dir, plan, *o);
      }
      sweep::ExecOptions e;
      e.binary = "/proc/self/exe";  // the child's own: this very binary, even if rebuilt since
      e.root = global.root;
      const unsigned cores = std::thread::hardware_concurrency();
      e.jobs = o->jobs > 0 ? o->jobs : static_cast<int>(cores ? cores : 1);
      e.progress = !o->quiet;
      e.stop = &g_sweep_stop;
      sweep::LocalResult r;
      {
        SweepSignals signals;
        r = sweep::runLocal(dir, plan, e);
      }
      if (r.interrupted) {
        std::cerr << "remedi sweep: interrupted: " << r.ran << " runs finished now, " << r.skipped
                  << " before; the same command resumes the others\n";
      }
      const int status = collectAll(global, dir, plan, !o->no_run_reports, o->quiet);
      return r.interrupted ? kExitFailed : status;
    };
  });
}

}  // namespace remedi::app
