// remedi: the ReMeDi digital twin's command line.
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <regex>
#include <string>

#include "commands.hpp"
#include "report_command.hpp"
#include "remedi/scenarios/output_files.hpp"

namespace {

// CLI11's own messages in the "--option: expected ..., got ..." form of every other rejection.
std::string optionMessage(const CLI::ParseError& e) {
  const std::string m = e.what();
  std::smatch s;
  if (std::regex_match(m, s,
                       std::regex(R"((--[A-Za-z0-9_-]+): Value (.*) not in range (.*) to (.*))"))) {
    const std::string hi = s[4].str();
    return s[1].str() + ": expected " +
           (hi.size() > 20 ? std::string("a positive whole number")
                           : "a whole number in [" + s[3].str() + ", " + hi + "]") +
           ", got '" + s[2].str() + "'";
  }
  if (std::regex_match(m, s, std::regex(R"(Could not convert: (--[A-Za-z0-9_-]+) = (.*))"))) {
    return s[1].str() + ": expected a value of its type (see --help), got '" + s[2].str() + "'";
  }
  if (std::regex_match(m, s, std::regex(R"((--[A-Za-z0-9_-]+): [0-9]+ required .* missing)"))) {
    return s[1].str() + ": expected a value after it, got none";
  }
  if (std::regex_match(
          m, s, std::regex(R"(The following arguments? (?:was|were) not expected: (\S+).*)"))) {
    const std::string a = s[1].str();
    if (a.rfind("-", 0) == 0) {
      return a + ": expected one of the options of the command (see --help), got an unknown option";
    }
    return "(arguments): expected the command's arguments (see --help), got an extra '" + a + "'";
  }
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace remedi::app;
  CLI::App app{"remedi: digital twin of the ReMeDi tele-echography arm"};
  app.set_version_flag("--version", std::string("remedi ") + REMEDI_VERSION);
  app.require_subcommand(1);
  GlobalOptions global;
  const char* env_root = std::getenv("REMEDI_ROOT");
  global.root = env_root ? env_root : REMEDI_DEFAULT_ROOT;
  app.add_option("--root", global.root,
                 "project folder with models/ and scenarios/ (default: $REMEDI_ROOT or the "
                 "source tree)")
      ->capture_default_str();

  Runner selected;
  addKinematicsCommands(app, global, selected);
  addRunCommand(app, global, selected);
  addEmulateCommand(app, global, selected);
  addSnapshotCommand(app, global, selected);
  addReportCommand(app, global, selected);
  addSweepCommand(app, global, selected);
  addKeygenCommand(app, global, selected);
  addMasterCommand(app, global, selected);
  addRelayCommand(app, global, selected);
  addShadowCommand(app, global, selected);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "remedi: " << optionMessage(e) << "\n";
    return kExitInvalidInput;
  }
  try {
    return selected ? selected() : kExitInvalidInput;
  } catch (const remedi::scenarios::OutputError& e) {  // an output that cannot be written
    std::cerr << "remedi: " << e.what() << "\n";
    return kExitIoError;
  } catch (const std::filesystem::filesystem_error& e) {
    // Only the output folder is created or written through std::filesystem.
    std::cerr << "remedi: --out: expected a folder that can be created and written, got "
              << e.path1().string() << " (" << e.code().message() << ")\n";
    return kExitInvalidInput;
  } catch (const std::exception& e) {
    std::cerr << "remedi: " << e.what() << "\n";
    return kExitInvalidInput;
  }
}
