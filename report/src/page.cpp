#include "page.hpp"

#include <fstream>
#include <sstream>
#include <vector>

namespace remedi::report::detail {

namespace fs = std::filesystem;
using nlohmann::json;

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string webLibrary(const std::string& dir, const WebLibrary& lib) {
  const std::string path = dir + "/" + lib.path;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw ReportOutputError(path + ": expected the file of the Debian package " + lib.package +
                            " (scripts/install-deps.sh installs it), got no such file");
  }
  std::string text = readFile(path);
  // The page has no map files beside it; and nothing may close the inline <script>.
  std::size_t p;
  while ((p = text.find("//# sourceMappingURL=")) != std::string::npos) {
    text.erase(
        p, text.find('\n', p) == std::string::npos ? std::string::npos : text.find('\n', p) - p);
  }
  while ((p = text.find("/*# sourceMappingURL=")) != std::string::npos) {
    const std::size_t e = text.find("*/", p);
    text.erase(p, e == std::string::npos ? std::string::npos : e + 2 - p);
  }
  for (p = text.find("</script"); p != std::string::npos; p = text.find("</script", p + 2)) {
    text.replace(p, 2, "<\\/");
  }
  return text;
}

// The MP4 of the run: summary.json's video path (as written, else in DIR by its name), else
// the only *.mp4 in DIR. Returned relative to DIR when it is inside it.
std::string findVideo(const fs::path& dir, const json& summary) {
  std::error_code ec;
  std::vector<fs::path> candidates;
  if (summary.contains("video") && summary["video"].is_object() &&
      summary["video"].value("path", std::string()) != "") {
    const fs::path p = summary["video"]["path"].get<std::string>();
    candidates.push_back(p);
    candidates.push_back(dir / p.filename());
  } else {
    std::vector<fs::path> found;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      if (e.path().extension() == ".mp4") found.push_back(e.path());
    }
    if (found.size() == 1) candidates.push_back(found[0]);
  }
  for (const fs::path& c : candidates) {
    if (!fs::is_regular_file(c, ec) || fs::file_size(c, ec) == 0) continue;
    const fs::path abs = fs::weakly_canonical(c, ec);
    const fs::path rel = abs.lexically_relative(fs::weakly_canonical(dir, ec));
    if (!rel.empty() && rel.native().rfind("..", 0) != 0) return rel.generic_string();
    return "file://" + abs.generic_string();
  }
  return "";
}

std::string htmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

// JSON inside <script type="application/json">: "<" only occurs in strings, where \u003c
// reads the same and cannot close the element.
std::string scriptSafeJson(const json& j) {
  const std::string s = j.dump(-1, ' ', false, json::error_handler_t::replace);
  std::string o;
  o.reserve(s.size() + 64);
  for (char c : s) {
    if (c == '<') {
      o += "\\u003c";
    } else {
      o += c;
    }
  }
  return o;
}

void writeAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw ReportOutputError(path + ": expected a writable file, got no access to " + tmp);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.flush();
    if (!out) {
      out.close();
      std::error_code ec;
      fs::remove(tmp, ec);
      throw ReportOutputError(path + ": expected to write " + std::to_string(text.size()) +
                              " bytes, got a write error (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw ReportOutputError(path + ": expected to rename " + tmp + " over it, got " + ec.message());
  }
}

std::string fillTemplate(const std::string& tpl, const std::map<std::string, std::string>& parts) {
  std::string page;
  page.reserve(tpl.size() + 4 * 1024 * 1024);
  std::size_t pos = 0;
  while (true) {
    const std::size_t a = tpl.find("@@", pos);
    if (a == std::string::npos) break;
    const std::size_t b = tpl.find("@@", a + 2);
    if (b == std::string::npos) break;
    const auto it = parts.find(tpl.substr(a + 2, b - a - 2));
    if (it == parts.end()) {
      page.append(tpl, pos, b - pos);
      pos = b;
      continue;
    }
    page.append(tpl, pos, a - pos);
    page += it->second;
    pos = b + 2;
  }
  page.append(tpl, pos, std::string::npos);
  return page;
}

}  // namespace remedi::report::detail
