// What a video frame shows on top of the 3D scene: time, the decision maker's state, the
// contact force (a number, a bar with the limit marked, and an arrow at the probe tip),
// pedal, coupling, orientation method and any fault. Drawn with MuJoCo's own 2D functions
// (mjr_overlay, mjr_rectangle, mjr_label) and one decor geom (mjGEOM_ARROW).
#pragma once

#include <array>
#include <optional>
#include <string>

#include <mujoco/mujoco.h>

#include "remedi/controller/types.hpp"

namespace remedi::sim {

struct OverlayInfo {
  double t = 0.0;              ///< simulation time [s]
  std::string state;           ///< decision-maker state name
  double contact_force = 0.0;  ///< |f| shown as number and bar [N]
  double force_limit = 40.0;   ///< marked on the bar; colours scale to it [N]
  /// Force the patient exerts on the probe (ContactTruth::f_S0), in S0 [N]; drawn as an
  /// arrow at the probe tip.
  Vector3d f_S0_contact = Vector3d::Zero();
  bool pedal = false;                ///< foot pedal pressed
  bool coupled = false;              ///< master and slave coupled
  std::string orientation_method;    ///< e.g. "mixed"
  std::optional<std::string> fault;  ///< shown in a red banner when set
};

/// Readout colour for a force: green up to half the limit, yellow at three quarters, red
/// at and above the limit, blended in between. RGB in [0, 1].
std::array<float, 3> forceColour(double force, double limit);

/// Appends to `scene` (after mjv_updateScene) an arrow for the contact force `f_S0` [N]
/// acting at `p_S0` [m]: it points along the force the probe exerts on the patient (-f_S0),
/// its head 4.5 cm beside p_S0 as the scene's camera sees it (the probe would hide it on its
/// axis), 5 mm per N up to 30 cm, coloured as forceColour(). Nothing when |f| < 0.1 N or the
/// scene is full. Returns whether an arrow was added.
bool addForceArrow(mjvScene& scene, const Vector3d& p_S0, const Vector3d& f_S0, double limit);

/// One run of text of the overlay: drawn with its first glyph's pen at (x, y) [px, from the
/// framebuffer's bottom left, as glRasterPos puts it], in the font (mjtFont: normal or big)
/// and colour (RGB in [0, 1]) MuJoCo would draw it with.
struct OverlayText {
  static constexpr int kMaxChars = 256;
  char text[kMaxChars] = {};
  int font = 0;
  int x = 0, y = 0;
  std::array<float, 3> rgb{};
};
/// The overlay's text of one frame, in drawing order (fixed size: no allocation per frame).
struct OverlayTextList {
  static constexpr int kMaxRuns = 16;
  OverlayText runs[kMaxRuns];
  int count = 0;
};

/// Draws the 2D overlay into the current framebuffer over `viewport` (after mjr_render).
/// Sizes follow the context's font, so the layout suits any frame size the font suits.
/// With `text` (not null) the rectangles are drawn and the text only listed there, where
/// MuJoCo's mjr_overlay and mjr_label would put it, for GlyphAtlas::draw to put into the
/// read-back frame (llvmpipe draws MuJoCo's bitmap fonts slowly).
void drawOverlay(const OverlayInfo& info, const mjrRect& viewport, const mjrContext& context,
                 OverlayTextList* text = nullptr);

/// The font scale (mjtFontScale) that keeps overlay text legible at a frame height [px]
/// without covering the scene.
int fontScaleForHeight(int height);

}  // namespace remedi::sim
