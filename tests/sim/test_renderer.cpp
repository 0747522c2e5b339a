#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "remedi/sim/plant.hpp"
#include "remedi/sim/renderer.hpp"
#include "support/mujoco_fixture.hpp"

using namespace remedi;
using Catch::Matchers::Contains;

namespace {
double meanAbsDifference(const std::vector<unsigned char>& a, const std::vector<unsigned char>& b) {
  double sum = 0.0;
  for (size_t i = 0; i < a.size(); ++i) sum += std::abs(int(a[i]) - int(b[i]));
  return sum / double(a.size());
}
}  // namespace

TEST_CASE_METHOD(test::MujocoTest, "Offscreen rendering draws the scene from each camera") {
  sim::Plant plant(test::projectPath("models/remedi_scene.xml"));
  plant.reset((Vector7d() << -0.28, 0.33, 0.19, -0.91, 0.07, -1.0, -1.7).finished());
  sim::Renderer renderer(plant.model(), 320, 180);
  renderer.setCamera("overview");
  renderer.render(plant.model(), plant.data());
  const auto overview = renderer.rgb();
  REQUIRE(overview.size() == 320u * 180u * 3u);
  // Not a blank frame: many distinct grey levels.
  std::vector<bool> seen(256, false);
  for (unsigned char c : overview) seen[c] = true;
  CHECK(std::count(seen.begin(), seen.end(), true) > 64);
  renderer.setCamera("probe_closeup");
  renderer.render(plant.model(), plant.data());
  CHECK(meanAbsDifference(overview, renderer.rgb()) > 10.0);

  const auto png = std::filesystem::temp_directory_path() / "remedi_test_frame.png";
  sim::writePng(png.string(), renderer.rgb(), 320, 180);
  std::ifstream in(png, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  CHECK(std::string(magic + 1, 3) == "PNG");
  std::filesystem::remove(png);
}

TEST_CASE_METHOD(test::MujocoTest, "Renderer errors say what was expected") {
  sim::Plant plant(test::projectPath("models/remedi_scene.xml"));
  CHECK_THROWS_WITH(sim::Renderer(plant.model(), 4000, 3000), Contains("offscreen buffer"));
  sim::Renderer renderer(plant.model(), 64, 48);
  CHECK_THROWS_WITH(renderer.setCamera("nope"), Contains("camera 'nope'") && Contains("overview"));
}
