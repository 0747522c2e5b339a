// remedi_scenario_keys: docs/scenarios.md's key tables from the scenario format's
// declarations (scenario_docs.hpp).
//   remedi_scenario_keys                 prints every table
//   remedi_scenario_keys --check FILE    exits 1 when FILE's tables differ (or are missing)
//   remedi_scenario_keys --write FILE    rewrites FILE's tables in place
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "remedi/scenarios/scenario_docs.hpp"

int main(int argc, char** argv) {
  using namespace remedi::scenarios;
  const std::string mode = argc > 1 ? argv[1] : "";
  if (argc == 1) {
    for (const KeyTable& t : keyTables()) {
      std::cout << "<!-- keys:" << t.name << " -->\n"
                << t.markdown << "<!-- /keys:" << t.name << " -->\n\n";
    }
    return 0;
  }
  if ((mode != "--check" && mode != "--write") || argc != 3) {
    std::cerr << "remedi_scenario_keys: expected no argument, --check FILE or --write FILE\n";
    return 2;
  }
  std::ifstream in(argv[2]);
  if (!in) {
    std::cerr << "remedi_scenario_keys: " << argv[2] << ": cannot read it\n";
    return 2;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
  std::vector<std::string> missing;
  const std::string updated = spliceKeyTables(doc, missing);
  for (const std::string& m : missing) {
    std::cerr << argv[2] << ": no <!-- keys:" << m << " --> ... <!-- /keys:" << m << " -->\n";
  }
  if (mode == "--write") {
    std::ofstream(argv[2]) << updated;
    return missing.empty() ? 0 : 1;
  }
  if (updated != doc) std::cerr << argv[2] << ": the key tables differ from the format's\n";
  return updated == doc && missing.empty() ? 0 : 1;
}
