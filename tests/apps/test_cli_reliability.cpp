// remedi run when things go wrong around it: a Ctrl-C during a video (to the process alone
// and to its whole process group), an encoder that dies, a disk that fills up, two runs into
// one folder, a killed re-run, a simulation that diverges. The verdicts are checked against
// what is on disk (the log's rows counted here, the MP4's frames counted by ffprobe), not
// against the runner's own account alone.
//
// REMEDI_TEST_BINARY=path overrides the binary under test (to show a test failing against
// an older build).
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/log_csv.hpp"
#include "support/run_command.hpp"
#include "support/scenario_cli.hpp"

using Catch::Matchers::Contains;
using remedi::test::scenarioPath;
using remedi::test::slurp;
using remedi::test::splitComma;
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

fs::path tmpDir() {
  static const fs::path dir = remedi::test::tmpDirOf("remedi_cli_reliability");
  return dir;
}

std::string binary() {
  const char* env = std::getenv("REMEDI_TEST_BINARY");
  return env && env[0] ? env : REMEDI_BINARY;
}

struct Shell {
  int status = -1;  // the script's exit status (the one of the remedi it waited for)
  std::string err;  // remedi's stderr
};

// Runs a /bin/sh script in which $REMEDI is the binary and $ERR the file for its stderr.
Shell shell(const std::string& script) {
  static int counter = 0;
  const fs::path err = tmpDir() / ("stderr_" + std::to_string(counter++) + ".txt");
  const fs::path file = tmpDir() / ("script_" + std::to_string(counter) + ".sh");
  std::ofstream(file) << "REMEDI='" << binary() << "'\nERR='" << err.string() << "'\n"
                      << script << "\n";
  const int raw = std::system(("/bin/sh " + file.string()).c_str());
  Shell r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.err = slurp(err);
  return r;
}

// A shell loop waiting (at most 60 s) until `condition` (a shell test) holds.
std::string waitUntil(const std::string& condition) {
  return "i=0; until " + condition +
         "; do i=$((i+1)); [ $i -gt 1200 ] && break; sleep 0.05; done\n";
}

// Starts `remedi ARGS` in the background (`prefix` before it, e.g. setsid), waits until
// `ready` holds and `after` more seconds, sends `kill KILL_ARGS` ($pid is remedi's), and
// returns remedi's exit status.
Shell runThenKill(const std::string& args, const std::string& ready, const std::string& kill_args,
                  const std::string& prefix = "", double after = 1.0) {
  return shell(prefix + " \"$REMEDI\" " + args + " >/dev/null 2>\"$ERR\" </dev/null &\npid=$!\n" +
               waitUntil(ready) + "sleep " + std::to_string(after) + "\nkill " + kill_args +
               "\nwait $pid\nexit $?");
}

json summaryOf(const fs::path& out) {
  const fs::path p = out / "summary.json";
  REQUIRE(fs::exists(p));
  const std::string text = slurp(p);
  INFO("summary.json: " << text);
  REQUIRE_FALSE(text.empty());
  return json::parse(text);
}

// log.csv checked as text: it ends with a newline, and every row has the header's number of
// cells. Returns the number of rows.
std::size_t wholeRows(const fs::path& log) {
  const std::string text = slurp(log);
  REQUIRE_FALSE(text.empty());
  CHECK(text.back() == '\n');
  std::ifstream in(log);
  std::string line;
  std::getline(in, line);
  const std::size_t cells = splitComma(line).size();
  std::size_t rows = 0, torn = 0;
  while (std::getline(in, line)) {
    ++rows;
    if (splitComma(line).size() != cells) ++torn;
  }
  CHECK(torn == 0);
  return rows;
}

// Frames in an MP4 as ffprobe decodes them; -1 when ffprobe is not installed or fails.
int framesInMp4(const fs::path& mp4) {
  const fs::path out = tmpDir() / "ffprobe.txt";
  const std::string cmd =
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=nb_read_frames -of csv=p=0 '" +
      mp4.string() + "' >'" + out.string() + "' 2>/dev/null";
  if (std::system(cmd.c_str()) != 0) return -1;
  try {
    return std::stoi(slurp(out));
  } catch (const std::exception&) {
    return -1;
  }
}

bool haveProgram(const std::string& name) {
  return std::system(("command -v " + name + " >/dev/null 2>&1").c_str()) == 0;
}

const std::string kHold = scenarioPath("joint_hold.yaml");

}  // namespace

