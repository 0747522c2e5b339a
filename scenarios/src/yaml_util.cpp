#include "remedi/scenarios/yaml_util.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

namespace remedi::scenarios {
namespace {

// The key a syntax error is about: the key on the error's line (or the nearest line above
// with one), prefixed by the keys of the lines it is indented under.
std::string keyAtLine(const std::string& text, int line) {
  std::vector<std::string> lines;
  std::stringstream ss(text);
  for (std::string l; std::getline(ss, l);) lines.push_back(l);
  auto keyOf = [](const std::string& l, std::size_t& indent) -> std::string {
    std::size_t i = 0;
    while (i < l.size() && (l[i] == ' ' || l[i] == '-')) ++i;
    indent = i;
    std::size_t j = i;
    while (j < l.size() && (std::isalnum(static_cast<unsigned char>(l[j])) || l[j] == '_' ||
                            l[j] == '.' || l[j] == '@'))
      ++j;
    if (j == i || j >= l.size() || l[j] != ':') return "";
    return l.substr(i, j - i);
  };
  std::string path;
  std::size_t limit = std::string::npos;
  for (int k = std::min<int>(line, static_cast<int>(lines.size()) - 1); k >= 0; --k) {
    std::size_t indent = 0;
    const std::string key = keyOf(lines[k], indent);
    if (key.empty() || (limit != std::string::npos && indent >= limit)) continue;
    path = path.empty() ? key : key + "." + path;
    limit = indent;
    if (indent == 0) break;
  }
  return path.empty() ? "(document)" : path;
}

// Walks a parsed tree once: a budget of node visits (an alias counts each time it is used,
// which is what a reader pays), one value per key, plain keys. Also finds a quoted scalar
// that runs to the end of the text (yaml-cpp 0.7 accepts that silently).
struct Checker {
  const std::string& text;
  const std::function<void(const YAML::Node&, const std::string&, const std::string&,
                           const std::string&)>& fail;
  std::size_t visits = 0;

  void walk(const YAML::Node& n, const std::string& path) {
    if (++visits > kMaxYamlNodes) {
      fail(n, path.empty() ? "(document)" : path,
           "at most " + std::to_string(kMaxYamlNodes) +
               " values (an alias counts each time it is used)",
           "more");
    }
    if (n.IsScalar()) {
      checkQuote(n, path);
    } else if (n.IsSequence()) {
      std::size_t i = 0;
      for (const auto& e : n) walk(e, path + "[" + std::to_string(i++) + "]");
    } else if (n.IsMap()) {
      std::set<std::string> seen;
      for (const auto& kv : n) {
        if (!kv.first.IsScalar()) {
          fail(kv.first, path.empty() ? "(top level)" : path, "a plain key", describe(kv.first));
        }
        const std::string key = path.empty() ? kv.first.Scalar() : path + "." + kv.first.Scalar();
        if (!seen.insert(kv.first.Scalar()).second) {
          fail(kv.first, key, "a single '" + kv.first.Scalar() + "' key", "a second one");
        }
        walk(kv.second, key);
      }
    }
  }

