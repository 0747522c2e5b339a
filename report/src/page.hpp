// The page's mechanics: the libraries read from Debian's /usr/share/javascript, the run's
// video found beside its log, the template filled in, the file written whole.
#pragma once

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "remedi/report/report.hpp"

namespace remedi::report::detail {

std::string readFile(const std::string& path);
/// A library's text, ready to inline (no source-map comment, nothing that closes the
/// script); throws ReportOutputError naming the file and its Debian package.
std::string webLibrary(const std::string& dir, const WebLibrary& lib);
/// The MP4 of the run (summary.json's video, else the one *.mp4 in DIR) as the page's
/// <video src>: relative to DIR when inside it, else a file:// URL; "" when there is none.
std::string findVideo(const std::filesystem::path& dir, const nlohmann::json& summary);
std::string htmlEscape(const std::string& s);
/// JSON for <script type="application/json">: "<" written as \u003c.
std::string scriptSafeJson(const nlohmann::json& j);
/// The template with each @@NAME@@ replaced by parts[NAME], in one pass.
std::string fillTemplate(const std::string& tpl, const std::map<std::string, std::string>& parts);
/// Writes through `path`.tmp and a rename; throws ReportOutputError.
void writeAtomically(const std::string& path, const std::string& text);

}  // namespace remedi::report::detail
