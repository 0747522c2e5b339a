#include "remedi/sim/overlay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace remedi::sim {
namespace {

constexpr double kArrowMetresPerNewton = 0.005;  // 40 N -> 20 cm, about the probe's length
constexpr double kArrowMaxLength = 0.3;          // [m], for forces far above any limit
constexpr double kArrowMinForce = 0.1;           // [N] below this there is no arrow
constexpr double kArrowRadius = 0.005;           // shaft [m]
constexpr double kArrowOffset = 0.045;           // beside the tip, clear of the probe head [m]

float lerp(float a, float b, double s) {
  return a + static_cast<float>(s) * (b - a);
}

// Pixel width of `text` in the context's normal font (MuJoCo's fonts cover ASCII < 127).
int textWidth(const mjrContext& con, const char* text) {
  int w = 0;
  for (const char* c = text; *c; ++c) {
    const auto code = static_cast<unsigned char>(*c);
    if (code < 127) w += con.charWidth[code];
  }
  return w;
}

// Pixel width of the widest line of a '\n'-separated text, normal font.
int widestLine(const mjrContext& con, const char* text) {
  int widest = 0, w = 0;
  for (const char* c = text;; ++c) {
    if (*c == '\n' || *c == '\0') {
      widest = std::max(widest, w);
      w = 0;
      if (*c == '\0') return widest;
    } else if (static_cast<unsigned char>(*c) < 127) {
      w += con.charWidth[static_cast<unsigned char>(*c)];
    }
  }
}

int bigTextWidth(const mjrContext& con, const char* text) {
  int w = 0;
  for (const char* c = text; *c; ++c) {
    const auto code = static_cast<unsigned char>(*c);
    if (code < 127) w += con.charWidthBig[code];
  }
  return w;
}

void listText(OverlayTextList* list, const char* text, int font, int x, int y,
              const std::array<float, 3>& rgb) {
  if (list->count >= OverlayTextList::kMaxRuns) return;
  OverlayText& run = list->runs[list->count++];
  std::snprintf(run.text, sizeof run.text, "%s", text);
  run.font = font;
  run.x = x;
  run.y = y;
  run.rgb = rgb;
}

// Left-aligned text at (left, bottom) [px]: mjr_label centres its text in the rectangle, so
// a transparent rectangle exactly as wide as the text puts it where we want it.
void textAt(const mjrContext& con, const char* text, int left, int bottom,
            const std::array<float, 3>& rgb, OverlayTextList* list) {
  if (list) {
    listText(list, text, mjFONT_NORMAL, left, bottom, rgb);  // mjr_label's pen: (0, 0)
    return;
  }
  const mjrRect rect{left, bottom, std::max(1, textWidth(con, text)), con.charHeight};
  mjr_label(rect, mjFONT_NORMAL, text, 0, 0, 0, 0, rgb[0], rgb[1], rgb[2], &con);
}

// mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, ...) with two columns, its text listed instead
// of drawn. MuJoCo 2.2.2 lays out each column in a viewport of its own: 5 px pads, W = 5 +
// the widest line + 8 and H = 5 + the rows (5 px apart) wide and high, the first at 5 px
// from the top left, the second 2 px before the first one's right edge; a background of
// black at half opacity over the whole viewport; each line's pen at (3, H - bottom of the
// line) in a projection of (W - 1) x (H - 1) units over W x H pixels, which the bitmap
// rounds down to whole pixels (3 and H - n exactly).
void overlayTopLeft(const char* left_column, const char* right_column, const mjrRect& viewport,
                    const mjrContext& con, OverlayTextList* list) {
  constexpr int kPad = 5;
  int skip = 0;
  const char* columns[2] = {left_column, right_column};
  const std::array<float, 3> colours[2] = {{0.7f, 0.7f, 0.7f}, {1.0f, 1.0f, 1.0f}};
  for (int c = 0; c < 2; ++c) {
    const char* text = columns[c];
    int rows = con.charHeight, width = 0, line = 0;
    for (const char* p = text; *p; ++p) {
      if (*p == '\n') {
        rows += kPad + con.charHeight;
        line = 0;
      } else {
        line += con.charWidth[static_cast<unsigned char>(*p)];
        width = std::max(width, line);
      }
    }
    const int w = kPad + width + 8, h = kPad + rows;
    const int left = viewport.left + skip + kPad;
    const int bottom = viewport.bottom + viewport.height - 1 - kPad - h;
    mjr_rectangle({left, bottom, w, h}, 0, 0, 0, 0.5f);
    int n = con.charHeight;
    const char* start = text;
    for (const char* p = text;; ++p) {
      if (*p == '\n' || *p == '\0') {
        char buffer[OverlayText::kMaxChars];
        const auto len =
            std::min<std::size_t>(static_cast<std::size_t>(p - start), sizeof buffer - 1);
        std::memcpy(buffer, start, len);
        buffer[len] = '\0';
        listText(list, buffer, mjFONT_NORMAL, left + 3, bottom + h - n, colours[c]);
        if (*p == '\0') break;
        n += kPad + con.charHeight;
        start = p + 1;
      }
    }
    skip = w - 2;
  }
}

// Keeps text inside a fixed buffer: snprintf truncates, never allocates.
template <size_t N>
void format(char (&buffer)[N], const char* fmt, auto... args) {
  std::snprintf(buffer, N, fmt, args...);
}

}  // namespace

