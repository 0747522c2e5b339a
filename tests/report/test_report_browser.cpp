// The run report in a real browser: headless chromium (Debian's, WebGL on SwiftShader)
// opens report.html from file:// and the tests read what it shows. Oracles: log.csv read by
// the tests' own reader (the states, the first failure), MuJoCo's kinematics of the scene
// (the replay's probe tip), the MJCF itself (the geoms drawn).
#include <mujoco/mujoco.h>
#include <png.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <string>

#include "headless_chromium.hpp"
#include "support/scenario_cli.hpp"

namespace {

using nlohmann::json;
using remedi::test::HeadlessChromium;
namespace fs = std::filesystem;

// [s] per browser session, start to close: a guard against a hung browser, not a speed
// bound (a session takes 3-10 s alone, and over 25 s beside another test on 2 loaded cores).
constexpr double kBrowserBudget = 90.0;

const fs::path& dir() {
  static const fs::path d = remedi::test::tmpDirOf("remedi_report_browser");
  return d;
}

std::string fileUrl(const fs::path& p) {
  return "file://" + fs::absolute(p).string();
}

// The distinct values of log.csv's state column, read straight from the file.
std::set<std::string> statesOf(const fs::path& log) {
  std::ifstream in(log);
  std::string line;
  std::getline(in, line);
  std::set<std::string> s;
  while (std::getline(in, line)) {
    const auto a = line.find(','), b = line.find(',', a + 1);
    s.insert(line.substr(a + 1, b - a - 1));
  }
  return s;
}

std::set<std::string> split(const std::string& s, char sep) {
  std::set<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    const auto e = s.find(sep, start);
    out.insert(s.substr(start, e == std::string::npos ? std::string::npos : e - start));
    if (e == std::string::npos) break;
    start = e + 1;
  }
  return out;
}

struct Rgb {
  int w = 0, h = 0;
  std::vector<unsigned char> px;
};
Rgb decodePng(const std::string& bytes) {
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  REQUIRE(png_image_begin_read_from_memory(&img, bytes.data(), bytes.size()) != 0);
  img.format = PNG_FORMAT_RGB;
  Rgb out;
  out.w = static_cast<int>(img.width);
  out.h = static_cast<int>(img.height);
  out.px.resize(PNG_IMAGE_SIZE(img));
  REQUIRE(png_image_finish_read(&img, nullptr, out.px.data(), 0, nullptr) != 0);
  return out;
}

// Colours (4 bits a channel) covering at least `share` of the pixels of a rectangle.
int distinctColours(const Rgb& im, int x0, int y0, int x1, int y1, double share,
                    double* top_share = nullptr) {
  std::map<int, int> bins;
  int n = 0;
  for (int y = std::max(0, y0); y < std::min(im.h, y1); ++y) {
    for (int x = std::max(0, x0); x < std::min(im.w, x1); ++x) {
      const unsigned char* p = &im.px[3 * (static_cast<std::size_t>(y) * im.w + x)];
      ++bins[(p[0] >> 4) << 8 | (p[1] >> 4) << 4 | (p[2] >> 4)];
      ++n;
    }
  }
  int count = 0, top = 0;
  for (const auto& [k, c] : bins) {
    if (c >= share * n) ++count;
    top = std::max(top, c);
  }
  if (top_share) *top_share = n ? static_cast<double>(top) / n : 1.0;
  return count;
}

// What the page shows, in one evaluation.
const char* kPageState = R"JS((function () {
  var q = function (s) { return document.querySelector(s); };
  var plots = {};
  document.querySelectorAll('[data-plot]').forEach(function (p) {
    plots[p.getAttribute('data-plot')] = +p.getAttribute('data-points');
  });
  var rows = Array.prototype.slice.call(document.querySelectorAll('#expectations tr[data-index]'));
  var canvas = q('#replay-view canvas'), r = canvas ? canvas.getBoundingClientRect() : null;
  var rp = q('#panel-replay');
  return {
    panels: document.body.getAttribute('data-panels'),
    js_errors: +document.body.getAttribute('data-js-errors'),
    cursor: +document.body.getAttribute('data-cursor'),
    plots: plots,
    states: q('#panel-state').getAttribute('data-states'),
    legend: q('#state-legend').textContent,
    rows: rows.map(function (tr) { return { index: +tr.getAttribute('data-index'), cls: tr.className,
                                            focus: tr.getAttribute('data-focus') }; }),
    frames: rp ? +rp.getAttribute('data-frames') : -1,
    geoms: rp ? +rp.getAttribute('data-geoms') : -1,
    webgl: rp ? rp.getAttribute('data-webgl') : null,
    canvas: r ? [r.left, r.top, r.right, r.bottom] : null
  };
})())JS";

