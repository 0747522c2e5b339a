// docs/scenarios.md's key tables from the declarations (scenario_docs.hpp).
#include "remedi/scenarios/scenario_docs.hpp"

#include "remedi/scenarios/scenario.hpp"
#include "remedi/scenarios/scenario_parse.hpp"

namespace remedi::scenarios {
namespace {

std::string code(const std::string& s) {
  return "`" + s + "`";
}

// One key as the docs show it: `key` and its text.
std::string keyText(const Key& k) {
  std::string out = code(keyDisplay(k));
  if (k.doc[0]) out += std::string(" ") + k.doc;
  return out;
}

std::string sideText(const EventInfo& e) {
  std::string out = e.side == EventSide::kJointLevel   ? code("joint_level")
                    : e.side == EventSide::kArmManager ? code("arm_manager")
                                                       : std::string("both");
  if (e.needs_plant) out += "; the simulated plant (not behind `--hal`)";
  return out;
}

template <class... E>
std::vector<std::vector<Key>> eventKeys(std::variant<E...>*) {
  return {keysOf<E>()...};
}

std::string eventTable() {
  std::string out = "| event | PC side | keys | meaning |\n|---|---|---|---|\n";
  const auto keys = eventKeys(static_cast<EventAction*>(nullptr));
  for (std::size_t i = 0; i < kNumEventTypes; ++i) {
    const EventInfo& e = kEventInfos[i];
    std::string cell;
    for (const Key& k : keys[i]) cell += (cell.empty() ? "" : "; ") + keyText(k);
    out += "| " + code(e.name) + " | " + sideText(e) + " | " + cell + " | " + e.doc + " |\n";
  }
  return out;
}

// | key | type | default | meaning |, a quantity's key with its unit placeholder.
std::string keyDocTable(std::span<const KeyDoc> keys) {
  std::string out = "| key | type | default | meaning |\n|---|---|---|---|\n";
  for (const KeyDoc& k : keys) {
    const std::string spec = k.spec;
    const std::string shown = k.shown ? k.shown : code(spec.substr(0, spec.find('@')));
    out += "| " + shown + " | " + k.type + " | " + k.fallback + " | " + k.meaning + " |\n";
  }
  return out;
}

}  // namespace

std::vector<KeyTable> keyTables() {
  const std::vector<KeyDoc> top = detail::topLevelKeys();
  return {
      {"top-level", keyDocTable(top)},
      {"events", eventTable()},
      {"expect", keyDocTable(detail::expectationKeys())},
      {"expect-condition", keyDocTable(detail::conditionKeys())},
      {"expect-summary", keyDocTable(detail::summaryExpectationKeys())},
  };
}

std::string spliceKeyTables(const std::string& doc, std::vector<std::string>& missing) {
  std::string out = doc;
  for (const KeyTable& t : keyTables()) {
    const std::string open = "<!-- keys:" + t.name + " -->\n";
    const std::string close = "<!-- /keys:" + t.name + " -->";
    const auto a = out.find(open);
    const auto b = a == std::string::npos ? a : out.find(close, a);
    if (b == std::string::npos) {
      missing.push_back(t.name);
      continue;
    }
    out.replace(a + open.size(), b - a - open.size(), t.markdown);
  }
  return out;
}

}  // namespace remedi::scenarios
