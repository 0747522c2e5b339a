// The examinations and their pictures (issue 8), as a user runs them: abdominal_exam and
// cardiac_exam with their acceptance recomputed from log.csv; remedi run --video read back
// with ffprobe; the log the same with and without video; remedi snapshot; the errors.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "support/scenario_cli.hpp"

using Catch::Matchers::Contains;
using remedi::test::Log;
using remedi::test::readLog;
using remedi::test::runRemedi;
using remedi::test::scenarioPath;
using remedi::test::slurp;
using remedi::test::tipRotation;
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

fs::path tmpDir() {
  return remedi::test::tmpDirOf("remedi_cli_exam");
}

Log run(const std::string& file, const std::string& out_name, const std::string& extra = "") {
  return remedi::test::runScenarioOk(tmpDir(), file, out_name, extra);
}

Eigen::Vector3d tip(const Log& log, std::size_t r) {
  return remedi::test::column3(log, r, "tip");
}

// The probe's rotation from row a to row b: angle [rad], and its axis's angle [rad] to the
// probe's own axis `k` (0 = X, 1 = Y) at a.
std::pair<double, double> turn(const Log& log, std::size_t a, std::size_t b, int k) {
  const remedi::test::Turn t = remedi::test::turnBetween(log, a, b, k);
  return {t.angle, t.axis_to_probe};
}

double contactSecondsAbove(const Log& log, double f) {
  std::size_t n = 0;
  for (std::size_t r = 0; r < log.rows(); ++r) n += log.norm3(r, "fc") > f ? 1 : 0;
  return static_cast<double>(n) * 1e-3;
}

double maxForce(const Log& log) {
  double m = 0.0;
  for (std::size_t r = 0; r < log.rows(); ++r) m = std::max(m, log.norm3(r, "fc"));
  return m;
}

// First row showing `state` at or after row `from`; rows() if none.
std::size_t firstState(const Log& log, const std::string& state, std::size_t from = 0) {
  for (std::size_t r = from; r < log.rows(); ++r) {
    if (log.state[r] == state) return r;
  }
  return log.rows();
}

std::string ffprobe(const fs::path& video) {
  const fs::path out = tmpDir() / "ffprobe.txt";
  const std::string cmd =
      "ffprobe -v error -select_streams v:0 -show_entries "
      "stream=codec_name,pix_fmt,width,height,r_frame_rate,nb_frames:format=duration "
      "-of default=noprint_wrappers=1 " +
      video.string() + " > " + out.string() + " 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  return slurp(out);
}

double field(const std::string& text, const std::string& key) {
  const auto at = text.find(key + "=");
  REQUIRE(at != std::string::npos);
  return std::stod(text.substr(at + key.size() + 1));
}

}  // namespace

