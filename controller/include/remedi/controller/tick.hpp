// The period of the 1 kHz tick, defined once. One tick is one control period of the PC, one
// period of the JointsController board and one MuJoCo step of the plant (sim::Plant refuses
// a scene with another timestep), so a command written at tick k shows in the state read at
// tick k+1 on either board (hal/joints_controller.hpp).
#pragma once

#include <chrono>

namespace remedi {

/// The tick period [s]. Parameter structs default their `dt` to it.
inline constexpr double kTickPeriod_s = 0.001;
/// The same period for the wall clock (real-time pacing, the board emulator's deadlines).
inline constexpr std::chrono::microseconds kTickPeriod{1000};
static_assert(std::chrono::duration<double>(kTickPeriod).count() == kTickPeriod_s,
              "one tick period in two units");

}  // namespace remedi