// log.csv's tip_x, tip_y, tip_z at time t, read from the row of t (1 kHz, no decimation).
std::array<double, 3> logTipAt(const fs::path& log, double t) {
  std::ifstream in(log);
  std::string line;
  std::getline(in, line);
  const auto header = remedi::test::splitComma(line);
  const auto column = [&](const std::string& n) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), n) - header.begin());
  };
  const std::size_t row = static_cast<std::size_t>(std::lround(t * 1000.0));
  for (std::size_t r = 0; r <= row; ++r) std::getline(in, line);
  const auto cells = remedi::test::splitComma(line);
  REQUIRE(std::stod(cells[0]) == Approx(t).margin(1e-9));
  return {std::stod(cells[column("tip_x")]), std::stod(cells[column("tip_y")]),
          std::stod(cells[column("tip_z")])};
}

// Drags the header's slider to t [s].
std::string slideTo(double t) {
  return "(function () { var s = document.querySelector('#top input[type=range]'); s.value = '" +
         std::to_string(t) + "'; s.dispatchEvent(new Event('input')); })()";
}

// The replay's probe tip at frame k [m], summed from the page's delta-coded frames.
std::string tipAtFrame(int k) {
  return "(function () { var f = JSON.parse(document.getElementById('remedi-data').textContent)"
         ".scene.frames, a = [0, 0, 0]; for (var i = 0; i <= " +
         std::to_string(k) +
         "; ++i) for (var j = 0; j < 3; ++j) a[j] += f.tip[3 * i + j];"
         " return a.map(function (v) { return v / f.pos_scale; }); })()";
}

// The geoms MuJoCo's viewer draws by default (groups 0-2) of the primitive types.
int drawnGeoms() {
  char err[1000] = "";
  mjModel* m = mj_loadXML((std::string(REMEDI_TEST_ROOT) + "/models/remedi_scene.xml").c_str(),
                          nullptr, err, sizeof err);
  REQUIRE(m);
  int n = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    const int t = m->geom_type[g];
    const bool primitive = t == mjGEOM_PLANE || t == mjGEOM_SPHERE || t == mjGEOM_CAPSULE ||
                           t == mjGEOM_ELLIPSOID || t == mjGEOM_CYLINDER || t == mjGEOM_BOX;
    if (primitive && m->geom_group[g] <= 2) ++n;
  }
  mj_deleteModel(m);
  return n;
}

// MuJoCo's tip site at joint angles q, the oracle of the replay's poses.
std::array<double, 3> tipOfScene(const std::array<double, 7>& q) {
  char err[1000] = "";
  mjModel* m = mj_loadXML((std::string(REMEDI_TEST_ROOT) + "/models/remedi_scene.xml").c_str(),
                          nullptr, err, sizeof err);
  REQUIRE(m);
  mjData* d = mj_makeData(m);
  for (int i = 0; i < 7; ++i) {
    const int j = mj_name2id(m, mjOBJ_JOINT, ("joint" + std::to_string(i + 1)).c_str());
    d->qpos[m->jnt_qposadr[j]] = q[static_cast<std::size_t>(i)];
  }
  mj_kinematics(m, d);
  const int s = mj_name2id(m, mjOBJ_SITE, "tip");
  std::array<double, 3> p{d->site_xpos[3 * s], d->site_xpos[3 * s + 1], d->site_xpos[3 * s + 2]};
  mj_deleteData(d);
  mj_deleteModel(m);
  return p;
}

void requireNoErrors(const HeadlessChromium& b, const json& page) {
  for (const std::string& e : b.errors()) UNSCOPED_INFO(e);
  CHECK(b.errors().empty());
  CHECK(page["js_errors"] == 0);
}

}  // namespace

