#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>

#include "remedi/sim/plant.hpp"
#include "remedi/sim/renderer.hpp"
#include "remedi/sim/tissue.hpp"
#include "remedi/sim/video_writer.hpp"
#include "support/mujoco_fixture.hpp"

using namespace remedi;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

// The probe resting on the abdomen, a few mm into the skin.
const Vector7d kContactPose =
    (Vector7d() << -0.3105, 0.2404, 0.2330, -0.8885, 0.0542, -0.9401, -1.7613).finished();

// A fresh folder under the temporary directory, removed at the end of the test unless
// REMEDI_KEEP_TEST_OUTPUT is set (to look at the video).
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    if (std::getenv("REMEDI_KEEP_TEST_OUTPUT")) {
      std::fprintf(stderr, "kept %s\n", path.c_str());
    } else {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  }
};

// Sets an environment variable for the scope of the object.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old_) {
      ::setenv(name_, old_->c_str(), 1);
    } else {
      ::unsetenv(name_);
    }
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

// Output of a shell command (the test's own fixed paths, no user input).
std::string capture(const std::string& command) {
  std::string out;
  FILE* pipe = ::popen(command.c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buffer[4096];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0) out.append(buffer, n);
  CHECK(::pclose(pipe) == 0);
  return out;
}

// Gravity compensation, the probe pushed down into the skin by `push` [N] through the tip
// Jacobian, joint damping, and a wrist PD about q0 that keeps the probe upright.
Vector7d pressTorque(const sim::Plant& plant, const Vector7d& q0, double push) {
  const Vector7d stiffness = (Vector7d() << 0, 0, 0, 0, 10, 10, 5).finished();
  const Vector3d f_S0(0.0, 0.0, -push);
  return plant.gravityTorque(plant.q()) + plant.tipJacobian().topRows<3>().transpose() * f_S0 +
         stiffness.cwiseProduct(q0 - plant.q()) - 3.0 * plant.dq();
}

sim::OverlayInfo overlayFor(const sim::Plant& plant, const sim::TissueContact& tissue) {
  sim::OverlayInfo info;
  info.t = plant.time();
  info.state = "RemoteExamination";
  info.f_S0_contact = tissue.truth().f_S0;
  info.contact_force = tissue.truth().f_S0.norm();
  info.pedal = true;
  info.coupled = true;
  info.orientation_method = "mixed";
  return info;
}

double meanAbsDifference(const std::vector<unsigned char>& a, const std::vector<unsigned char>& b) {
  double sum = 0.0;
  for (size_t i = 0; i < a.size(); ++i) sum += std::abs(int(a[i]) - int(b[i]));
  return sum / double(a.size());
}

std::vector<unsigned char> readBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE_METHOD(test::MujocoTest, "A rendered run becomes an H.264 MP4 that ffprobe reads back") {
  TempDir dir("remedi_video_test");
  const fs::path video = dir.path / "run.mp4";
  sim::Plant plant(test::projectPath("models/remedi_scene.xml"));
  sim::TissueContact tissue(plant, sim::PatientParams{});
  plant.reset(kContactPose);
  // Big enough for the overlay to leave the probe in view. Without multisampling and
  // shadows, which cost llvmpipe about 5x together and change edges and shading only.
  constexpr int w = 640, h = 360;
  sim::Renderer renderer(plant.model(), w, h, {.multisamples = 0, .shadows = false});
  renderer.setCamera("probe_track");
  constexpr int kFrames = 15, kKeptFrame = 10;
  std::vector<unsigned char> kept;
  {
    sim::VideoWriter writer(video.string(), {.width = w, .height = h, .fps = 30});
    for (int frame = 0; frame < kFrames; ++frame) {
      for (int i = 0; i < 33; ++i) {  // 1 kHz physics, 30 fps video
        plant.setJointTorque(pressTorque(plant, kContactPose, 20.0));
        plant.step();
      }
      const sim::OverlayInfo info = overlayFor(plant, tissue);
      renderer.render(plant.model(), plant.data(), &info);
      writer.write(renderer.rgb());
      if (frame == kKeptFrame) kept = renderer.rgb();
    }
    CHECK(writer.framesWritten() == kFrames);
    writer.close();
    CHECK_FALSE(writer.isOpen());
  }
  INFO("contact force " << tissue.truth().f_S0.transpose() << " N");
  CHECK(tissue.truth().f_S0.z() > 3.0);  // the frames show a real contact
  requireNoWarnings(plant);

  const auto probe = nlohmann::json::parse(
      capture("ffprobe -v error -select_streams v:0 -show_entries "
              "stream=codec_name,width,height,pix_fmt,r_frame_rate,nb_frames -of json '" +
              video.string() + "'"));
  REQUIRE(probe["streams"].size() == 1);
  const auto& s = probe["streams"][0];
  CHECK(s["codec_name"] == "h264");
  CHECK(s["width"] == w);
  CHECK(s["height"] == h);
  CHECK(s["pix_fmt"] == "yuv420p");
  CHECK(s["r_frame_rate"] == "30/1");
  CHECK(s["nb_frames"] == std::to_string(kFrames));

  // Round trip: a decoded frame is the rendered one, up to H.264 and 4:2:0 chroma losses.
  const fs::path raw = dir.path / "frame.rgb";
  capture("ffmpeg -v error -y -i '" + video.string() + "' -vf 'select=eq(n\\," +
          std::to_string(kKeptFrame) + ")' -frames:v 1 -f rawvideo -pix_fmt rgb24 '" +
          raw.string() + "'");
  const auto decoded = readBytes(raw);
  REQUIRE(decoded.size() == kept.size());
  CHECK(meanAbsDifference(decoded, kept) < 4.0);
}

