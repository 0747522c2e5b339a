// yaml_util's parse (issue 16): a text is parsed a second time, to count its documents, only
// when a second document can follow its first. The verdict must stay yaml-cpp's own: its
// parser, run over the whole text, is the oracle, on every scenario and model file and on
// variants of them with a line inserted that could end a document or break the text.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include "remedi/scenarios/yaml_util.hpp"

using namespace remedi;

namespace {

// The documents yaml-cpp's parser finds in the text (counting stops at 2); -1 for a syntax
// error anywhere.
int documentsFound(const std::string& text) {
  struct Counter : YAML::EventHandler {
    int documents = 0;
    void OnDocumentStart(const YAML::Mark&) override { ++documents; }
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
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    Counter counter;
    while (counter.documents < 2 && parser.HandleNextDocument(counter)) {
    }
    return counter.documents;
  } catch (const YAML::Exception&) {
    return -1;
  }
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The text with `line` inserted before its line number `at` (0-based; past the end: appended).
std::string inserted(const std::string& text, std::size_t at, const std::string& line) {
  std::size_t pos = 0;
  for (std::size_t k = 0; k < at && pos < text.size(); ++k) {
    const std::size_t nl = text.find('\n', pos);
    pos = nl == std::string::npos ? text.size() : nl + 1;
  }
  std::string out = text.substr(0, pos);
  if (!out.empty() && out.back() != '\n') out += '\n';
  return out + line + "\n" + text.substr(pos);
}

}  // namespace

TEST_CASE("A second document is refused exactly when yaml-cpp's parser finds one") {
  std::vector<std::string> texts;
  for (const char* folder : {"scenarios", "models"}) {
    for (const auto& e :
         std::filesystem::directory_iterator(std::string(REMEDI_TEST_ROOT) + "/" + folder)) {
      if (e.path().extension() == ".yaml") texts.push_back(slurp(e.path()));
    }
  }
  REQUIRE(texts.size() > 40);
  // Lines that end a document, start a second one, or are out of place in a mapping.
  const std::vector<std::string> lines = {
      "---", "--- x: 1", "...",     "... ",    "%YAML 1.2", "%TAG ! tag:x,2000:",
      "- x", "  - x",    "[a, b]",  "{a: 1}",  "? k",       ": v",
      "x",   "  y: 1",   "&a b: 1", "!t c: 2", "'q': 1",    "\"q\": 1",
      "# c", "",         "--",      "-",       ".. x",      " , s: 1",
      "*a",  "z: |",     "\tt: 1",  "w: [1,"};
  int checked = 0, second = 0, syntax = 0;
  for (const std::string& base : texts) {
    const std::size_t n_lines =
        static_cast<std::size_t>(std::count(base.begin(), base.end(), '\n'));
    std::vector<std::string> variants = {base, "  " + base, "a: 1\n" + base};
    for (const std::size_t at : {std::size_t{0}, n_lines / 2, n_lines + 1}) {
      for (const std::string& line : lines) variants.push_back(inserted(base, at, line));
    }
    for (const std::string& text : variants) {
      const int documents = documentsFound(text);
      std::string message;
      try {
        scenarios::loadYamlValue(text, "text");
      } catch (const scenarios::InputError& e) {
        message = e.what();
      }
      const bool refused_second = message.find("got a second one") != std::string::npos;
      const bool refused_syntax = message.find("got a syntax error") != std::string::npos;
      INFO("text:\n" << text << "\nparser: " << documents << " documents; message: " << message);
      if (documents < 0) {
        CHECK(refused_syntax);
        ++syntax;
      } else {
        CHECK(refused_second == (documents >= 2));
        CHECK(!refused_syntax);
        second += documents >= 2;
      }
      ++checked;
    }
  }
  // The variants reach every branch: one document, a second one, a syntax error.
  INFO(checked << " texts, " << second << " with a second document, " << syntax
               << " syntax errors");
  CHECK(second > 100);
  CHECK(syntax > 100);
  CHECK(checked - second - syntax > 100);
}
