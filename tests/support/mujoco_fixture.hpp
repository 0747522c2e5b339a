// Fixture for tests that touch MuJoCo: any MuJoCo warning raised while the test runs fails
// it (MuJoCo's own test/fixture.h does the same).
#pragma once

#include <catch2/catch.hpp>
#include <string>

#include "remedi/sim/plant.hpp"

namespace remedi::test {

inline std::string projectPath(const std::string& relative) {
  return std::string(REMEDI_TEST_ROOT) + "/" + relative;
}

class MujocoTest {
 public:
  MujocoTest() : warnings_at_start_(sim::mujocoWarningsSeen()) {
    sim::installMujocoWarningHandler();
  }
  ~MujocoTest() {
    const int raised = sim::mujocoWarningsSeen() - warnings_at_start_;
    if (raised != 0) {
      FAIL_CHECK("MuJoCo raised " << raised << " warning(s); last: " << sim::lastMujocoWarning());
    }
  }
  /// Also fails when a plant's mjData counted warnings (MuJoCo reports only the first of
  /// each kind through the handler).
  void requireNoWarnings(const sim::Plant& plant) {
    INFO(plant.warningSummary());
    CHECK(plant.warningCount() == 0);
  }

 private:
  int warnings_at_start_;
};

}  // namespace remedi::test