TEST_CASE("VideoWriter refuses what ffmpeg would fail on, before starting it") {
  TempDir dir("remedi_video_errors");
  const sim::VideoOptions small{.width = 64, .height = 48};
  SECTION("a missing folder") {
    const std::string path = (dir.path / "no_such_folder" / "v.mp4").string();
    CHECK_THROWS_MATCHES(
        sim::VideoWriter(path, small), sim::VideoError,
        Catch::Matchers::Message("video output " + path + ": expected an existing folder " +
                                 (dir.path / "no_such_folder").string() + ", found none"));
  }
  SECTION("a file where the folder should be") {
    std::ofstream(dir.path / "plain_file") << "x";
    CHECK_THROWS_WITH(sim::VideoWriter((dir.path / "plain_file" / "v.mp4").string(), small),
                      Contains("to be a folder, found a file"));
  }
  SECTION("a folder as the output path") {
    CHECK_THROWS_WITH(sim::VideoWriter(dir.path.string(), small),
                      Contains("expected a file path, found a folder"));
  }
  SECTION("an odd frame size") {
    CHECK_THROWS_WITH(sim::VideoWriter((dir.path / "v.mp4").string(), {.width = 65, .height = 48}),
                      Contains("even width and height") && Contains("65x48"));
  }
  SECTION("ffmpeg missing from PATH") {
    const fs::path empty = dir.path / "empty_bin";
    fs::create_directories(empty);
    {
      ScopedEnv path("PATH", empty.string());
      CHECK(sim::findOnPath("ffmpeg").empty());
      CHECK_THROWS_WITH(
          sim::VideoWriter((dir.path / "v.mp4").string(), small),
          Contains("expected the program 'ffmpeg'") && Contains("on PATH (" + empty.string()));
    }
    CHECK_FALSE(sim::findOnPath("ffmpeg").empty());  // PATH is back
  }
  CHECK_FALSE(fs::exists(dir.path / "v.mp4"));
}

TEST_CASE("VideoWriter reports ffmpeg's failures with its own words") {
  TempDir dir("remedi_video_failures");
  const std::string path = (dir.path / "v.mp4").string();
  const std::vector<unsigned char> frame(64 * 48 * 3, 128);
  SECTION("a wrong frame size") {
    sim::VideoWriter writer(path, {.width = 64, .height = 48});
    CHECK_THROWS_WITH(writer.write(frame.data(), frame.size() - 3),
                      Contains("expected frames of 9216 bytes (64x48 RGB), got 9213"));
    writer.write(frame);
    writer.close();
    CHECK_THROWS_WITH(writer.write(frame), Contains("found it closed"));
  }
  SECTION("ffmpeg exits with an error: the status and its last lines") {
    // x264 rejects the preset once the first frame arrives; ffmpeg then stops reading, so
    // either a write meets a closed pipe (SIGPIPE must not kill us) or close() sees the exit.
    sim::VideoWriter writer(path, {.width = 64, .height = 48, .preset = "no_such_preset"});
    std::string message;
    try {
      for (int i = 0; i < 2000; ++i) writer.write(frame);
      writer.close();
    } catch (const sim::VideoError& e) {
      message = e.what();
    }
    CHECK_THAT(message, Contains("exit status 1") && Contains("no_such_preset"));
    CHECK_FALSE(writer.isOpen());
  }
  SECTION("a program that exits at once without a word") {
    sim::VideoWriter writer(path, {.width = 64, .height = 48, .program = "false"});
    CHECK_THAT(writer.commandLine(), Contains("-c:v libx264 -pix_fmt yuv420p -preset veryfast") &&
                                         Contains("-crf 22 -x264-params subme=1"));
    CHECK_THROWS_WITH(
        [&] {
          for (int i = 0; i < 2000; ++i) writer.write(frame);
          writer.close();
        }(),
        Contains("found the pipe closed by ffmpeg") && Contains("exit status 1") &&
            Contains("no message"));
  }
}

