// The expectations' plain parts: names of stats, comparisons and bounds, and the main
// condition of a spec (expectation_spec.hpp).
#include "remedi/scenarios/expectation_spec.hpp"

namespace remedi::scenarios {

const char* toString(Stat s) {
  return statInfo(s).name;
}

Condition mainCondition(const ExpectationSpec& s) {
  Condition c;
  c.signal = s.signal;
  c.ref = s.ref;
  c.dim = s.dim;
  c.compare = s.compare;
  c.limit = s.limit;
  c.tolerance = s.tolerance;
  c.text_value = s.text_value;
  c.text_code = s.text_code;
  return c;
}

const char* toString(Compare c) {
  switch (c) {
    case Compare::kBelow:
      return "below";
    case Compare::kAbove:
      return "above";
    case Compare::kEquals:
      return "equals";
  }
  return "?";
}

const char* toString(SummaryBound b) {
  switch (b) {
    case SummaryBound::kMax:
      return "max";
    case SummaryBound::kMin:
      return "min";
    case SummaryBound::kEquals:
      return "equals";
  }
  return "?";
}

bool isPerJointSignal(const std::string& signal) {
  return signal == "following_error" || signal == "q" || signal == "qd" || signal == "tau";
}

}  // namespace remedi::scenarios