  void checkQuote(const YAML::Node& n, const std::string& path) {
    const auto pos = n.Mark().pos;
    if (pos < 0 || static_cast<std::size_t>(pos) >= text.size()) return;
    const char q = text[static_cast<std::size_t>(pos)];
    if (q != '"' && q != '\'') return;
    for (std::size_t i = static_cast<std::size_t>(pos) + 1; i < text.size(); ++i) {
      if (q == '"' && text[i] == '\\') {
        ++i;
      } else if (text[i] == q) {
        if (q == '\'' && i + 1 < text.size() && text[i + 1] == '\'') {
          ++i;
        } else {
          return;
        }
      }
    }
    fail(n, path.empty() ? "(document)" : path,
         std::string("a closing ") + q + " for the quoted string", "the end of the text");
  }
};

std::string lineCol(const YAML::Mark& m) {
  if (m.line < 0) return ":1";
  return ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

// Counts the documents of a stream and keeps the start of the last one; the events inside a
// document are not needed.
struct DocumentCounter : YAML::EventHandler {
  int documents = 0;
  YAML::Mark start = YAML::Mark::null_mark();
  void OnDocumentStart(const YAML::Mark& mark) override {
    ++documents;
    start = mark;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// The first document of the text, and the number of documents counted up to two. Never
// YAML::LoadAll: yaml-cpp 0.7's parser can stop short of text it cannot read (a line less
// indented than the document's first key, say) and then report an empty document at the
// same place for ever, which LoadAll collects until memory runs out. Counting stops at the
// second document, so such text is rejected as a second document where the reading stopped.
//
// The counting is a second parse of the whole text, as long as the first: it is skipped when
// no second document can follow. yaml-cpp ends a document at the end of the text, at a line
// that starts with "---" or "..." or a directive ("%"), or, for a block mapping whose first key
// is indented, at a line indented less than that key (the stop above). A block mapping whose
// first key is in column 0, in a text with none of those lines, ends at the end of the text:
// whatever else could end it is a syntax error, which YAML::Load has already thrown.
bool secondDocumentPossible(const std::string& text, const YAML::Node& first) {
  if (!first.IsMap() || first.Style() != YAML::EmitterStyle::Block || first.Mark().column != 0) {
    return true;
  }
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) return true;  // a byte order mark before the first line
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (i > 0 && text[i - 1] != '\n' && text[i - 1] != '\r') continue;  // a line's first character
    const char c = text[i];
    if (c == '%') return true;
    if ((c == '-' || c == '.') && text.compare(i, 3, std::string(3, c)) == 0) return true;
  }
  return false;
}

std::vector<YAML::Node> firstDocuments(const std::string& text, YAML::Mark& second) {
  std::vector<YAML::Node> docs;
  const YAML::Node first = YAML::Load(text);
  if (!secondDocumentPossible(text, first)) {
    docs.push_back(first);
    return docs;
  }
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentCounter counter;
  while (counter.documents < 2 && parser.HandleNextDocument(counter)) {
  }
  if (counter.documents >= 1) docs.push_back(first);
  if (counter.documents >= 2) {
    docs.emplace_back(YAML::NodeType::Null);
    second = counter.start;
  }
  return docs;
}

YAML::Node parseChecked(const std::string& text, const std::string& name, bool file) {
  // Messages: "FILE:LINE:COL: KEY: ..." for a file, "--set k=v: KEY: ..." for an option.
  auto prefix = [&](const YAML::Mark& m) { return file ? name + lineCol(m) : name; };
  std::vector<YAML::Node> docs;
  YAML::Mark second = YAML::Mark::null_mark();
  try {
    docs = firstDocuments(text, second);
  } catch (const YAML::ParserException& e) {
    throw InputError(prefix(e.mark) + ": " + keyAtLine(text, e.mark.line) +
                     ": expected valid YAML, got a syntax error: " + e.msg);
  }
  if (docs.size() > 1) {
    // The second document's mark, or the line of the second "---".
    YAML::Mark m = second;
    if (m.line < 0) {
      std::stringstream ss(text);
      int line = 0, seps = 0;
      for (std::string l; std::getline(ss, l); ++line) {
        if (l.rfind("---", 0) == 0 && ++seps == (text.rfind("---", 0) == 0 ? 2 : 1)) break;
      }
      m.line = line;
      m.column = 0;
    }
    throw InputError(prefix(m) + ": (document): expected one YAML document, got a second one");
  }
  if (docs.empty() || docs[0].IsNull()) {
    if (file) {
      throw InputError(name + ":1: (file): expected a YAML mapping, got an empty file");
    }
    return docs.empty() ? YAML::Node(YAML::NodeType::Null) : docs[0];
  }
  const std::function<void(const YAML::Node&, const std::string&, const std::string&,
                           const std::string&)>
      failer = [&](const YAML::Node& n, const std::string& key, const std::string& expected,
                   const std::string& got) {
        const std::string at = n.Mark().line < 0 ? ":1" : ":" + std::to_string(n.Mark().line + 1);
        throw InputError((file ? name + at : name) + ": " + key + ": expected " + expected +
                         ", got " + got);
      };
  Checker c{text, failer};
  c.walk(docs[0], "");
  return docs[0];
}

}  // namespace

YAML::Node loadYamlFile(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto st = fs::status(path, ec);
  auto bad = [&](const std::string& got) {
    throw InputError(path + ":1: (file): expected a readable YAML file, got " + got);
  };
  if (!fs::exists(st)) bad("no such file");
  if (fs::is_directory(st)) bad("a directory");
  if (!fs::is_regular_file(st)) bad("something that is not a regular file (a FIFO or device)");
  const auto size = fs::file_size(path, ec);
  if (ec) bad("one that cannot be read (" + ec.message() + ")");
  if (size > kMaxYamlFileBytes) {
    throw InputError(path + ":1: (file): expected a YAML file of at most " +
                     std::to_string(kMaxYamlFileBytes) + " bytes, got " + std::to_string(size) +
                     " bytes");
  }
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  if (!in) bad("one that cannot be read");
  return parseChecked(ss.str(), path, true);
}

YAML::Node loadYamlValue(const std::string& text, const std::string& origin) {
  if (text.size() > kMaxYamlFileBytes) {
    throw InputError(origin.substr(0, 40) + "...: expected a value of at most " +
                     std::to_string(kMaxYamlFileBytes) + " bytes, got " +
                     std::to_string(text.size()));
  }
  return parseChecked(text, origin, false);
}

std::string where(const std::string& file, const YAML::Node& node, const std::string& key) {
  std::string out = file;
  if (node.IsDefined() && node.Mark().line >= 0) {
    out += ':';
    out += std::to_string(node.Mark().line + 1);
  }
  out += ": ";
  out += key;
  return out;
}

namespace {
std::string oneLine(std::string s) {
  for (std::size_t i = 0; (i = s.find('\n', i)) != std::string::npos;) s.replace(i, 1, "\\n");
  return s;
}
}  // namespace

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined()) return "nothing (the key is missing)";
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "null";
    case YAML::NodeType::Scalar:
      return "'" + oneLine(node.Scalar()) + "'";
    case YAML::NodeType::Sequence:
      return "a list of " + std::to_string(node.size());
    case YAML::NodeType::Map:
      return "a mapping";
    default:
      return "an undefined value";
  }
}