TEST_CASE("An interrupted video run is marked interrupted and does not pass") {
  if (!haveProgram("ffmpeg")) {
    WARN("SKIP: no ffmpeg on PATH");
    return;
  }
  const fs::path out = tmpDir() / "video_int", mp4 = tmpDir() / "video_int.mp4";
  const Shell r =
      runThenKill("run " + kHold + " --out " + out.string() + " --set duration=30 --video " +
                      mp4.string() + " --size 320x240 --quiet",
                  "[ -e " + (out / "log.csv").string() + " ]", "-INT $pid");
  INFO(r.err);
  CHECK(r.status == 1);  // was 0: the video loop never told the run it was interrupted
  const json s = summaryOf(out);
  CHECK(s["interrupted"] == true);
  CHECK(s["passed"] == false);
  CHECK(s["sim_time_s"].get<double>() < 30.0);
  // The log holds the rows up to the interruption, whole.
  const std::size_t rows = wholeRows(out / "log.csv");
  CHECK(rows == s["metrics"]["log_rows"].get<std::size_t>());
  CHECK(rows < 30001);
  CHECK_THAT(r.err, Contains("interrupted"));
}

TEST_CASE("Ctrl-C to the process group during a video leaves a summary and a finished MP4") {
  if (!haveProgram("ffmpeg") || !haveProgram("setsid")) {
    WARN("SKIP: no ffmpeg or setsid on PATH");
    return;
  }
  const fs::path out = tmpDir() / "video_group", mp4 = tmpDir() / "video_group.mp4";
  // setsid: remedi leads a process group of its own, which then gets the SIGINT as a
  // terminal's Ctrl-C would send it (to every process in the foreground group).
  const Shell r =
      runThenKill("run " + kHold + " --out " + out.string() + " --set duration=30 --video " +
                      mp4.string() + " --size 320x240 --quiet",
                  "[ -e " + (out / "log.csv").string() + " ]", "-INT -$pid", "setsid");
  INFO(r.err);
  CHECK(r.status == 1);  // was 2 (ffmpeg killed, the next frame's write failed, no summary)
  const json s = summaryOf(out);
  CHECK(s["interrupted"] == true);
  CHECK(s["passed"] == false);
  REQUIRE(s.contains("video"));
  CHECK(s["video"]["complete"] == true);
  const int frames = s["video"]["frames"].get<int>();
  CHECK(frames > 0);
  const int decoded = framesInMp4(mp4);
  if (decoded < 0) {
    WARN("ffprobe missing or failed: the MP4's frames are not counted");
  } else {
    CHECK(decoded == frames);  // a finished file: every frame handed over is in it
  }
}

TEST_CASE("An encoder that dies mid-run leaves the run going and the video reported incomplete") {
  // A stand-in for ffmpeg that takes about four 320x240 frames, then quits with a message.
  const fs::path bin = tmpDir() / "fake_ffmpeg_bin";
  fs::create_directories(bin);
  std::ofstream(bin / "ffmpeg") << "#!/bin/sh\nhead -c 1000000 >/dev/null\n"
                                   "echo 'fake ffmpeg: giving up' >&2\nexit 1\n";
  fs::permissions(bin / "ffmpeg", fs::perms::owner_all);
  const fs::path out = tmpDir() / "video_dies";
  const Shell r =
      shell("PATH='" + bin.string() + "':\"$PATH\" \"$REMEDI\" run " + kHold + " --out " +
            out.string() + " --set duration=2 --video " + (tmpDir() / "dies.mp4").string() +
            " --size 320x240 --quiet >/dev/null 2>\"$ERR\"");
  INFO(r.err);
  CHECK(r.status == 3);  // was 2, with no summary
  CHECK_THAT(r.err, Contains("dies.mp4") && Contains("fake ffmpeg: giving up"));
  const json s = summaryOf(out);
  CHECK(s["passed"] == false);
  CHECK(s["interrupted"] == false);
  CHECK(s["video"]["complete"] == false);
  // Stopped early: the whole run would be 61 frames. How many went out before the pipe broke
  // depends on the pipe's and the encoder queue's buffering and on when the stand-in's shell
  // let go of the pipe (seen: 9 frames of 115 kB on a quiet machine, 17 under CI's load).
  CHECK(s["video"]["frames"].get<int>() < 61);
  REQUIRE(s["output_errors"].size() == 1);
  CHECK_THAT(s["output_errors"][0].get<std::string>(), Contains("video"));
  // The log is whole: all 2001 ticks.
  CHECK(wholeRows(out / "log.csv") == 2001);
  CHECK(s["metrics"]["log_rows"] == 2001);
}