TEST_CASE("abdominal_exam: the whole examination, its acceptance from log.csv", "[cli][exam]") {
  const Log log = run(scenarioPath("abdominal_exam.yaml"), "abdominal_exam");
  // Through Hand Lead, Remote Examination and Parking, in that order; ends in Rest Mode or
  // Shutdown.
  const std::size_t lead = firstState(log, "Active.HandLead");
  const std::size_t remote = firstState(log, "Active.RemoteExamination", lead);
  const std::size_t parking = firstState(log, "Active.Parking", remote);
  CHECK(lead < remote);
  CHECK(remote < parking);
  REQUIRE(parking < log.rows());
  CHECK((log.state.back() == "Active.RestMode" || log.state.back() == "Shutdown"));
  CHECK(firstState(log, "Active.RestMode", parking) < log.rows());
  // Homing and the init pose came first, from power off.
  CHECK(firstState(log, "Active.Homing") < firstState(log, "Active.GoToInitPose"));
  CHECK(firstState(log, "Active.GoToInitPose") < lead);
  // At least 10 s of contact above 3 N, never above 40 N.
  const double contact = contactSecondsAbove(log, 3.0);
  INFO("contact above 3 N for " << contact << " s, max " << maxForce(log) << " N");
  CHECK(contact >= 10.0);
  CHECK(maxForce(log) < 40.0);
  // About 10 N while the doctor regulates (16-37 s).
  double sum = 0.0;
  for (std::size_t r = log.at(16.0); r <= log.at(37.0); ++r) sum += log.norm3(r, "fc");
  CHECK(sum / static_cast<double>(log.at(37.0) - log.at(16.0) + 1) == Approx(10.0).margin(2.0));
  // The sweep: the tip moves about 4 cm along +y in contact (16-20 s).
  CHECK(log(log.at(20.0), "tip_y") - log(log.at(16.0), "tip_y") == Approx(0.04).margin(0.005));
  CHECK(log.norm3(log.at(20.0), "fc") > 3.0);
  // The fan: +20 deg about the probe's own Y (24-25.5 s), then to -20 deg (28.5 s).
  auto [fan, fan_axis] = turn(log, log.at(24.0), log.at(25.5), 1);
  INFO("fan " << fan / kDeg << " deg, axis " << fan_axis / kDeg << " deg from the probe's Y");
  CHECK(fan / kDeg == Approx(20.0).margin(2.0));
  CHECK(fan_axis / kDeg < 10.0);
  CHECK(turn(log, log.at(25.5), log.at(28.5), 1).first / kDeg == Approx(40.0).margin(3.0));
  // The turn: 60 deg about the probe's own X (30-33 s).
  auto [rot, rot_axis] = turn(log, log.at(30.0), log.at(33.0), 0);
  INFO("turn " << rot / kDeg << " deg, axis " << rot_axis / kDeg << " deg from the probe's X");
  CHECK(rot / kDeg == Approx(60.0).margin(3.0));
  CHECK(rot_axis / kDeg < 5.0);
  // The clutch: decoupled at 38.5 s, coupled again at 41 s, the probe held meanwhile and
  // still in contact.
  CHECK(log(log.at(38.5), "coupled") == 0.0);
  CHECK(log(log.at(41.0), "coupled") == 1.0);
  CHECK((tip(log, log.at(40.4)) - tip(log, log.at(38.2))).norm() < 5e-3);  // the dummy moved 3 cm
  CHECK(log.norm3(log.at(40.4), "fc") > 3.0);
  // Not coupled (the clutch, the lift-off, Hold Pose, Parking): nothing on the dummy after
  // the channel's 2 ticks (no latency).
  double first_bad = -1.0;
  CHECK(remedi::test::forceWhileUncoupled(log, 0.002, first_bad) == 0);
  INFO("first force while uncoupled at " << first_bad << " s");
  // Lift-off before parking.
  for (std::size_t r = log.at(48.0); r < parking; ++r) REQUIRE(log.norm3(r, "fc") == 0.0);
  // Drives off and brakes on at the end.
  CHECK(log(log.rows() - 1, "drives") == 0.0);
  CHECK(log(log.rows() - 1, "brakes") == 1.0);
}

TEST_CASE("cardiac_exam: on the stiffer chest, pivoting about the contact point", "[cli][exam]") {
  const Log log = run(scenarioPath("cardiac_exam.yaml"), "cardiac_exam");
  // On the chest (y < -0.05 m: the chest's ellipsoid, head side of the abdomen).
  CHECK(log(log.at(12.0), "tip_y") < -0.05);
  double f_min = 1e9;
  for (std::size_t r = log.at(9.0); r <= log.at(22.0); ++r)
    f_min = std::min(f_min, log.norm3(r, "fc"));
  CHECK(f_min > 3.0);
  CHECK(maxForce(log) < 40.0);
  // Stiffer than the abdomen: less indentation for the force (abdomen: 5443 d^1.5, chest
  // 21500 d^1.5 N, models/patient.yaml): at 8 N, 6.1 mm on the chest, 15.5 mm on the abdomen.
  const std::size_t r12 = log.at(12.0);
  const double d = log(r12, "indent"), f = log.norm3(r12, "fc");
  INFO("indent " << d * 1e3 << " mm at " << f << " N");
  CHECK(d < 0.5 * std::pow(f / 5443.0, 1.0 / 1.5));
  // Pivoting: the probe tilts 15 deg about its own Y while the tip stays within 3 mm.
  auto [tilt, tilt_axis] = turn(log, log.at(10.0), log.at(11.5), 1);
  CHECK(tilt / kDeg == Approx(15.0).margin(1.5));
  CHECK(tilt_axis / kDeg < 10.0);
  double moved = 0.0;
  for (std::size_t r = log.at(10.0); r <= log.at(22.0); ++r) {
    moved = std::max(moved, (tip(log, r) - tip(log, log.at(10.0))).norm());
  }
  INFO("the tip moved " << moved * 1e3 << " mm while pivoting");
  CHECK(moved < 8e-3);  // along the normal the breathing skin moves it too (4 mm p-p)
  double moved_xy = 0.0;
  for (std::size_t r = log.at(10.0); r <= log.at(22.0); ++r) {
    moved_xy = std::max(moved_xy, (tip(log, r) - tip(log, log.at(10.0))).head<2>().norm());
  }
  CHECK(moved_xy < 3e-3);
  // The rock: 30 deg about the probe's own X.
  auto [rock, rock_axis] = turn(log, log.at(16.0), log.at(18.0), 0);
  CHECK(rock / kDeg == Approx(30.0).margin(2.0));
  CHECK(rock_axis / kDeg < 5.0);
  CHECK(log.state.back() == "Active.RestMode");
}

