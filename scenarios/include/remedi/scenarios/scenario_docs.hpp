// docs/scenarios.md's key tables, generated from the declarations that the reader, the
// writer and the unknown-key check walk (the event registry and its structs' serialize(),
// the key tables of the top level and the expectations): the docs cannot drift from them.
// In the docs, each table sits between "<!-- keys:NAME -->" and "<!-- /keys:NAME -->";
// build/scenarios/remedi_scenario_keys --write docs/scenarios.md regenerates them, and
// tests/scenarios/test_scenario_docs.cpp fails while they differ.
#pragma once

#include <string>
#include <vector>

namespace remedi::scenarios {

struct KeyTable {
  std::string name;      ///< "events", "top-level", ...
  std::string markdown;  ///< the table, one row per line, ending in a newline
};
/// Every generated table.
std::vector<KeyTable> keyTables();

/// `doc` with each table's text between its markers replaced by the generated one. The
/// names of tables without markers in `doc` go to `missing`.
std::string spliceKeyTables(const std::string& doc, std::vector<std::string>& missing);

}  // namespace remedi::scenarios