// MuJoCo 2.2.2 makes fonts of 100% and more only (it turns 50 into 100).
int fontScaleForHeight(int height) {
  return height >= 600 ? mjFONTSCALE_150 : mjFONTSCALE_100;
}

std::array<float, 3> forceColour(double force, double limit) {
  constexpr std::array<float, 3> green{0.25f, 0.85f, 0.3f}, yellow{1.0f, 0.82f, 0.1f},
      red{0.95f, 0.15f, 0.1f};
  const double s = limit > 0.0 ? std::max(0.0, force) / limit : 1.0;
  if (s <= 0.5) return green;
  if (s >= 1.0) return red;
  const bool low = s < 0.75;
  const auto& a = low ? green : yellow;
  const auto& b = low ? yellow : red;
  const double u = low ? (s - 0.5) / 0.25 : (s - 0.75) / 0.25;
  return {lerp(a[0], b[0], u), lerp(a[1], b[1], u), lerp(a[2], b[2], u)};
}

bool addForceArrow(mjvScene& scene, const Vector3d& p_S0, const Vector3d& f_S0, double limit) {
  const double magnitude = f_S0.norm();
  if (!(magnitude >= kArrowMinForce) || scene.ngeom >= scene.maxgeom) return false;
  // The probe hides anything drawn along its axis, and the normal force is along it: shift
  // the arrow sideways as the camera sees it (mjv_updateScene has set scene.camera).
  const Vector3d f_hat = f_S0 / magnitude;
  const mjvGLCamera& cam = scene.camera[0];
  const Vector3d forward(cam.forward[0], cam.forward[1], cam.forward[2]);
  Vector3d side = f_hat.cross(forward);
  if (side.norm() < 1e-3) side = f_hat.cross(Vector3d::UnitX());  // looking along the force
  if (side.norm() < 1e-3) side = f_hat.cross(Vector3d::UnitY());
  side.normalize();
  const Vector3d head = p_S0 + kArrowOffset * side;
  const double length = std::min(kArrowMetresPerNewton * magnitude, kArrowMaxLength);
  const Vector3d tail = head + length * f_hat;
  const std::array<float, 3> c = forceColour(magnitude, limit);
  const float rgba[4] = {c[0], c[1], c[2], 1.0f};
  mjvGeom* geom = scene.geoms + scene.ngeom;
  mjv_initGeom(geom, mjGEOM_ARROW, nullptr, nullptr, nullptr, rgba);
  mjv_makeConnector(geom, mjGEOM_ARROW, kArrowRadius, tail.x(), tail.y(), tail.z(), head.x(),
                    head.y(), head.z());
  geom->category = mjCAT_DECOR;
  geom->emission = 0.3f;  // stays readable in the arm's shadow
  geom->segid = scene.ngeom;
  ++scene.ngeom;
  return true;
}

