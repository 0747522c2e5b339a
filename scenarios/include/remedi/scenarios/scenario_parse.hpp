// Internals of loadScenario(), shared by its source files (scenario*.cpp). Not for users of
// the library: include scenario.hpp.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "remedi/scenarios/scenario.hpp"
#include "remedi/scenarios/scenario_reader.hpp"

namespace remedi::scenarios::detail {

/// Applies "key.path=value" to the scenario document; `origin` names it in messages
/// ("--set key.path=value" unless given).
void applySet(YAML::Node& doc, const std::string& assignment, Source& src,
              const std::string& origin = "");

/// Loads models/<section>.yaml for every section, merges the scenario's overrides into it,
/// and loads the typed parameters (plant, firmware) from the merged trees.
void resolveParameters(const Source& src, const MapReader& top, Scenario& sc);

/// The top level's keys (the parameter sections among them), declared once for the reader
/// and the docs.
std::vector<KeyDoc> topLevelKeys();
/// One key per parameter section (plant, firmware, patient, controller).
std::vector<KeyDoc> parameterSectionKeys();
/// An expectation's keys: a signal's, a summary value's, a condition's (since, when).
std::span<const KeyDoc> expectationKeys();
std::span<const KeyDoc> summaryExpectationKeys();
std::span<const KeyDoc> conditionKeys();

/// The `master:` section (undefined or null: disabled), scenarios/src/scenario_master.cpp.
MasterSpec parseMaster(const Source& src, const YAML::Node& node);

/// timeline: and expect: lists.
std::vector<TimedEvent> parseTimeline(const Source& src, const YAML::Node& node,
                                      const Scenario& sc);
std::vector<ExpectationSpec> parseExpectations(const Source& src, const YAML::Node& node,
                                               const Scenario& sc);

/// `joints`: all, a joint number 1..7, or a list of them in ascending order.
JointMask parseJoints(const MapReader& r, const std::string& key);
int countJoints(JointMask m);
/// A time [s] on the 1 ms grid within [min, max]; returns seconds, fills `tick`.
double readTime(const MapReader& r, const std::string& key, double min, double max,
                std::int64_t& tick);
double readTimeOr(const MapReader& r, const std::string& key, double fallback, double min,
                  double max, std::int64_t& tick);
/// The unit a quantity key carries ("amplitude_deg" -> deg).
Unit unitOfKey(const std::string& key);
/// Fails unless every selected q[i] [rad] is within joint i's limits.
void checkJointLimits(const MapReader& r, const std::string& key, const Vector7d& q,
                      JointMask joints, const RobotModel& model);

}  // namespace remedi::scenarios::detail