namespace {

// A test card of 8 x 8 tiles in colours that tell the channels apart (primaries, secondaries,
// greys, skin and gown tones), RGB, top row first.
std::vector<unsigned char> tileCard(int w, int h) {
  static const unsigned char kColours[][3] = {
      {255, 0, 0},     {0, 255, 0},     {0, 0, 255},   {255, 255, 0},   {0, 255, 255},
      {255, 0, 255},   {255, 255, 255}, {0, 0, 0},     {128, 128, 128}, {222, 179, 148},
      {140, 184, 199}, {64, 115, 128},  {30, 200, 90}, {200, 30, 120},  {16, 16, 16},
      {240, 240, 235}, {90, 60, 200},   {180, 150, 20}};
  constexpr int kColourCount = sizeof kColours / sizeof kColours[0];
  std::vector<unsigned char> rgb(static_cast<size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int tile = (y / 8) * (w / 8) + x / 8;
      const unsigned char* c = kColours[(tile * 7) % kColourCount];
      for (int k = 0; k < 3; ++k) rgb[(static_cast<size_t>(y) * w + x) * 3 + k] = c[k];
    }
  }
  return rgb;
}

// Inside a tile: at least `margin` pixels from its border (where 4:2:0 chroma mixes tiles).
bool insideTile(int x, int y, int margin) {
  return x % 8 >= margin && x % 8 < 8 - margin && y % 8 >= margin && y % 8 < 8 - margin;
}

void writeBytes(const fs::path& p, const std::vector<unsigned char>& bytes) {
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

}  // namespace

TEST_CASE("rgbToYuv420p converts as ffmpeg's swscale converts rgb24 to yuv420p") {
  // The oracle: ffmpeg's swscale converting the same RGB (what the video was before the
  // conversion moved into the writer), with its box filter for the chroma ("area": the mean
  // of 2 x 2 pixels; its default bicubic rings by up to 3 levels next to a colour edge).
  // 64 columns are 16-pixel blocks only; 70 leave 6 for the one-pixel loop.
  const int w = GENERATE(64, 70), h = 46;
  INFO(w << "x" << h);
  TempDir dir("remedi_yuv_swscale");
  const auto rgb = tileCard(w, h);
  writeBytes(dir.path / "card.rgb", rgb);
  capture("ffmpeg -v error -y -f rawvideo -pix_fmt rgb24 -s " + std::to_string(w) + "x" +
          std::to_string(h) + " -i '" + (dir.path / "card.rgb").string() +
          "' -sws_flags area -pix_fmt yuv420p -f rawvideo '" + (dir.path / "card.yuv").string() +
          "'");
  const auto theirs = readBytes(dir.path / "card.yuv");
  std::vector<unsigned char> ours(w * h * 3 / 2);
  REQUIRE(theirs.size() == ours.size());
  sim::rgbToYuv420p(rgb.data(), w, h, ours.data());
  int worst_y = 0, worst_c = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      worst_y = std::max(worst_y, std::abs(int(ours[y * w + x]) - int(theirs[y * w + x])));
    }
  }
  for (int plane = 0; plane < 2; ++plane) {
    const size_t base = size_t(w) * h + size_t(plane) * (w / 2) * (h / 2);
    for (int y = 0; y < h / 2; ++y) {
      for (int x = 0; x < w / 2; ++x) {
        if (!insideTile(2 * x, 2 * y, 2)) continue;  // a chroma sample of one tile only
        const size_t i = base + size_t(y) * (w / 2) + size_t(x);
        worst_c = std::max(worst_c, std::abs(int(ours[i]) - int(theirs[i])));
      }
    }
  }
  CHECK(worst_y <= 1);
  CHECK(worst_c <= 1);
}