void drawOverlay(const OverlayInfo& info, const mjrRect& viewport, const mjrContext& con,
                 OverlayTextList* list) {
  if (list) list->count = 0;
  const int ch = con.charHeight;
  const int pad = std::max(4, ch / 3);

  // Status block, top left, MuJoCo's usual two-column look.
  char values[512];
  format(values, "%.3f s\n%s\n%s\n%s\n%s", info.t, info.state.empty() ? "-" : info.state.c_str(),
         info.pedal ? "pressed" : "released", info.coupled ? "coupled" : "decoupled",
         info.orientation_method.empty() ? "-" : info.orientation_method.c_str());
  const char* labels = "Time\nState\nPedal\nCoupling\nOrientation";
  if (list) {
    overlayTopLeft(labels, values, viewport, con, list);
  } else {
    mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, labels, values, &con);
  }

  // Contact force, bottom left: caption and number above a bar whose full scale is 1.25
  // times the limit, so the limit mark sits inside it.
  const double limit = info.force_limit > 0.0 ? info.force_limit : 40.0;
  const double full_scale = 1.25 * limit;
  const std::array<float, 3> colour = forceColour(info.contact_force, limit);
  char number[64], limit_text[32];
  format(number, "%.1f N", info.contact_force);
  format(limit_text, "%.0f N", limit);
  const char* caption = "Contact force ";
  const int bar_w = std::max(std::min(viewport.width / 3, 28 * ch), 8 * ch);
  const int bar_h = std::max(6, (2 * ch) / 3);
  const int panel_w = bar_w + 2 * pad;
  const int panel_h = pad + ch + pad + bar_h + pad + ch + pad;
  const int left = viewport.left + pad, bottom = viewport.bottom + pad;
  mjr_rectangle({left, bottom, panel_w, panel_h}, 0, 0, 0, 0.5f);

  const int bar_left = left + pad, bar_bottom = bottom + pad + ch + pad;
  mjr_rectangle({bar_left, bar_bottom, bar_w, bar_h}, 0.3f, 0.3f, 0.3f, 0.9f);
  const double fill = std::clamp(info.contact_force / full_scale, 0.0, 1.0);
  const int fill_w = static_cast<int>(std::lround(fill * bar_w));
  if (fill_w > 0) {
    mjr_rectangle({bar_left, bar_bottom, fill_w, bar_h}, colour[0], colour[1], colour[2], 1.0f);
  }
  const int mark_x = bar_left + static_cast<int>(std::lround(bar_w / 1.25));
  const int mark_w = std::max(2, ch / 8);
  mjr_rectangle({mark_x - mark_w / 2, bar_bottom - pad / 2, mark_w, bar_h + pad}, 1, 1, 1, 1);
  // The limit's value under its mark; the scale's zero is the bar's left end.
  const int limit_w = textWidth(con, limit_text);
  textAt(con, limit_text, std::min(mark_x - limit_w / 2, bar_left + bar_w - limit_w), bottom + pad,
         {0.85f, 0.85f, 0.85f}, list);
  const int caption_bottom = bar_bottom + bar_h + pad;
  textAt(con, caption, bar_left, caption_bottom, {0.75f, 0.75f, 0.75f}, list);
  textAt(con, number, bar_left + textWidth(con, caption), caption_bottom, colour, list);

  // Fault: a red banner at the top right in the big font; in the normal font, or below the
  // status block, when it would cover that block.
  if (info.fault) {
    char banner[256];
    format(banner, "FAULT: %s", info.fault->c_str());
    // mjr_overlay's block: two columns of text with 5 px pads, 5 rows 5 px apart.
    const int status_w = widestLine(con, labels) + widestLine(con, values) + 40;
    const int status_h = 5 * ch + 30;
    int font = mjFONT_BIG;
    int w = bigTextWidth(con, banner) + 4 * pad;
    if (w + 2 * pad > viewport.width - status_w) {
      font = mjFONT_NORMAL;
      w = textWidth(con, banner) + 4 * pad;
    }
    w = std::min(w, viewport.width - 2 * pad);
    const int h = (font == mjFONT_BIG ? con.charHeightBig : ch) + 2 * pad;
    const bool beside = w + 2 * pad <= viewport.width - status_w;
    const int top = viewport.bottom + viewport.height - pad - (beside ? 0 : status_h + pad);
    const mjrRect rect{viewport.left + viewport.width - w - pad, top - h, w, h};
    if (list) {
      // mjr_label's pen: the text centred, never left of the rectangle.
      const int text_w = font == mjFONT_BIG ? bigTextWidth(con, banner) : textWidth(con, banner);
      const int text_h = font == mjFONT_BIG ? con.charHeightBig : ch;
      mjr_label(rect, font, nullptr, 0.8f, 0.05f, 0.05f, 0.85f, 1, 1, 1, &con);
      listText(list, banner, font, rect.left + std::max(0, (w - text_w) / 2),
               rect.bottom + (h - text_h) / 2, {1.0f, 1.0f, 1.0f});
    } else {
      mjr_label(rect, font, banner, 0.8f, 0.05f, 0.05f, 0.85f, 1, 1, 1, &con);
    }
  }
}

}  // namespace remedi::sim