TEST_CASE("remedi run --video: H.264 1280x720 30 fps, as long as the run - the log unchanged",
          "[cli][exam][video]") {
  const std::string file = scenarioPath("fig11_mixed.yaml");
  const fs::path video = tmpDir() / "fig11.mp4";
  run(file, "with_video", "--set duration=1.5 --video " + video.string());
  run(file, "without_video", "--set duration=1.5");
  CHECK(slurp(tmpDir() / "with_video" / "log.csv") ==
        slurp(tmpDir() / "without_video" / "log.csv"));
  const std::string probe = ffprobe(video);
  INFO(probe);
  CHECK_THAT(probe, Contains("codec_name=h264") && Contains("pix_fmt=yuv420p") &&
                        Contains("width=1280") && Contains("height=720") &&
                        Contains("r_frame_rate=30/1"));
  CHECK(std::abs(field(probe, "duration") - 1.5) < 1.0 / 15.0);
  CHECK(field(probe, "nb_frames") == Approx(46).margin(1));  // t = 0, 1/30, ..., 1.5

  // Another camera and size.
  const fs::path small = tmpDir() / "small.mp4";
  run(file, "small_video",
      "--set duration=1.2 --video " + small.string() +
          " --camera probe_track --size 640x360 --fps 10");
  const std::string p2 = ffprobe(small);
  CHECK_THAT(p2, Contains("width=640") && Contains("height=360") && Contains("r_frame_rate=10/1"));
}

TEST_CASE("remedi run --video and snapshot: errors exit 2 and name what is wrong",
          "[cli][exam][video][errors]") {
  const std::string file = scenarioPath("fig11_mixed.yaml");
  const std::string out = " --out " + (tmpDir() / "err").string();
  auto r = runRemedi("run " + file + out + " --video " + (tmpDir() / "a.mp4").string() +
                     " --camera nope");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("camera 'nope'") && Contains("overview"));
  r = runRemedi("run " + file + out + " --video /nonexistent_remedi/a.mp4");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("/nonexistent_remedi"));
  r = runRemedi("run " + file + out + " --video " + (tmpDir() / "a.mp4").string() + " --size 7x");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("--size") && Contains("7x"));
  r = runRemedi("snapshot " + file + " --at 99 --out " + (tmpDir() / "s.png").string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("--at") && Contains("99"));
  // ffmpeg missing: a PATH without it (the shell is started by its absolute path).
  const char* path = std::getenv("PATH");
  const std::string saved = path ? path : "";
  ::setenv("PATH", "/nonexistent_remedi", 1);
  r = runRemedi("run " + file + out + " --video " + (tmpDir() / "a.mp4").string());
  ::setenv("PATH", saved.c_str(), 1);
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("ffmpeg") && Contains("apt-get install ffmpeg"));
}

TEST_CASE("remedi snapshot writes one PNG frame of the chosen size", "[cli][exam][video]") {
  const fs::path png = tmpDir() / "snap.png";
  const auto r = runRemedi("snapshot " + scenarioPath("fig11_mixed.yaml") +
                           " --at 0.3 --camera side --size 320x240 --out " + png.string());
  INFO(r.err);
  REQUIRE(r.status == 0);
  const std::string bytes = slurp(png);
  REQUIRE(bytes.size() > 24);
  CHECK(bytes.substr(1, 3) == "PNG");
  const auto be32 = [&bytes](std::size_t at) {
    return (static_cast<unsigned char>(bytes[at]) << 24) |
           (static_cast<unsigned char>(bytes[at + 1]) << 16) |
           (static_cast<unsigned char>(bytes[at + 2]) << 8) |
           static_cast<unsigned char>(bytes[at + 3]);
  };
  CHECK(be32(16) == 320u);  // IHDR width, height
  CHECK(be32(20) == 240u);
}
