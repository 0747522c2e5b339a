// Start-up: the OSMesa software renderer (and the libLLVM it brings, some 80 ms to load) is
// opened only by a command that renders. The dynamic loader itself is the witness
// (LD_DEBUG=libs lists every library it loads).
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "support/run_command.hpp"

namespace {

// Runs remedi with LD_DEBUG=libs; returns the loader's report (stderr).
std::string loaderReport(const std::string& args, int& status) {
  const auto dir = std::filesystem::temp_directory_path();
  const auto err = dir / ("remedi_startup_" + std::to_string(::getpid()) + ".err");
  const std::string cmd = "LD_DEBUG=libs " + std::string(REMEDI_BINARY) + " " + args +
                          " >/dev/null 2>" + err.string() + " </dev/null";
  const int raw = std::system(cmd.c_str());
  status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::string report = remedi::test::slurp(err);
  std::filesystem::remove(err);
  return report;
}

}  // namespace

TEST_CASE("A run without pictures does not load OSMesa, a snapshot loads it") {
  const auto dir =
      std::filesystem::temp_directory_path() / ("remedi_startup_" + std::to_string(::getpid()));
  const std::string scenario = std::string(REMEDI_TEST_ROOT) + "/scenarios/faults_drive.yaml";
  int status = -1;
  const std::string run =
      loaderReport("run " + scenario + " --out " + (dir / "run").string() + " --quiet", status);
  CHECK(status == 0);
  CHECK(run.find("libmujoco") != std::string::npos);  // the report lists what was loaded
  CHECK(run.find("libOSMesa") == std::string::npos);
  CHECK(run.find("libLLVM") == std::string::npos);

  std::filesystem::create_directories(dir);
  const std::string png = (dir / "frame.png").string();
  const std::string snap =
      loaderReport("snapshot " + scenario + " --at 0 --out " + png + " --size 64x48", status);
  CHECK(status == 0);
  CHECK(snap.find("libOSMesa") != std::string::npos);
  CHECK(std::filesystem::exists(png));
  std::filesystem::remove_all(dir);
}
