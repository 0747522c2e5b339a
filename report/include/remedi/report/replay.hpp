// The 3D replay of a run: the scene's bodies as the MJCF draws them (its primitive geoms,
// with their sizes and colours) and, at a fixed frame rate, the pose of every moving body,
// computed at report time by MuJoCo's own forward kinematics (mj_kinematics) from the
// logged joint angles. The runner is not involved: any log with q1..q7 can be replayed.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace remedi::report {

struct ReplayOptions {
  std::string scene_path;  ///< the MJCF (models/remedi_scene.xml)
  double fps = 30.0;       ///< frames per second of simulated time
  std::int64_t t_end_ms = 0;
  /// The arm powered up unhomed (initial condition power_off): until a joint's encoder
  /// offset latches at homing, its logged angle counts from `q_start` (its angle at power-up).
  bool unhomed = false;
  std::array<double, 7> q_start{};  ///< [rad]
  std::size_t max_frames = 20000;   ///< long runs get a lower frame rate
};

class Replay {
 public:
  explicit Replay(const ReplayOptions& options);  ///< loads the scene; throws std::runtime_error
  ~Replay();
  Replay(const Replay&) = delete;
  Replay& operator=(const Replay&) = delete;

  /// One logged row, in time order: t [ms], the logged joint angles [rad] and the true
  /// contact force fc [N] (for the arrow). Records the frames due up to t.
  void addRow(std::int64_t t_ms, const std::array<double, 7>& q_log,
              const std::array<double, 3>& fc);
  /// The scene and the frames, for the page (format in docs/report.md).
  nlohmann::json toJson() const;
  std::size_t frames() const { return frames_; }
  /// Each joint's torque limit [N m]: the range of the actuator that drives it in the MJCF
  /// (the URDF's effort limit, to which the board saturates); nan for a joint without one.
  std::array<double, 7> effortLimits() const;
  double fps() const { return fps_; }
  /// The angles the replay used for the last row: the logged ones plus, before a joint's
  /// homing latched, its power-up angle.
  const std::array<double, 7>& lastQ() const { return q_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double fps_ = 30.0;
  std::size_t frames_ = 0;
  std::array<double, 7> q_{};
};

}  // namespace remedi::report
