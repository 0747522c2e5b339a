// The report page's template, style sheet and script (report/web/), compiled in by
// report/embed_assets.cmake.
#pragma once

namespace remedi::report::assets {
extern const char* const kReportHtml;  ///< the page, with @@NAME@@ markers for the parts
extern const char* const kReportCss;
extern const char* const kReportJs;
extern const char* const kSweepHtml;  ///< the sweep report (sweep_report.cpp)
extern const char* const kSweepCss;
extern const char* const kSweepJs;
}  // namespace remedi::report::assets
