// remedi: the ReMeDi digital twin's command line.
#include <cstdlib>
#include <exception>
#include <iostream>

#include "commands.hpp"
#include "remedi/scenarios/output_files.hpp"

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

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitInvalidInput;
  }
  try {
    return selected ? selected() : kExitInvalidInput;
  } catch (const remedi::scenarios::OutputError& e) {  // an output that cannot be written
    std::cerr << "remedi: " << e.what() << "\n";
    return kExitIoError;
  } catch (const std::exception& e) {
    std::cerr << "remedi: " << e.what() << "\n";
    return kExitInvalidInput;
  }
}
