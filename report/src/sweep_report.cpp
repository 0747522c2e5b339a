#include "remedi/report/sweep_report.hpp"

#include <map>

#include "page.hpp"
#include "report_assets.hpp"

namespace remedi::report {

std::uintmax_t writeSweepReport(const SweepReportOptions& o) {
  std::map<std::string, std::string> parts;
  for (const WebLibrary& lib : webLibraries()) {
    const std::string p = lib.path;
    if (p == "dygraphs/dygraph.min.js") parts["DYGRAPH_JS"] = detail::webLibrary(o.js_dir, lib);
    if (p == "dygraphs/dygraph.min.css") parts["DYGRAPH_CSS"] = detail::webLibrary(o.js_dir, lib);
  }
  nlohmann::json data;
  data["meta"] = {{"generator", o.generator}};
  data["sweep"] = o.sweep;
  data["runs"] = o.runs;
  parts["TITLE"] = detail::htmlEscape("sweep " + o.sweep.value("name", std::string()));
  parts["REPORT_CSS"] = assets::kReportCss;
  parts["SWEEP_CSS"] = assets::kSweepCss;
  parts["SWEEP_JS"] = assets::kSweepJs;
  parts["DATA"] = detail::scriptSafeJson(data);
  const std::string page = detail::fillTemplate(assets::kSweepHtml, parts);
  detail::writeAtomically(o.path, page);
  return page.size();
}

}  // namespace remedi::report
