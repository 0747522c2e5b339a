// remedi snapshot S.yaml --at T --out FILE.png: runs the scenario to time T and writes that
// instant as a PNG with the video's overlay. The run's log goes to a scratch folder.
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "remedi/scenarios/runner.hpp"
#include "remedi/scenarios/scenario.hpp"
#include "remedi/scenarios/yaml_util.hpp"

namespace remedi::app {

void addSnapshotCommand(CLI::App& app, const GlobalOptions& global, Runner& selected) {
  struct Options {
    std::string scenario, out, ultrasound, camera = "overview", size = "1280x720";
    double at = 0.0;
    std::vector<std::string> sets;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("snapshot", "one frame of a scenario at time T, as PNG");
  cmd->add_option("scenario", o->scenario, "scenario file")->required();
  cmd->add_option("--at", o->at, "simulated time of the frame [s]")->required();
  cmd->add_option("--out", o->out, "PNG file to write (the scene)");
  cmd->add_option("--ultrasound", o->ultrasound,
                  "PNG file to write the ultrasound image to (docs/ultrasound.md)");
  cmd->add_option("--camera", o->camera, "overview, side, probe_closeup or probe_track")
      ->capture_default_str();
  cmd->add_option("--size", o->size, "WxH [px]")->capture_default_str();
  cmd->add_option("--set", o->sets, "override KEY=VALUE in the scenario")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->callback([&global, &selected, o] {
    selected = [&global, o]() -> int {
      scenarios::LoadOptions load;
      load.root = global.root;
      load.sets = o->sets;
      const scenarios::Scenario sc = scenarios::loadScenario(o->scenario, load);
      if (!(o->at >= 0.0 && o->at <= sc.duration_s)) {
        throw scenarios::InputError("--at: expected a time in [0, " +
                                    std::to_string(sc.duration_s) + "] s (the scenario's), got " +
                                    std::to_string(o->at));
      }
      if (o->out.empty() && o->ultrasound.empty()) {
        throw scenarios::InputError(
            "snapshot: expected --out FILE.png, --ultrasound FILE.png or both, got neither");
      }
      for (const std::string& file : {o->out, o->ultrasound}) {
        if (file.empty()) continue;
        const std::filesystem::path p(file);
        const auto dir = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
        if (!std::filesystem::is_directory(dir)) {
          throw scenarios::InputError(
              "--out/--ultrasound: expected a file in an existing folder, got " + file +
              " (no folder " + dir.string() + ")");
        }
      }
      const std::filesystem::path png(o->out.empty() ? o->ultrasound : o->out);
      const auto folder = png.has_parent_path() ? png.parent_path() : std::filesystem::path(".");
      if (!std::filesystem::is_directory(folder)) {
        throw scenarios::InputError("--out: expected a file in an existing folder, got " + o->out +
                                    " (no folder " + folder.string() + ")");
      }
      scenarios::RunOptions run;
      // A scratch folder of this process's own: run folders are locked for their run, and
      // two snapshots of one scenario must not refuse each other.
      const std::filesystem::path scratch =
          std::filesystem::temp_directory_path() /
          ("remedi_snapshot_" + sc.name + "_" + std::to_string(::getpid()));
      run.out_dir = scratch.string();
      scenarios::RunOptions::Snapshot snapshot;
      snapshot.at = o->at;
      snapshot.path = o->out;
      snapshot.ultrasound_path = o->ultrasound;
      snapshot.camera = o->camera;
      parseSize(o->size, snapshot.width, snapshot.height);
      run.snapshot = snapshot;
      scenarios::runScenario(sc, run);
      std::error_code ignored;
      std::filesystem::remove_all(scratch, ignored);
      if (!std::filesystem::exists(png)) {
        std::cerr << "remedi snapshot: the run ended before t = " << o->at << " s\n";
        return kExitFailed;
      }
      if (!o->out.empty()) std::cout << o->out << "\n";
      if (!o->ultrasound.empty()) std::cout << o->ultrasound << "\n";
      return kExitOk;
    };
  });
}

}  // namespace remedi::app
