// The event registry's lookups (scenario_events.hpp).
#include "remedi/scenarios/scenario_events.hpp"

#include <utility>
#include <vector>

namespace remedi::scenarios {
namespace {

template <std::size_t... I>
EventAction makeEventAt(std::size_t index, std::index_sequence<I...>) {
  EventAction out;
  ((index == I ? (out.emplace<I>(), 0) : 0), ...);
  return out;
}

}  // namespace

const char* toString(MoveProfile) {
  return "quintic";
}

const char* toString(WorldType t) {
  for (const auto& n : kWorldTypes) {
    if (n.value == t) return n.name;
  }
  return "?";
}

int findEventType(std::string_view name) {
  for (std::size_t i = 0; i < kEventInfos.size(); ++i) {
    if (name == kEventInfos[i].name) return static_cast<int>(i);
  }
  return -1;
}

EventAction makeEvent(std::size_t index) {
  return makeEventAt(index, std::make_index_sequence<kNumEventTypes>{});
}

std::span<const Named<RccsCommand>> RccsEvent::commands() {
  static const std::vector<Named<RccsCommand>> list = [] {
    std::vector<Named<RccsCommand>> l;
    for (int i = 1; i < kNumRccsCommands; ++i) {
      const auto c = static_cast<RccsCommand>(i);
      l.push_back({toString(c), c});
    }
    return l;
  }();
  return list;
}

std::span<const Named<FaultType>> FaultEvent::types() {
  static const std::vector<Named<FaultType>> list = [] {
    std::vector<Named<FaultType>> l;
    for (int i = 0; i <= static_cast<int>(kLastFaultType); ++i) {
      const auto t = static_cast<FaultType>(i);
      l.push_back({toString(t), t});
    }
    return l;
  }();
  return list;
}

}  // namespace remedi::scenarios
