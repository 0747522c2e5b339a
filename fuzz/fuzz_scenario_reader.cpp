// libFuzzer target for the scenario reader: arbitrary text as a scenario file through
// loadScenario() (YAML syntax and limits, the strict key and value checks, units, defaults,
// the merge onto models/*.yaml and the typed parameter loads). Invalid input must end in the
// project's own error (InputError, ModelError); any other exception escapes and aborts the
// run, as does a crash or a sanitizer report. Whatever loads must also write back as YAML.
//
// loadScenario() reads files only, so the input is written to one file per process under
// /tmp (overwritten for every input) and read from there, with the repository's models/.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "remedi/controller/robot_model.hpp"
#include "remedi/scenarios/scenario.hpp"
#include "remedi/scenarios/yaml_util.hpp"

using namespace remedi;
using namespace remedi::scenarios;

namespace {

const std::string& scratchPath() {
  static const std::string path =
      "/tmp/remedi_fuzz_scenario_" + std::to_string(::getpid()) + ".yaml";
  return path;
}

bool writeScratch(const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(scratchPath().c_str(), "wb");
  if (f == nullptr) return false;
  const bool ok = std::fwrite(data, 1, size, f) == size;
  return std::fclose(f) == 0 && ok;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (!writeScratch(data, size)) std::abort();  // /tmp full: not a finding, but stop
  LoadOptions options;
  options.root = REMEDI_SOURCE_DIR;
  try {
    const Scenario sc = loadScenario(scratchPath(), options);
    // A loaded scenario is complete: its resolved form must be writable.
    (void)resolvedScenarioYaml(sc);
  } catch (const InputError&) {
  } catch (const ModelError&) {
  }
  return 0;
}