TEST_CASE("rgbToYuv420p is BT.601 in limited range, pixel by pixel") {
  // The oracle: the standard's formulas in double precision on pseudo-random pixels (every
  // value, no smooth areas), each chroma sample from the mean of its 2 x 2 pixels.
  const int w = GENERATE(64, 70), h = 46;
  INFO(w << "x" << h);
  std::vector<unsigned char> rgb(size_t(w) * h * 3);
  std::uint32_t state = 12345;
  for (auto& c : rgb) {
    state = state * 1664525u + 1013904223u;
    c = static_cast<unsigned char>(state >> 24);
  }
  std::vector<unsigned char> yuv(size_t(w) * h * 3 / 2);
  sim::rgbToYuv420p(rgb.data(), w, h, yuv.data());
  const auto px = [&](int x, int y, int k) { return double(rgb[(size_t(y) * w + x) * 3 + k]); };
  double worst_y = 0.0, worst_u = 0.0, worst_v = 0.0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double expected =
          16.0 + (65.481 * px(x, y, 0) + 128.553 * px(x, y, 1) + 24.966 * px(x, y, 2)) / 255.0;
      worst_y = std::max(worst_y, std::abs(yuv[size_t(y) * w + x] - expected));
    }
  }
  const size_t u0 = size_t(w) * h, v0 = u0 + size_t(w / 2) * (h / 2);
  for (int y = 0; y < h / 2; ++y) {
    for (int x = 0; x < w / 2; ++x) {
      double m[3] = {0, 0, 0};
      for (int k = 0; k < 3; ++k) {
        m[k] = 0.25 * (px(2 * x, 2 * y, k) + px(2 * x + 1, 2 * y, k) + px(2 * x, 2 * y + 1, k) +
                       px(2 * x + 1, 2 * y + 1, k));
      }
      const double cb = 128.0 + (-37.797 * m[0] - 74.203 * m[1] + 112.0 * m[2]) / 255.0;
      const double cr = 128.0 + (112.0 * m[0] - 93.786 * m[1] - 18.214 * m[2]) / 255.0;
      const size_t i = size_t(y) * (w / 2) + size_t(x);
      worst_u = std::max(worst_u, std::abs(yuv[u0 + i] - cb));
      worst_v = std::max(worst_v, std::abs(yuv[v0 + i] - cr));
    }
  }
  // Rounded to the nearest level: 0.5 and the fixed point's own few thousandths.
  CHECK(worst_y < 0.51);
  CHECK(worst_u < 0.51);
  CHECK(worst_v < 0.51);
  // Limited range: black and white are 16 and 235 in Y, grey has neutral chroma.
  std::vector<unsigned char> flat(2 * 2 * 3, 0), out(6);
  sim::rgbToYuv420p(flat.data(), 2, 2, out.data());
  CHECK(int(out[0]) == 16);
  CHECK(int(out[4]) == 128);
  CHECK(int(out[5]) == 128);
  std::fill(flat.begin(), flat.end(), 255);
  sim::rgbToYuv420p(flat.data(), 2, 2, out.data());
  CHECK(int(out[0]) == 235);
  CHECK(int(out[4]) == 128);
  CHECK(int(out[5]) == 128);
}

TEST_CASE("Frames converted by the writer come back from the MP4 in their own colours") {
  // ffmpeg decodes the (lossless, crf 0) video back to RGB: every tile's inside must be its
  // RGB colour up to 8-bit limited-range rounding, whichever side converted.
  TempDir dir("remedi_yuv_roundtrip");
  constexpr int w = 64, h = 48;
  const auto rgb = tileCard(w, h);
  for (const bool here : {true, false}) {
    const fs::path video = dir.path / (here ? "here.mp4" : "ffmpeg.mp4");
    {
      sim::VideoWriter writer(video.string(),
                              {.width = w, .height = h, .crf = 0, .convert_here = here});
      CHECK_THAT(writer.commandLine(),
                 Contains(here ? "-pix_fmt yuv420p -s 64x48" : "-pix_fmt rgb24 -s 64x48"));
      for (int i = 0; i < 3; ++i) writer.write(rgb);
      writer.close();
    }
    const fs::path raw = dir.path / "decoded.rgb";
    capture("ffmpeg -v error -y -i '" + video.string() +
            "' -frames:v 1 -f rawvideo -pix_fmt rgb24 '" + raw.string() + "'");
    const auto decoded = readBytes(raw);
    REQUIRE(decoded.size() == rgb.size());
    int worst = 0;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        if (!insideTile(x, y, 2)) continue;
        for (int k = 0; k < 3; ++k) {
          const size_t i = (size_t(y) * w + x) * 3 + k;
          worst = std::max(worst, std::abs(int(decoded[i]) - int(rgb[i])));
        }
      }
    }
    INFO((here ? "converted by the writer" : "converted by ffmpeg"));
    CHECK(worst <= 4);
  }
}
