// The video recorder finishes and writes frame n on its encoder thread while the run draws
// frame n + 1: every frame drawn must reach the MP4, in order, with the compositor's image
// in it, and a run with video must leave the plant exactly as one without.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "remedi/scenarios/video_recorder.hpp"
#include "remedi/sim/plant.hpp"
#include "remedi/sim/video_writer.hpp"
#include "support/mujoco_fixture.hpp"

using namespace remedi;
namespace fs = std::filesystem;

namespace {

fs::path tmpDir() {
  const fs::path dir = fs::temp_directory_path() / ("remedi_video_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

std::string contents(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("Every frame drawn reaches the video, with the compositor's image, in order") {
  if (sim::findOnPath("ffmpeg").empty()) return;  // the CLI tests say so loudly
  sim::Plant plant(test::projectPath("models/remedi_scene.xml"));
  const fs::path mp4 = tmpDir() / "pipeline.mp4";
  scenarios::VideoRecordOptions o;
  o.path = mp4.string();
  o.width = 320;
  o.height = 240;
  o.fps = 30;
  int composited = 0;
  {
    scenarios::VideoRecorder recorder(plant, o, "");
    // A 40x40 square whose grey level counts the frames: frame n gets 4 n + 20.
    recorder.setCompositor([&](int /*slot*/, double t, unsigned char* rgb, int w, int h) {
      REQUIRE(w == 320);
      REQUIRE(h == 240);
      const int n = static_cast<int>(t * 30.0 + 0.5);
      for (int y = 0; y < 40; ++y) {
        for (int x = 0; x < 40; ++x) {
          unsigned char* p = rgb + 3 * (static_cast<std::size_t>(y) * 320 + x);
          p[0] = p[1] = p[2] = static_cast<unsigned char>(4 * n + 20);
        }
      }
      ++composited;
    });
    for (int k = 0; k <= 1000; ++k) {  // 1 s of ticks: frames at 0, 1/30 .. 30/30 s
      scenarios::VideoTick tick;
      tick.t = 0.001 * k;
      tick.state = "HoldPose";
      recorder.onTick(tick);
      plant.step();
    }
    recorder.close();
    const scenarios::VideoResult r = recorder.result();
    INFO(r.error);
    CHECK(r.complete);
    CHECK(r.frames == 31);
  }
  CHECK(composited == 31);
  // Decode the video and read the square's grey level in each frame: 20, 24, .. 140.
  const fs::path raw = tmpDir() / "pipeline.gray";
  const std::string cmd = "ffmpeg -v error -y -i '" + mp4.string() +
                          "' -vf crop=20:20:10:10,scale=1:1 -f rawvideo -pix_fmt gray '" +
                          raw.string() + "'";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const std::string grey = contents(raw);
  REQUIRE(grey.size() == 31);
  for (int n = 0; n < 31; ++n) {
    INFO("frame " << n);
    CHECK(std::abs(static_cast<unsigned char>(grey[static_cast<std::size_t>(n)]) - (4 * n + 20)) <=
          6);  // H.264 and the colour conversions are lossy
  }
}