TEST_CASE("report in chromium: abdominal_exam with every panel and its data and its 3D replay") {
  const fs::path out = dir() / "abdominal";
  fs::create_directories(out);
  const auto r =
      remedi::test::runRemedi("run " + remedi::test::scenarioPath("abdominal_exam.yaml") +
                              " --out " + out.string() + " --quiet");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const fs::path html = out / "report.html";
  REQUIRE(fs::exists(html));
  CHECK(fs::file_size(html) <= 5'000'000);  // the issue's bound for this run

  HeadlessChromium browser(1400, 1000, kBrowserBudget);
  browser.open(fileUrl(html));
  REQUIRE(browser.waitFor("document.body.getAttribute('data-ready') === '1'", 45));
  const json page = browser.evaluate(kPageState);
  INFO(page.dump());
  requireNoErrors(browser, page);

  CHECK(split(page["panels"], '|') == std::set<std::string>{"verdict", "state", "force", "tip",
                                                            "joints", "teleop", "replay",
                                                            "readout"});
  std::vector<std::string> plots = {
      "state_band", "force",       "force_axes", "indent",   "tip_x",    "tip_y",       "tip_z",
      "tip_error",  "orientation", "teleop_x",   "teleop_y", "teleop_z", "teleop_force"};
  for (int j = 1; j <= 7; ++j) {
    plots.push_back("fe" + std::to_string(j));
    plots.push_back("tau" + std::to_string(j));
  }
  for (const std::string& p : plots) {
    INFO("plot " << p);
    REQUIRE(page["plots"].contains(p));
    CHECK(page["plots"][p].get<int>() >= (p == "state_band" ? 9 : 500));
  }
  // The band names every state of the log, and only those.
  const std::set<std::string> states = statesOf(out / "log.csv");
  CHECK(split(page["states"], '|') == states);
  for (const std::string& s : states)
    CHECK(page["legend"].get<std::string>().find(s) != std::string::npos);
  // All expectations listed, all passed; the cursor starts at 0.
  CHECK(page["rows"].size() == 10);  // abdominal_exam.yaml's 10, the image's two among them
  CHECK(page["cursor"] == 0.0);

  // The 3D replay: 30 Hz over 61 s, every primitive of the MJCF, drawn by WebGL.
  CHECK(page["webgl"] == "1");
  CHECK(page["frames"] == 1831);
  CHECK(page["geoms"] == drawnGeoms());
  // At 20 s (homed, in contact) the replay's tip is MuJoCo's tip of the logged q, which the
  // log's tip (the controller's FK of the same q) matches; 0.1 mm quantisation.
  const auto tip20 = browser.evaluate(tipAtFrame(600));
  const auto log20 = logTipAt(out / "log.csv", 20.0);
  for (std::size_t k = 0; k < 3; ++k)
    CHECK(tip20[k].get<double>() == Approx(log20[k]).margin(2e-4));
  // Before homing the encoders count from power-up: at t = 0 the replay shows the arm in
  // its parking support, MuJoCo's tip at q_park (the log's tip, FK of zeros, does not).
  const std::array<double, 7> q_park = {-M_PI / 2, 70 * M_PI / 180,  0, -140 * M_PI / 180,
                                        0,         -40 * M_PI / 180, 0};
  const auto parked = tipOfScene(q_park);
  const auto tip0 = browser.evaluate(tipAtFrame(0));
  for (std::size_t k = 0; k < 3; ++k)
    CHECK(tip0[k].get<double>() == Approx(parked[k]).margin(2e-4));
  // Homing latches the encoder offsets at 1.548-1.550 s (the logged angles jump by q_park):
  // the replay moves on smoothly, from frame 46 (1.533 s, unhomed) to the log's tip at
  // frame 47's time (1.567 s, homed, the controller's FK) by no more than the homing motion.
  const auto tip46 = browser.evaluate(tipAtFrame(46));
  const auto log47 = logTipAt(out / "log.csv", 1.567);
  double d2 = 0.0;
  for (std::size_t k = 0; k < 3; ++k) d2 += std::pow(tip46[k].get<double>() - log47[k], 2);
  CHECK(std::sqrt(d2) < 3e-3);

  // The shared cursor: the slider moves the replay.
  browser.evaluate(slideTo(20));
  CHECK(browser.waitFor(
      "document.getElementById('panel-replay').getAttribute('data-frame') === '600'", 2));

  // Not blank: the page has its colours, and the 3D view more than a background.
  const Rgb shot = decodePng(browser.screenshotPng());
  CHECK(shot.w == 1400);
  CHECK(distinctColours(shot, 0, 0, shot.w, shot.h, 0.001) >= 12);
  REQUIRE(page["canvas"].is_array());
  double top_share = 1.0;
  const int in_3d = distinctColours(shot, page["canvas"][0].get<int>(),
                                    page["canvas"][1].get<int>(), page["canvas"][2].get<int>(),
                                    page["canvas"][3].get<int>(), 0.005, &top_share);
  CHECK(in_3d >= 6);
  CHECK(top_share < 0.6);
}