std::string describeNumber(const YAML::Node& node) {
  if (node.IsDefined() && node.IsScalar() && node.Tag() == "!") {
    return "a quoted or block string '" + oneLine(node.Scalar()) + "'";
  }
  if (node.IsDefined() && node.IsScalar() && !isUntagged(node)) {
    return "'" + oneLine(node.Scalar()) + "' tagged " + node.Tag();
  }
  return describe(node);
}

bool isUntagged(const YAML::Node& node) {
  return node.Tag().empty() || node.Tag() == "?";
}

bool parseDecimal(const std::string& s, double& v) {
  std::size_t i = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  std::size_t digits = 0;
  while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++digits;
  if (i < s.size() && s[i] == '.') {
    ++i;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    std::size_t exp = 0;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++exp;
    if (exp == 0) return false;
  }
  if (i != s.size()) return false;
  v = std::strtod(s.c_str(), nullptr);
  return std::isfinite(v);
}

void fail(const std::string& file, const YAML::Node& node, const std::string& key,
          const std::string& expected, const std::string& got) {
  throw InputError(where(file, node, key) + ": expected " + expected + ", got " + got);
}

double readNumber(const std::string& file, const YAML::Node& node, const std::string& key) {
  if (!node.IsDefined() || !node.IsScalar()) fail(file, node, key, "a number", describe(node));
  double v = 0.0;
  if (!isUntagged(node) || !parseDecimal(node.Scalar(), v)) {
    fail(file, node, key, "a finite decimal number (unquoted)", describeNumber(node));
  }
  return v;
}

std::vector<double> readNumbers(const std::string& file, const YAML::Node& node,
                                const std::string& key, size_t count) {
  if (!node.IsDefined() || !node.IsSequence() || node.size() != count) {
    fail(file, node, key, "a list of " + std::to_string(count) + " numbers", describe(node));
  }
  std::vector<double> out;
  for (size_t i = 0; i < count; ++i) {
    out.push_back(readNumber(file, node[i], key + "[" + std::to_string(i) + "]"));
  }
  return out;
}

}  // namespace remedi::scenarios
