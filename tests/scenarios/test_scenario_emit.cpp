// scenario.yaml's parameter sections (issue 16): parameterSectionYaml() writes the common
// trees itself instead of through yaml-cpp's emitter, whose per-character checks were most
// of writing scenario.yaml. The bytes must be the emitter's: yaml-cpp's own emitter on the
// same tree is the oracle, for every scenario's merged sections, for overrides given with
// --set, and for trees of every shape that the direct writer leaves to the emitter.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "remedi/scenarios/scenario.hpp"
#include "remedi/scenarios/yaml_util.hpp"

using namespace remedi;
using namespace remedi::scenarios;

namespace {

// What yaml-cpp's emitter writes for the section at the top level of a mapping.
std::string emitted(const ParameterSection& s) {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << s.name << YAML::Value;
  if (s.tree.size() == 0) {
    out << YAML::Flow << YAML::BeginMap << YAML::EndMap;
  } else {
    out << s.tree;
  }
  out << YAML::EndMap;
  return out.c_str();
}

std::vector<std::string> scenarioFiles() {
  std::vector<std::string> files;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(REMEDI_TEST_ROOT) + "/scenarios")) {
    if (e.path().extension() == ".yaml") files.push_back(e.path().string());
  }
  return files;
}

}  // namespace

TEST_CASE("Every scenario's parameter sections are written as yaml-cpp's emitter writes them") {
  const std::vector<std::string> files = scenarioFiles();
  REQUIRE(files.size() > 40);
  // Overrides of each shape: a number, a list, a nested map, a word, a quoted string.
  const std::vector<std::vector<std::string>> sets = {
      {},
      {"plant.gear_ratio=[150, 160, 120, 120, 100, 100, 100]", "patient.abdomen.stiffness=3000"},
      {"controller.ik={sigma_threshold: 0.04, lambda_max: 0.06}",
       "firmware.friction_threshold=0.02"},
      {"controller.monitoring.following_error_limit_deg=2.5", "patient.imaging.enabled=true"},
  };
  int sections = 0;
  for (const std::string& file : files) {
    for (const auto& set : sets) {
      LoadOptions opt;
      opt.root = REMEDI_TEST_ROOT;
      opt.sets = set;
      Scenario sc;
      try {
        sc = loadScenario(file, opt);
      } catch (const InputError&) {
        continue;  // an override this scenario's PC side refuses
      }
      for (const ParameterSection& s : sc.parameters) {
        INFO(file << " " << s.name);
        CHECK(parameterSectionYaml(s) == emitted(s));
        ++sections;
      }
    }
  }
  CHECK(sections > 400);
}

TEST_CASE("Trees the direct writer leaves to the emitter still come out as the emitter's") {
  // Each is a section's tree as the scenario reader could hold it.
  const std::vector<std::string> trees = {
      "a: 1\nb: [1, 2]\nc: {x: 1, y: [2, 3]}\nd:\n  e: f\n  g:\n    - 1\n    - {h: 2}\n",
      "a:\n  - b: 1\n    c:\n      d: 2\n    e: [3]\n  - f: 4\n",
      "a: \"quoted text\"\nb: 'single'\nc: with space\nd: \"\"\n",
      "a: ~\nb: null\nc: Null\nd:\ne: '-'\n",
      "a: &x [1, 2]\nb: *x\n",
      "a: &y 5\nb: *y\n",
      "a: !!str 5\nb: !custom x\n",
      "a: {}\nb: []\nc: [[1, 2], [3]]\nd: [{e: 1}, {f: [2]}]\n",
      "a:\n  - - 1\n    - 2\n  - [3]\n",
      "a: \"line\\nbreak\"\nb: \"tab\\there\"\nc: \"caf\\u00e9\"\n",
      "a: x:y\nb: '#hash'\nc: 'a #b'\nd: '- dash'\ne: ---x\nf: ..x\ng: -1.5e-3\nh: +2\n",
      "'key with space': 1\n\"quoted\": 2\n? [complex]\n: 3\n",
      "a: |\n  literal\n  text\nb: >\n  folded\n",
      "a: " + std::string(300, 'x') + "\n",
      std::string(300, 'k') + ": 1\n",
      "{a: 1, b: 2}\n",
      "a: true\nb: false\nc: yes\nd: 0x1F\ne: .inf\nf: 1_000\n",
  };
  for (const std::string& text : trees) {
    ParameterSection s;
    s.name = "plant";
    s.tree = YAML::Load(text);
    INFO(text);
    CHECK(parameterSectionYaml(s) == emitted(s));
  }
  ParameterSection empty;
  empty.name = "patient";
  empty.tree = YAML::Node(YAML::NodeType::Map);
  CHECK(parameterSectionYaml(empty) == emitted(empty));
  // Trees built in code (an override's merge): no marks, maybe shared nodes.
  ParameterSection built;
  built.name = "controller";
  built.tree = YAML::Node(YAML::NodeType::Map);
  built.tree["a"] = 1;
  built.tree["b"]["c"] = "x";
  YAML::Node shared = YAML::Load("[1, 2]");
  built.tree["d"] = shared;
  built.tree["e"] = shared;
  CHECK(parameterSectionYaml(built) == emitted(built));
}