namespace {

// A full disk's checks: exit 3, the log cut at a whole row, a summary that says how many
// rows are in it, a message naming log.csv and what was lost.
void checkLostLog(const Shell& r, const fs::path& out, const std::string& error_text) {
  INFO(r.err);
  CHECK(r.status == 3);  // was 2, "invalid input"
  CHECK_THAT(r.err, Contains("log.csv") && Contains(error_text) && Contains("lost"));
  const std::size_t rows = wholeRows(out / "log.csv");
  const json s = summaryOf(out);
  CHECK(s["passed"] == false);
  CHECK(s["finished"] == true);
  CHECK(s["metrics"]["ticks"] == 10001);
  CHECK(s["metrics"]["log_rows"].get<std::size_t>() == rows);  // the file's own count
  CHECK(rows > 100);
  CHECK(rows < 10001);
  REQUIRE(s["output_errors"].size() == 1);
  CHECK_THAT(s["output_errors"][0].get<std::string>(),
             Contains("log.csv") && Contains(std::to_string(rows) + " of 10001 rows"));
}

}  // namespace

TEST_CASE("A full disk leaves whole rows and a summary and exits 3 naming what was lost") {
  // A 1 MB tmpfs as --out (needs root and mount; skipped with a warning otherwise).
  const fs::path out = tmpDir() / "full_disk";
  fs::create_directories(out);
  if (::geteuid() != 0 ||
      std::system(("mount -t tmpfs -o size=1m tmpfs '" + out.string() + "' 2>/dev/null").c_str()) !=
          0) {
    WARN("SKIP: cannot mount a 1 MB tmpfs (needs root); the RLIMIT_FSIZE test covers the log");
    return;
  }
  struct Unmount {
    fs::path dir;
    ~Unmount() { (void)!std::system(("umount '" + dir.string() + "'").c_str()); }
  } unmount{out};
  const Shell r =
      shell("\"$REMEDI\" run " + kHold + " --out " + out.string() + " --quiet 2>\"$ERR\"");
  checkLostLog(r, out, "No space left on device");
}

TEST_CASE(
    "A file size limit (EFBIG) leaves whole rows and a summary and exits 3 naming what was lost") {
  // RLIMIT_FSIZE of 1 MB on the remedi process (prlimit; SIGXFSZ ignored, so that the write
  // fails with EFBIG instead of killing it): the same as a full disk for the log, no root.
  if (!haveProgram("prlimit")) {
    WARN("SKIP: no prlimit on PATH");
    return;
  }
  const fs::path out = tmpDir() / "file_size_limit";
  const Shell r = shell("trap '' XFSZ\nprlimit --fsize=1000000 \"$REMEDI\" run " + kHold +
                        " --out " + out.string() + " --quiet 2>\"$ERR\"");
  checkLostLog(r, out, "File too large");
}

TEST_CASE("A second run into a folder in use is refused and the first one keeps its log") {
  const fs::path out = tmpDir() / "two_runs";
  const std::string first = "\"$REMEDI\" run " + kHold + " --out " + out.string() +
                            " --set duration=4 --realtime --quiet >/dev/null 2>\"$ERR\" &\n"
                            "pid=$!\n" +
                            waitUntil("[ -e " + (out / "log.csv").string() + " ]");
  const std::string second_err = (tmpDir() / "second.err").string();
  const Shell r = shell(first + "\"$REMEDI\" run " + kHold + " --out " + out.string() +
                        " --set duration=1 --quiet >/dev/null 2>" + second_err +
                        "\nsecond=$?\nwait $pid\nfirst=$?\nexit $((first * 16 + second))");
  const std::string err2 = slurp(second_err);
  INFO("first: " << r.err << "\nsecond: " << err2);
  CHECK(r.status % 16 == 2);  // was 0: both ran, into the same log
  CHECK(r.status / 16 == 0);  // the first run is untouched
  CHECK_THAT(err2, Contains(out.string()) && Contains("locked"));
  const json s = summaryOf(out);
  CHECK(s["passed"] == true);
  CHECK(s["metrics"]["ticks"] == 4001);
  CHECK(wholeRows(out / "log.csv") == 4001);  // was 10,066-like interleavings
}

