// models/patient.yaml's anatomy and imaging sections (scenarios/src/anatomy_yaml.cpp): the
// file loads, and a bad value is refused with "FILE:LINE: KEY: expected X, got Y".
#include <catch2/catch.hpp>

#include <algorithm>

#include "remedi/scenarios/params_yaml.hpp"
#include "remedi/scenarios/yaml_util.hpp"

using namespace remedi;
using Catch::Matchers::Contains;

namespace {

YAML::Node patientFile() {
  return scenarios::loadYamlFile(std::string(REMEDI_TEST_ROOT) + "/models/patient.yaml");
}

}  // namespace

TEST_CASE("patient.yaml: the anatomy and the probes load") {
  const sim::PatientParams p = scenarios::loadPatientParams(patientFile(), "patient.yaml");
  const auto& a = p.anatomy;
  for (const char* organ :
       {"liver", "gallbladder", "kidney_right", "aorta", "spine", "myocardium", "left_ventricle"}) {
    CHECK(std::any_of(a.organs.begin(), a.organs.end(),
                      [&](const sim::OrganShape& o) { return o.name == organ; }));
  }
  CHECK(a.tissues[static_cast<std::size_t>(a.background)].name == "soft_tissue");
  CHECK(p.imaging.convex.frequency == 3.5e6);
  CHECK(p.imaging.convex.sector_deg >= 60.0);
  CHECK(p.imaging.convex.sector_deg <= 70.0);
  CHECK(p.imaging.phased.kind == sim::ProbeKind::kPhased);
  CHECK_FALSE(p.imaging.enabled);
}

TEST_CASE("patient.yaml: a bad organ or tissue is refused with its key") {
  const YAML::Node tree = patientFile();
  auto refused = [&](auto change, const std::string& key, const std::string& expected) {
    YAML::Node bad = YAML::Clone(tree);
    change(bad);
    CHECK_THROWS_WITH(scenarios::loadPatientParams(bad, "p.yaml"),
                      Contains("p.yaml:") && Contains(key) && Contains(expected));
  };
  refused([](YAML::Node& n) { n["anatomy"]["organs"][0]["tissue"] = "granite"; },
          "anatomy.organs[0].tissue", "one of the tissues");
  refused([](YAML::Node& n) { n["anatomy"]["organs"][1]["view"] = "spleen"; },
          "anatomy.organs[1].view", "us_view_");
  refused([](YAML::Node& n) { n["anatomy"]["organs"][0]["shape"] = "torus"; },
          "anatomy.organs[0].shape", "ellipsoid, box or capsule");
  refused([](YAML::Node& n) { n["anatomy"]["organs"][0]["semi_axes_mm"][1] = -3; },
          "anatomy.organs[0].semi_axes_mm", "positive");
  refused([](YAML::Node& n) { n["anatomy"]["organs"][0]["radius_mm"] = 3; },
          "anatomy.organs[0].radius_mm", "unknown key");
  refused([](YAML::Node& n) { n["anatomy"]["tissues"]["liver"]["attenuation"] = -1; },
          "anatomy.tissues.liver.attenuation", "[0, 50]");
  refused([](YAML::Node& n) { n["anatomy"]["background"] = "air"; }, "anatomy.background",
          "one of the tissues");
  refused([](YAML::Node& n) { n["imaging"]["probe"] = "linear"; }, "imaging.probe",
          "convex or phased");
  refused([](YAML::Node& n) { n["imaging"]["convex"]["lines"] = 3; }, "imaging.convex.lines",
          "[16, 1024]");
}
