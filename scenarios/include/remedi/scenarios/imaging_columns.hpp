// The ultrasound image's log columns (docs/ultrasound.md): us_coupled and one us_view_<organ>
// per organ of this fixed list, written after `fault` only when the scenario's patient has
// `imaging.enabled: true`, so that every other log keeps its bytes. An anatomy's shapes
// name their organ (`view`) from this list.
#pragma once

#include <array>
#include <string_view>

#include "remedi/scenarios/log_columns.hpp"

namespace remedi::scenarios {

inline constexpr std::array<const char*, 7> kUsViews = {
    "liver", "gallbladder", "kidney_right", "aorta", "spine", "rib", "heart"};
inline constexpr int kNumUsColumns = 1 + static_cast<int>(kUsViews.size());

namespace col {
inline constexpr int kUs = kCount;  ///< us_coupled, then us_view_<kUsViews[i]> (LogRow::v only)
}  // namespace col

/// "us_coupled", "us_view_liver", ...: the column's offset from col::kUs, -1 for another name.
inline int usColumn(std::string_view name) {
  if (name == "us_coupled") return 0;
  constexpr std::string_view prefix = "us_view_";
  if (name.substr(0, prefix.size()) != prefix) return -1;
  for (std::size_t i = 0; i < kUsViews.size(); ++i) {
    if (name.substr(prefix.size()) == kUsViews[i]) return 1 + static_cast<int>(i);
  }
  return -1;
}

/// Index of a view name in kUsViews, -1 when it is none of them.
inline int usViewIndex(std::string_view name) {
  for (std::size_t i = 0; i < kUsViews.size(); ++i) {
    if (name == kUsViews[i]) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace remedi::scenarios