TEST_CASE("A killed re-run does not leave the previous run's verdict beside its log") {
  const fs::path out = tmpDir() / "killed_rerun";
  const Shell ok = shell("\"$REMEDI\" run " + kHold + " --out " + out.string() +
                         " --set duration=1.2 --quiet 2>\"$ERR\"");
  REQUIRE(ok.status == 0);
  REQUIRE(summaryOf(out)["passed"] == true);
  // The re-run, recognised by its scenario.yaml, killed (SIGKILL: no clean-up) mid-run.
  const Shell r = runThenKill(
      "run " + kHold + " --out " + out.string() + " --set duration=30 --realtime --quiet",
      "grep -q 'duration: 30' " + (out / "scenario.yaml").string() + " 2>/dev/null", "-KILL $pid",
      "", 0.5);
  CHECK(r.status == 128 + 9);
  CHECK_THAT(slurp(out / "scenario.yaml"), Contains("duration: 30"));
  if (fs::exists(out / "summary.json")) {  // a placeholder at most, never a verdict
    const json s = summaryOf(out);
    CHECK(s["passed"] == false);  // was true: the previous run's summary
    CHECK(s["finished"] == false);
  }
  // SIGKILL leaves what was flushed (nothing at all before the first 1 MiB), whole rows.
  if (!slurp(out / "log.csv").empty()) CHECK(wholeRows(out / "log.csv") < 30001);
  // The next run clears the killed one's leftovers (the summary's reserved temporary file).
  const Shell next = shell("\"$REMEDI\" run " + kHold + " --out " + out.string() +
                           " --set duration=1.2 --quiet 2>\"$ERR\"");
  CHECK(next.status == 0);
  CHECK_FALSE(fs::exists(out / "summary.json.tmp"));
  CHECK(summaryOf(out)["passed"] == true);
}

TEST_CASE("A diverged simulation fails the run with MuJoCo's warning and its time") {
  // A copy of models/ whose joint 7 has a NaN damping: MuJoCo warns at load and the state
  // blows up (q7 around -3e14 rad before the fix, and exit 0).
  const fs::path root = tmpDir() / "nan_root";
  fs::create_directories(root / "models");
  for (const auto& e : fs::directory_iterator(fs::path(REMEDI_TEST_ROOT) / "models")) {
    fs::copy_file(e.path(), root / "models" / e.path().filename(),
                  fs::copy_options::overwrite_existing);
  }
  std::string mjcf = slurp(root / "models" / "remedi_scene.xml");
  const std::size_t joint7 = mjcf.find("<joint name=\"joint7\"");
  REQUIRE(joint7 != std::string::npos);
  const std::size_t damping = mjcf.find("damping=\"", joint7);
  REQUIRE(damping != std::string::npos);
  const std::size_t value = damping + 9;
  mjcf.replace(value, mjcf.find('"', value) - value, "nan");
  std::ofstream(root / "models" / "remedi_scene.xml") << mjcf;

  // A scenario without expectations: only the divergence can fail it.
  const fs::path file = tmpDir() / "plain_hold.yaml";
  std::ofstream(file) << "name: plain_hold\nduration: 0.5\n";
  const fs::path out = tmpDir() / "diverged";
  const Shell r = shell("\"$REMEDI\" --root " + root.string() + " run " + file.string() +
                        " --out " + out.string() + " --quiet 2>\"$ERR\"");
  INFO(r.err.substr(0, 4000));
  CHECK(r.status == 1);  // was 0: the warning was only a metric
  CHECK_THAT(r.err, Contains("diverged") && Contains("NaN"));
  const json s = summaryOf(out);
  CHECK(s["passed"] == false);
  REQUIRE(s["divergence"].is_object());
  CHECK(s["divergence"]["kind"] == "physics_warning");
  CHECK_THAT(s["divergence"]["message"].get<std::string>(), Contains("NaN"));
  CHECK(s["divergence"]["t_s"].get<double>() >= 0.0);
  CHECK(s["divergence"]["t_s"].get<double>() <= 0.5);

  // The same scene without the NaN: no divergence (the check does not fire on a sane run).
  const fs::path sane = tmpDir() / "not_diverged";
  const Shell ok =
      shell("\"$REMEDI\" run " + file.string() + " --out " + sane.string() + " --quiet 2>\"$ERR\"");
  INFO(ok.err);
  CHECK(ok.status == 0);
  CHECK(summaryOf(sane)["divergence"].is_null());
}
