// The doctor's station as its own process (issue 17) from the command line: `remedi keygen`
// and the key files every master-link command loads (hal::loadLinkKey), `remedi master`
// against `remedi run --master-listen ... --realtime` over loopback, through `remedi relay`.
// The tests that run on the wall clock are named "master link ..." (the sanitizer run
// excludes them); each is bounded by --set duration= and by timeouts.
#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "support/run_command.hpp"
#include "support/scenario_cli.hpp"

namespace fs = std::filesystem;
using namespace remedi::test;

namespace {

fs::path tmpDir() {
  return tmpDirOf("remedi_cli_master_link");
}

unsigned modeOf(const fs::path& p) {
  struct stat st {};
  REQUIRE(::stat(p.c_str(), &st) == 0);
  return static_cast<unsigned>(st.st_mode & 0777);
}

}  // namespace

TEST_CASE("keygen: a fresh 32-byte key, mode 600, never overwritten without --force") {
  const fs::path key = tmpDir() / "fresh.key";
  fs::remove(key);
  const CommandResult a = runRemedi("keygen --out " + key.string());
  INFO(a.err);
  REQUIRE(a.status == 0);
  CHECK(modeOf(key) == 0600);
  const std::string first = slurp(key);
  REQUIRE(first.size() == 65);  // 64 hex digits and a newline
  CHECK(first.back() == '\n');
  CHECK(first.find_first_not_of("0123456789abcdef") == 64);

  const CommandResult again = runRemedi("keygen --out " + key.string());
  CHECK(again.status == 2);
  CHECK(again.err.find("exists") != std::string::npos);
  CHECK(slurp(key) == first);  // untouched

  fs::permissions(key, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  const CommandResult forced = runRemedi("keygen --force --out " + key.string());
  REQUIRE(forced.status == 0);
  CHECK(modeOf(key) == 0600);  // the replacement is private again
  CHECK(slurp(key) != first);  // a new key (2^-256 to fail)
}
