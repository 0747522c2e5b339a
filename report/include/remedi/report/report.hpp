// The run report: one self-contained HTML file (report.html) beside a finished run's
// outputs, built from its log.csv, summary.json and scenario.yaml (and its MP4, when there
// is one). Plots of the logged signals down-sampled for display (M4: every bucket's first,
// last, minimum and maximum sample), the decision maker's state as a band, the
// expectations, the video and a 3D replay, on one time axis with a shared cursor. The
// JavaScript libraries (dygraphs, three.js) are read from the Debian packages at report time
// and inlined: the page needs no network. docs/report.md describes the page.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace remedi::report {

/// The folder is not a readable run: a missing or malformed log.csv, summary.json or
/// scenario.yaml. The message names the file.
class ReportInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The report cannot be built or written: a JavaScript library or the scene missing, a
/// write that failed. The message names the file (and the Debian package for a library).
class ReportOutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ReportOptions {
  std::string dir;         ///< the run's output folder
  std::string scene_path;  ///< the MJCF the replay draws (models/remedi_scene.xml)
  std::string js_dir = "/usr/share/javascript";  ///< where Debian installs libjs-* packages
  std::string generator = "remedi";              ///< named in the page's footer
  /// M4 buckets over the run: about one per pixel column of a full-width plot in a 1400 px
  /// window; the joints' plots, half as wide, get half as many.
  int buckets = 900;
  double replay_fps = 30.0;  ///< frames of the 3D replay per simulated second
};

/// A JavaScript or CSS file the page inlines, and the Debian package that installs it.
struct WebLibrary {
  const char* path;  ///< relative to ReportOptions::js_dir
  const char* package;
};
const std::vector<WebLibrary>& webLibraries();

struct ReportInfo {
  std::string path;          ///< DIR/report.html
  std::uintmax_t bytes = 0;  ///< its size
  std::int64_t rows = 0;     ///< log rows read
  bool passed = false;
  double open_at_s = 0.0;           ///< where the cursor starts (a failed run: its first failure)
  std::vector<std::string> panels;  ///< the panels the page has, in order
  std::size_t points = 0;           ///< plotted points, all series
  std::size_t frames = 0;           ///< 3D replay frames
};

/// Builds DIR/report.html (written through a temporary file and a rename).
ReportInfo writeReport(const ReportOptions& options);

}  // namespace remedi::report