TEST_CASE(
    "report in chromium: a joint-level run with its video and no tip and no teleoperation panel") {
  const fs::path out = dir() / "joint_level";
  fs::create_directories(out);
  const auto r =
      remedi::test::runRemedi("run " + remedi::test::scenarioPath("joint_tracking.yaml") +
                              " --out " + out.string() + " --quiet --set duration=2 --video " +
                              (out / "run.mp4").string() + " --size 320x180 --fps 10");
  INFO(r.err);
  REQUIRE(r.status == 0);
  HeadlessChromium browser(1280, 900, kBrowserBudget);
  browser.open(fileUrl(out / "report.html"));
  REQUIRE(browser.waitFor("document.body.getAttribute('data-ready') === '1'", 45));
  CHECK(browser.waitFor("document.querySelector('video').readyState >= 1", 5));
  const json page = browser.evaluate(kPageState);
  INFO(page.dump());
  requireNoErrors(browser, page);
  CHECK(split(page["panels"], '|') ==
        std::set<std::string>{"verdict", "state", "force", "joints", "video", "replay", "readout"});
  // The MP4 beside the report plays here: 21 frames at 10 fps, 320 px wide.
  const json video = browser.evaluate(
      "[document.querySelector('video').duration, "
      "document.querySelector('video').videoWidth]");
  CHECK(video[0].get<double>() == Approx(2.1).margin(0.11));
  CHECK(video[1] == 320);
  // The cursor moves the video (and the replay).
  browser.evaluate(slideTo(1.5));
  CHECK(browser.waitFor("Math.abs(document.querySelector('video').currentTime - 1.5) < 0.01", 3));
  CHECK(browser.waitFor(
      "document.getElementById('panel-replay').getAttribute('data-frame') === '45'", 2));
  CHECK(split(page["states"], '|') == std::set<std::string>{"JointLevel"});
  for (const char* p : {"fe1", "fe7", "tau1", "tau7", "force"}) {
    INFO(p);
    CHECK(page["plots"].value(p, 0) > 100);
  }
  CHECK_FALSE(page["plots"].contains("tip_x"));
  CHECK(page["frames"] == 61);  // 2 s at 30 Hz
}

TEST_CASE("report in chromium: a failed run opens at its first failed expectation") {
  const fs::path out = dir() / "failed";
  // Two failures, the later one first in the file, and one that holds.
  const std::string expect =
      "expect=[{name: below 8 N, signal: \"norm(fc)\", stat: max, below_N: 8},"
      " {name: no fault, signal: fault, stat: always, equals: \"\"},"
      " {name: below 5 N, signal: \"norm(fc)\", stat: max, below_N: 5}]";
  const auto r =
      remedi::test::runRemedi("run " + remedi::test::scenarioPath("press_abdomen.yaml") +
                              " --out " + out.string() + " --quiet --set '" + expect + "'");
  INFO(r.err);
  REQUIRE(r.status == 1);
  // The oracle: the first rows of log.csv at which |fc| reaches 5 N and 8 N.
  const remedi::test::Log log = remedi::test::readLog(out / "log.csv");
  const std::size_t at5 = log.first(0, [&](std::size_t k) { return log.norm3(k, "fc") >= 5.0; });
  const std::size_t at8 = log.first(0, [&](std::size_t k) { return log.norm3(k, "fc") >= 8.0; });
  REQUIRE(at5 < at8);
  REQUIRE(at8 < log.rows());

  HeadlessChromium browser(1280, 900, kBrowserBudget);
  browser.open(fileUrl(out / "report.html"));
  REQUIRE(browser.waitFor("document.body.getAttribute('data-ready') === '1'", 45));
  const json page = browser.evaluate(kPageState);
  INFO(page.dump());
  requireNoErrors(browser, page);
  CHECK(page["cursor"].get<double>() == Approx(log(at5, "t")).margin(1e-6));
  REQUIRE(page["rows"].size() == 3);
  CHECK(page["rows"][0]["index"] == 2);  // below 5 N: the first failure in time
  CHECK(page["rows"][0]["cls"] == "fail selected");
  CHECK(page["rows"][1]["index"] == 0);
  CHECK(std::stod(page["rows"][1]["focus"].get<std::string>()) ==
        Approx(log(at8, "t")).margin(1e-6));
  CHECK(page["rows"][2]["cls"] == "pass");
  const json badge = browser.evaluate("document.getElementById('verdict').textContent");
  CHECK(badge == "FAILED");
}
