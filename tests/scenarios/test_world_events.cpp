// Issue 18's `world` event in the scenario format: its keys per type, their ranges, and the
// "file:line: timeline[i].key: expected X, got Y" errors (exit 2 at the CLI); the obstacles
// get their scene geoms' numbers in timeline order.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "remedi/scenarios/scenario.hpp"
#include "remedi/scenarios/yaml_util.hpp"

using namespace remedi;
using namespace remedi::scenarios;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

Scenario loadText(const std::string& events) {
  const fs::path dir = fs::temp_directory_path() / ("remedi_world_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / "world.yaml";
  std::ofstream(p) << "duration: 2\ntimeline:\n" << events;
  LoadOptions opt;
  opt.root = REMEDI_TEST_ROOT;
  return loadScenario(p.string(), opt);
}

std::string errorOf(const std::string& events) {
  try {
    loadText(events);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("world events read each type's keys in SI") {
  const Scenario sc = loadText(
      "  - {t: 0.1, event: world, type: payload, mass_kg: 0.5}\n"
      "  - {t: 0.2, event: world, type: obstacle, link: 4, shape: sphere, position_mm: [445, "
      "100, 505], radius_mm: 30}\n"
      "  - {t: 0.3, event: world, type: obstacle, link: 3, position_m: [0.1, 0.2, 0.3], "
      "half_size_mm: [10, 20, 30]}\n"
      "  - {t: 0.4, event: world, type: friction, joint: 3, scale: 2}\n"
      "  - {t: 0.5, event: world, type: encoder_slip, joint: 5, counts: 8}\n");
  REQUIRE(sc.timeline.size() == 5);
  const auto& payload = std::get<WorldEvent>(sc.timeline[0].action);
  CHECK(payload.type == WorldType::kPayload);
  CHECK(payload.mass == 0.5);
  CHECK(payload.com == Vector3d(0.0, 0.0, 0.06));  // the default: on the probe's axis
  const auto& sphere = std::get<WorldEvent>(sc.timeline[1].action);
  CHECK(sphere.shape == ObstacleShape::kSphere);
  CHECK(sphere.position.isApprox(Vector3d(0.445, 0.1, 0.505)));
  CHECK(sphere.radius == Approx(0.03));
  CHECK(sphere.link == 4);
  CHECK(sphere.obstacle == 0);
  const auto& box = std::get<WorldEvent>(sc.timeline[2].action);
  CHECK(box.shape == ObstacleShape::kBox);
  CHECK(box.half_size.isApprox(Vector3d(0.01, 0.02, 0.03)));
  CHECK(box.obstacle == 1);
  const auto& friction = std::get<WorldEvent>(sc.timeline[3].action);
  CHECK(friction.joint == 2);
  CHECK(friction.scale == 2.0);
  const auto& slip = std::get<WorldEvent>(sc.timeline[4].action);
  CHECK(slip.joint == 4);
  CHECK(slip.counts == 8.0);
  CHECK(sc.timeline[4].tick == 500);
}

TEST_CASE("world events refuse what does not fit, naming the key") {
  const auto ev = [](const std::string& keys) {
    return "  - {t: 1, event: world, " + keys + "}\n";
  };
  CHECK_THAT(errorOf(ev("type: wind")),
             Contains("world.yaml:3: timeline[0].type: expected a world type: one of payload, "
                      "obstacle, friction, encoder_slip, got 'wind'"));
  CHECK_THAT(errorOf(ev("type: payload")),
             Contains("timeline[0].mass_kg: expected the payload's mass in kg, got nothing"));
  CHECK_THAT(errorOf(ev("type: payload, mass_kg: 6")), Contains("timeline[0].mass_kg: expected"));
  CHECK_THAT(errorOf(ev("type: payload, mass_kg: 0.5, joint: 2")),
             Contains("timeline[0].joint: expected joint only with type: friction or "
                      "encoder_slip, got '2'"));
  CHECK_THAT(errorOf(ev("type: obstacle, position_mm: [0, 0, 0], half_size_mm: [1, 1, 1]")),
             Contains("timeline[0].link: expected the arm link (1..7) the obstacle is placed "
                      "for, got nothing"));
  CHECK_THAT(errorOf(ev("type: obstacle, link: 4.5, position_mm: [0, 0, 0], half_size_mm: [1, "
                        "1, 1]")),
             Contains("timeline[0].link: expected a link number 1..7, got '4.5'"));
  CHECK_THAT(errorOf(ev("type: obstacle, link: 4, shape: sphere, position_mm: [0, 0, 0]")),
             Contains("timeline[0].radius_<unit>: expected the sphere's radius, got nothing"));
  CHECK_THAT(errorOf(ev("type: obstacle, link: 4, shape: sphere, position_mm: [0, 0, 0], "
                        "radius_mm: 3, half_size_mm: [1, 1, 1]")),
             Contains("timeline[0].half_size_mm: expected half_size_mm only with type: "
                      "obstacle, shape: box"));
  CHECK_THAT(errorOf(ev("type: friction, joint: 9, scale: 2")),
             Contains("timeline[0].joint: expected a number in [1, 7], got '9'"));
  CHECK_THAT(errorOf(ev("type: friction, joint: 3, scale: -1")),
             Contains("timeline[0].scale: expected"));
  CHECK_THAT(errorOf(ev("type: encoder_slip, joint: 5, counts: 2.5")),
             Contains("timeline[0].counts: expected a whole number of counts other than 0, got "
                      "'2.5'"));
  CHECK_THAT(errorOf(ev("type: encoder_slip, joint: 5, counts: 0")),
             Contains("timeline[0].counts: expected a whole number of counts other than 0"));
  CHECK_THAT(errorOf(ev("type: encoder_slip, joint: 5, counts: 3, scale: 2")),
             Contains("timeline[0].scale: expected scale only with type: friction"));
}
