// The `remedi` subcommands. Each registers itself on the CLI11 app and returns the process
// exit status from its run function: 0 success, 1 a failed expectation (or a failed or
// interrupted run), 2 invalid input, 3 an output that could not be written (I/O error).
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <string>

namespace remedi::app {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;
inline constexpr int kExitInvalidInput = 2;
inline constexpr int kExitIoError = 3;  ///< disk full, file too large, ffmpeg died: output lost

/// Options every subcommand shares.
struct GlobalOptions {
  std::string root;  ///< project folder holding models/ and scenarios/
  std::string urdf() const { return root + "/models/remedi_arm.urdf"; }
  std::string scene() const { return root + "/models/remedi_scene.xml"; }
  std::string armParams() const { return root + "/models/arm_params.yaml"; }
};

using Runner = std::function<int()>;

/// `remedi fk` and `remedi gravity`.
void addKinematicsCommands(CLI::App& app, const GlobalOptions& global, Runner& selected);
void addRunCommand(CLI::App& app, const GlobalOptions& global, Runner& selected);
/// `remedi snapshot`: one frame of a scenario at a time, as PNG.
void addSnapshotCommand(CLI::App& app, const GlobalOptions& global, Runner& selected);
/// "WxH" for --size; throws scenarios::InputError.
void parseSize(const std::string& text, int& width, int& height);
/// "--seed N": a decimal in [0, 2^64 - 1], no sign, no wrap; throws scenarios::InputError.
std::uint64_t parseSeed(const std::string& text);
/// `remedi emulate`: the simulated board over the UDP protocol.
void addEmulateCommand(CLI::App& app, const GlobalOptions& global, Runner& selected);
/// `remedi sweep`: many runs over parameters, here or on Slurm (docs/sweeps.md).
void addSweepCommand(CLI::App& app, const GlobalOptions& global, Runner& selected);
/// `remedi keygen`: a fresh pre-shared key file (mode 600) for the master link's --key.
void addKeygenCommand(CLI::App& app, const GlobalOptions& global, Runner& selected);
/// `remedi master`: the doctor's station over the master link (issue 17).
void addMasterCommand(CLI::App& app, const GlobalOptions& global, Runner& selected);
/// `remedi relay`: a UDP forwarder with seeded impairments per direction (issue 17).
void addRelayCommand(CLI::App& app, const GlobalOptions& global, Runner& selected);
/// `remedi shadow`: the shadow twin beside a mirrored run (issue 18, docs/shadow.md).
void addShadowCommand(CLI::App& app, const GlobalOptions& global, Runner& selected);

}  // namespace remedi::app
