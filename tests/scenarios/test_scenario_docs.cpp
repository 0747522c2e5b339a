// docs/scenarios.md's key tables are the ones generated from the format's declarations (the
// event registry and its structs' serialize(), the top level's and the expectations' key
// tables): a key added, renamed or removed in the code and not in the docs fails here.
// build/scenarios/remedi_scenario_keys --write docs/scenarios.md regenerates them.
#include <catch2/catch.hpp>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "remedi/scenarios/scenario.hpp"
#include "remedi/scenarios/scenario_docs.hpp"

using namespace remedi::scenarios;
using Catch::Matchers::Contains;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("docs/scenarios.md holds the key tables the format declares") {
  const std::string doc = slurp(std::string(REMEDI_TEST_ROOT) + "/docs/scenarios.md");
  REQUIRE_FALSE(doc.empty());
  std::vector<std::string> missing;
  const std::string generated = spliceKeyTables(doc, missing);
  CHECK(missing.empty());
  INFO("regenerate with: build/scenarios/remedi_scenario_keys --write docs/scenarios.md");
  CHECK(generated == doc);
}

TEST_CASE("The events' table has one row per registry row, with every declared key") {
  std::string events;
  for (const KeyTable& t : keyTables()) {
    if (t.name == "events") events = t.markdown;
  }
  REQUIRE_FALSE(events.empty());
  // A row per event type: the header, the rule and kNumEventTypes rows.
  CHECK(std::count(events.begin(), events.end(), '\n') == 2 + kNumEventTypes);
  for (const EventInfo& e : kEventInfos)
    CHECK_THAT(events, Contains("| `" + std::string(e.name) + "` |"));
  // A quantity shows its unit placeholder, or its only unit.
  CHECK_THAT(events, Contains("`q_<angle>`"));
  CHECK_THAT(events, Contains("`force_N`"));
  CHECK_THAT(events, Contains("`outage` s (required)"));
}
