#include <catch2/catch.hpp>

#include <unistd.h>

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
    CHECK_THAT(writer.commandLine(), Contains("-c:v libx264 -pix_fmt yuv420p -preset veryfast"));
    CHECK_THROWS_WITH(
        [&] {
          for (int i = 0; i < 2000; ++i) writer.write(frame);
          writer.close();
        }(),
        Contains("found the pipe closed by ffmpeg") && Contains("exit status 1") &&
            Contains("no message"));
  }
}
