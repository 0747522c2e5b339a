#include "remedi/controller/teleop_link.hpp"

#include <cmath>

namespace remedi {

const char* toString(ChannelMode m) {
  return m == ChannelMode::kWave ? "wave" : "direct";
}

void WaveReceiver::arrive(const Vector3d& w, bool fresh, double dt) {
  budget_ += 0.5 * dt * w.cwiseAbs2();  // every arrival brings its energy, fresh or not
  if (fresh) {
    held_ = w;
    age_ = 0;
  }
}

Vector3d WaveReceiver::output(double dt, int hold_ticks) {
  if (age_ > hold_ticks) held_.setZero();  // no news for too long: no wave at all
  ++age_;
  Vector3d out = held_;
  for (int i = 0; i < 3; ++i) {
    const double e = 0.5 * dt * held_[i] * held_[i];
    if (e <= budget_[i]) {
      budget_[i] -= e;
    } else {  // not enough energy arrived for a full hold: scale down to what did
      out[i] = held_[i] * std::sqrt(budget_[i] / e);
      budget_[i] = 0.0;
    }
  }
  return out;
}

}  // namespace remedi
