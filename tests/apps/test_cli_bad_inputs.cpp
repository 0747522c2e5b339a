// remedi run on bad input, table-driven: every rejection exits 2 and says where and what, as
// "FILE:LINE[:COLUMN]: KEY: expected ..., got ..." or "--option: ... expected ..., got ...".
// The table covers the scenario file (syntax, documents, size, aliases, numbers), the command
// line (--seed, --set, CLI11's own checks), the model files a --root points at (URDF inertia,
// q_init, the MJCF timestep, duplicate keys, filter cut-offs) and the 40 N safety limit, which
// may be lowered but never raised.
#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <string>
#include <vector>

#include "support/run_command.hpp"

using remedi::test::runRemedi;
using remedi::test::slurp;
namespace fs = std::filesystem;

namespace {

fs::path tmpDir() {
  static const fs::path dir =
      fs::temp_directory_path() / ("remedi_cli_bad_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

std::string writeFile(const std::string& name, const std::string& text) {
  const fs::path p = tmpDir() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

// A scenario that runs (joint level, 50 ms): each case breaks one thing in it.
constexpr const char* kGood = "name: bad_input\npc_side: joint_level\nduration: 0.05\n";

// A copy of models/ under a fresh root with `file` edited: the first `from` becomes `to`.
std::string rootWith(const std::string& tag, const std::string& file, const std::string& from,
                     const std::string& to) {
  const fs::path root = tmpDir() / ("root_" + tag);
  fs::remove_all(root);
  fs::create_directories(root);
  fs::copy(fs::path(REMEDI_TEST_ROOT) / "models", root / "models", fs::copy_options::recursive);
  const fs::path p = root / "models" / file;
  std::string text = slurp(p);
  if (from.empty()) {  // append
    text += to;
  } else {
    const auto at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
  }
  std::ofstream(p, std::ios::binary) << text;
  return root.string();
}

// The two accepted shapes of a rejection (after the "remedi: " prefix).
const std::regex kFileForm(R"(^remedi: [^:\n]+:[0-9]+(:[0-9]+)?: [^:\n]+: expected .+, got .+\n$)");
const std::regex kOptionForm(R"(^remedi: --[a-z][a-z-]*[^\n]*: expected .+, got .+\n$)");

struct BadInput {
  const char* what;
  std::function<std::string()> args;  // the command line after `remedi run`, set-up included
  const char* must_contain;           // the key (or option) the message must name
  bool option_form;                   // "--option: ..." rather than "FILE:LINE: KEY: ..."
};

std::string out() {
  return " --quiet --out " + (tmpDir() / "out").string();
}

std::string scenario(const std::string& name, const std::string& text) {
  return writeFile(name, text) + out();
}

std::string good() {
  return scenario("good.yaml", kGood);
}

std::string big(std::size_t bytes) {
  std::string s = kGood;
  s += "description: \"";
  s.append(bytes, 'x');
  s += "\"\n";
  return s;
}

// "a: &a [x, x, ...]" nine levels deep: 10^9 leaves from a few hundred bytes.
std::string laughs(bool flow_only) {
  std::string s = flow_only ? "{" : "";
  std::string prev = "x";
  for (int i = 0; i < 9; ++i) {
    const std::string name = "l" + std::to_string(i);
    std::string list = "[";
    for (int k = 0; k < 10; ++k) list += (k ? ", " : "") + (i == 0 ? "x" : "*" + prev);
    list += "]";
    s += (flow_only ? (i ? ", " : "") : "") + name + ": &" + name + " " + list +
         (flow_only ? "" : "\n");
    prev = name;
  }
  return s + (flow_only ? "}" : "");
}

const std::vector<BadInput>& table() {
  static const std::vector<BadInput> t = {
      // --- the scenario file: syntax and file-level problems
      {"unterminated double quote",
       [] { return scenario("q1.yaml", std::string(kGood) + "description: \"abc\n"); },
       "description", false},
      {"unterminated single quote",
       [] { return scenario("q2.yaml", "name: 'abc\nduration: 0.05\n"); }, "name", false},
      {"unterminated quote on duration",
       [] { return scenario("q3.yaml", "pc_side: joint_level\nduration: \"0.05\n"); }, "duration",
       false},
      {"unclosed flow list",
       [] { return scenario("s1.yaml", std::string(kGood) + "timeline: [1, 2\n"); }, "timeline",
       false},
      {"bad indentation",
       [] { return scenario("s2.yaml", "name: x\n  duration: 0.05\n pc_side: joint_level\n"); },
       ":", false},
      {"a tab for indentation",
       [] { return scenario("s3.yaml", "log:\n\tdecimate: 1\nduration: 0.05\n"); }, ":", false},
      {"a key without a value separator",
       [] { return scenario("s4.yaml", "duration 0.05\npc_side: joint_level\n"); }, ":", false},
      {"a directory", [] { return tmpDir().string() + out(); }, "(file)", false},
      {"a FIFO",
       [] {
         const std::string p = (tmpDir() / "fifo.yaml").string();
         ::unlink(p.c_str());
         ::mkfifo(p.c_str(), 0600);
         return p + out();
       },
       "(file)", false},
      {"no such file", [] { return (tmpDir() / "missing.yaml").string() + out(); }, "(file)",
       false},
      {"an empty file", [] { return scenario("empty.yaml", ""); }, "(file)", false},
      {"only a comment", [] { return scenario("comment.yaml", "# nothing\n"); }, "(file)", false},
      {"a second document",
       [] { return scenario("docs.yaml", std::string(kGood) + "---\nduration: 5\n"); },
       "(document)", false},
      {"a second, empty document",
       [] { return scenario("docs2.yaml", std::string(kGood) + "---\n"); }, "(document)", false},
      {"a file over 1 MB", [] { return scenario("big.yaml", big(2 << 20)); }, "(file)", false},
      {"alias expansion past the node budget",
       [] { return scenario("laughs.yaml", std::string(kGood) + laughs(false)); },
       "expected at most 100000 values", false},
      {"nesting 5000 levels deep",
       [] {
         return scenario("deep.yaml", std::string(kGood) + "timeline: " + std::string(5000, '[') +
                                          std::string(5000, ']') + "\n");
       },
       ":", false},
      {"a complex key",
       [] { return scenario("ckey.yaml", std::string(kGood) + "? [a, b]\n: 1\n"); }, "(top level)",
       false},
      {"a list at the top", [] { return scenario("list.yaml", "- 1\n- 2\n"); }, "(top level)",
       false},
      {"a duplicate key", [] { return scenario("dup.yaml", std::string(kGood) + "duration: 1\n"); },
       "duration", false},
      {"a duplicate nested key",
       [] {
         return scenario("dup2.yaml", std::string(kGood) + "log: {decimate: 1, decimate: 2}\n");
       },
       "log.decimate", false},
      {"binary garbage",
       [] { return scenario("garbage.yaml", std::string("\x01\x02\xff\xfe: \x7f\n", 8)); }, ":",
       false},
      // --- numbers: decimal, plain scalars only
      {"duration quoted",
       [] { return scenario("n1.yaml", "pc_side: joint_level\nduration: \"0.05\"\n"); }, "duration",
       false},
      {"duration single-quoted",
       [] { return scenario("n2.yaml", "pc_side: joint_level\nduration: '0.05'\n"); }, "duration",
       false},
      {"duration a hex float",
       [] { return scenario("n3.yaml", "pc_side: joint_level\nduration: 0x1p-4\n"); }, "duration",
       false},
      {"duration a hex integer",
       [] { return scenario("n4.yaml", "pc_side: joint_level\nduration: 0x1\n"); }, "duration",
       false},
      {"duration inf", [] { return scenario("n5.yaml", "pc_side: joint_level\nduration: inf\n"); },
       "duration", false},
      {"duration nan", [] { return scenario("n6.yaml", "pc_side: joint_level\nduration: nan\n"); },
       "duration", false},
      {"duration !!str",
       [] { return scenario("n7.yaml", "pc_side: joint_level\nduration: !!str 0.05\n"); },
       "duration", false},
      {"duration a block scalar",
       [] { return scenario("n8.yaml", "pc_side: joint_level\nduration: |\n  0.05\n"); },
       "duration", false},
      {"duration with a leading space inside quotes",
       [] { return scenario("n9.yaml", "pc_side: joint_level\nduration: \" 0.05\"\n"); },
       "duration", false},
      {"seed -1 in the file",
       [] { return scenario("seed1.yaml", std::string(kGood) + "seed: -1\n"); }, "seed", false},
      {"seed 2^64 in the file",
       [] { return scenario("seed2.yaml", std::string(kGood) + "seed: 18446744073709551616\n"); },
       "seed", false},
      {"seed quoted in the file",
       [] { return scenario("seed3.yaml", std::string(kGood) + "seed: \"5\"\n"); }, "seed", false},
      {"decimate quoted",
       [] { return scenario("dec.yaml", std::string(kGood) + "log: {decimate: \"2\"}\n"); },
       "log.decimate", false},
      // --- the command line
      {"--seed -1", [] { return good() + " --seed -1"; }, "--seed", true},
      {"--seed 2^64", [] { return good() + " --seed 18446744073709551616"; }, "--seed", true},
      {"--seed abc", [] { return good() + " --seed abc"; }, "--seed", true},
      {"--seed 0x10", [] { return good() + " --seed 0x10"; }, "--seed", true},
      {"--seed 1.5", [] { return good() + " --seed 1.5"; }, "--seed", true},
      {"--seed +3", [] { return good() + " --seed +3"; }, "--seed", true},
      {"--set without =", [] { return good() + " --set duration"; }, "--set", true},
      {"--set without a key", [] { return good() + " --set =5"; }, "--set", true},
      {"--set of an unknown key", [] { return good() + " --set nope=1"; }, "--set nope=1", true},
      {"--set of an unknown nested key", [] { return good() + " --set controller.nope=1"; },
       "--set controller.nope=1", true},
      {"--set of an unknown deep key",
       [] { return good() + " --set controller.monitoring.nope=1"; },
       "--set controller.monitoring.nope=1", true},
      {"--set duration quoted", [] { return good() + " --set 'duration=\"0.05\"'"; }, "--set",
       true},
      {"--set duration a hex float", [] { return good() + " --set duration=0x1p-4"; }, "--set",
       true},
      {"--set unterminated quote", [] { return good() + " --set 'duration=\"0.05'"; }, "--set",
       true},
      {"--set a second document", [] { return good() + " --set 'duration=1\n---\n2'"; }, "--set",
       true},
      {"--set alias bomb", [] { return good() + " --set 'description=" + laughs(true) + "'"; },
       "--set", true},
      {"--decimate 0", [] { return good() + " --decimate 0"; }, "--decimate", true},
      {"--decimate abc", [] { return good() + " --decimate abc"; }, "--decimate", true},
      {"--fps 0", [] { return good() + " --fps 0"; }, "--fps", true},
      {"--fps 1e9", [] { return good() + " --fps 1e9"; }, "--fps", true},
      {"an unknown option", [] { return good() + " --bogus"; }, "--bogus", true},
      {"--out without a value", [] { return writeFile("good.yaml", kGood) + " --out"; }, "--out",
       true},
      {"--out under a file",
       [] {
         return writeFile("good.yaml", kGood) + " --quiet --out " + writeFile("plain.txt", "x") +
                "/sub";
       },
       "--out", true},
      {"--size 0x0", [] { return good() + " --size 0x0"; }, "--size", true},
      {"--hal tcp://x", [] { return good() + " --hal tcp://x"; }, "--hal", true},
      // --- the 40 N safety limit and the caps below it
      {"contact_force_limit 1e9 by --set",
       [] { return good() + " --set controller.monitoring.contact_force_limit=1e9"; },
       "contact_force_limit", true},
      {"contact_force_limit 40.5 by --set",
       [] { return good() + " --set controller.monitoring.contact_force_limit=40.5"; },
       "contact_force_limit", true},
      {"contact_force_limit 100 in the scenario",
       [] {
         return scenario("cfl.yaml", std::string(kGood) +
                                         "controller: {monitoring: {contact_force_limit: 100}}\n");
       },
       "contact_force_limit", false},
      {"force_cap at the limit", [] { return good() + " --set controller.force_cap.force_cap=40"; },
       "force_cap", true},
      {"force_cap above a lowered limit",
       [] { return good() + " --set controller.monitoring.contact_force_limit=20"; }, "force_cap",
       false},
      {"contact_force_limit 100 in models/controller.yaml",
       [] {
         return "--root " +
                rootWith("cfl", "controller.yaml", "contact_force_limit: 40.0",
                         "contact_force_limit: 100") +
                " run " + writeFile("good.yaml", kGood) + out();
       },
       "contact_force_limit", false},
      // --- the model files
      {"URDF mass nan",
       [] {
         return "--root " +
                rootWith("mnan", "remedi_arm.urdf", "mass value=\"3.0\"", "mass value=\"nan\"") +
                " run " + writeFile("good.yaml", kGood) + out();
       },
       "mass", false},
      {"URDF mass abc",
       [] {
         return "--root " +
                rootWith("mabc", "remedi_arm.urdf", "mass value=\"3.0\"", "mass value=\"abc\"") +
                " run " + writeFile("good.yaml", kGood) + out();
       },
       "mass", false},
      {"URDF mass -25",
       [] {
         return "--root " +
                rootWith("mneg", "remedi_arm.urdf", "mass value=\"3.0\"", "mass value=\"-25\"") +
                " run " + writeFile("good.yaml", kGood) + out();
       },
       "mass", false},
      {"URDF mass 0",
       [] {
         return "--root " +
                rootWith("mzero", "remedi_arm.urdf", "mass value=\"3.0\"", "mass value=\"0\"") +
                " run " + writeFile("good.yaml", kGood) + out();
       },
       "mass", false},
      {"URDF ixx -1",
       [] {
         return "--root " + rootWith("ixx", "remedi_arm.urdf", "ixx=\"0.01916875\"", "ixx=\"-1\"") +
                " run " + writeFile("good.yaml", kGood) + out();
       },
       "inertia", false},
      {"URDF inertia breaking the triangle inequality",
       [] {
         return "--root " + rootWith("tri", "remedi_arm.urdf", "izz=\"0.0045375\"", "izz=\"1.0\"") +
                " run " + writeFile("good.yaml", kGood) + out();
       },
       "inertia", false},
      {"URDF ixy nan",
       [] {
         return "--root " + rootWith("ixy", "remedi_arm.urdf", "ixy=\"0\"", "ixy=\"nan\"") +
                " run " + writeFile("good.yaml", kGood) + out();
       },
       "inertia", false},
      {"q_init 500 deg",
       [] {
         return "--root " + rootWith("qinit", "arm_params.yaml", "[-16.0,", "[500.0,") + " run " +
                writeFile("good.yaml", kGood) + out();
       },
       "q_init_deg[0]", false},
      {"q_park 500 deg",
       [] {
         return "--root " + rootWith("qpark", "arm_params.yaml", "[-90.0,", "[500.0,") + " run " +
                writeFile("good.yaml", kGood) + out();
       },
       "q_park_deg[0]", false},
      {"q_init a hex float",
       [] {
         return "--root " + rootWith("qhex", "arm_params.yaml", "[-16.0,", "[0x1p-3,") + " run " +
                writeFile("good.yaml", kGood) + out();
       },
       "q_init_deg[0]", false},
      {"MJCF timestep 0.002",
       [] {
         return "--root " +
                rootWith("dt", "remedi_scene.xml", "timestep=\"0.001\"", "timestep=\"0.002\"") +
                " run " + writeFile("good.yaml", kGood) + out();
       },
       "timestep", false},
      {"duplicate key in models/controller.yaml",
       [] {
         return "--root " +
                rootWith("dupc", "controller.yaml", "  contact_force_limit: 40.0",
                         "  contact_force_limit: 40.0\n  contact_force_limit: 100") +
                " run " + writeFile("good.yaml", kGood) + out();
       },
       "contact_force_limit", false},
      {"duplicate key in models/firmware.yaml",
       [] {
         return "--root " +
                rootWith("dupf", "firmware.yaml", "velocity_filter_hz: 150",
                         "velocity_filter_hz: 150\nvelocity_filter_hz: 20") +
                " run " + writeFile("good.yaml", kGood) + out();
       },
       "velocity_filter_hz", false},
      {"velocity_filter_hz 1e9 in models/firmware.yaml",
       [] {
         return "--root " +
                rootWith("vf", "firmware.yaml", "velocity_filter_hz: 150",
                         "velocity_filter_hz: 1e9") +
                " run " + writeFile("good.yaml", kGood) + out();
       },
       "velocity_filter_hz", false},
      {"velocity_filter_hz 1e9 by --set",
       [] { return good() + " --set firmware.velocity_filter_hz=1e9"; }, "velocity_filter_hz",
       true},
      {"a second document in models/plant.yaml",
       [] {
         return "--root " + rootWith("doc", "plant.yaml", "", "\n---\nencoder_lines: 1000\n") +
                " run " + writeFile("good.yaml", kGood) + out();
       },
       "(document)", false},
      {"a quoted number in models/firmware.yaml",
       [] {
         return "--root " +
                rootWith("quo", "firmware.yaml", "velocity_filter_hz: 150",
                         "velocity_filter_hz: \"150\"") +
                " run " + writeFile("good.yaml", kGood) + out();
       },
       "velocity_filter_hz", false},
  };
  return t;
}

}  // namespace

TEST_CASE("the good scenario the table breaks runs", "[cli][bad_inputs]") {
  const auto r = runRemedi("run " + good());
  INFO(r.err);
  CHECK(r.status == 0);
  // The limit may be lowered (the force cap staying below it), and 40 N itself is allowed.
  const auto lowered = runRemedi("run " + good() +
                                 " --set controller.monitoring.contact_force_limit=30"
                                 " --set controller.force_cap.force_cap=25");
  INFO(lowered.err);
  CHECK(lowered.status == 0);
  CHECK(runRemedi("run " + good() + " --set controller.monitoring.contact_force_limit=40").status ==
        0);
  CHECK(runRemedi("run " + good() + " --seed 18446744073709551615").status == 0);
}

TEST_CASE("every bad input exits 2 with FILE:LINE: KEY or --option, expected, got",
          "[cli][bad_inputs]") {
  int rejected_well = 0, total = 0;
  // REMEDI_BAD_INPUTS_REPORT=FILE: one tab-separated row per input (for the issue's table).
  const char* report_path = std::getenv("REMEDI_BAD_INPUTS_REPORT");
  std::ofstream report;
  if (report_path) report.open(report_path);
  for (const BadInput& b : table()) {
    ++total;
    const std::string args = b.args();
    const auto r = runRemedi(args.rfind("--root", 0) == 0 ? args : "run " + args);
    INFO(b.what << "\n  remedi run " << args.substr(0, 300) << "\n  exit " << r.status
                << "\n  stderr: " << r.err.substr(0, 600));
    const bool form = std::regex_match(r.err, b.option_form ? kOptionForm : kFileForm);
    const bool named = r.err.find(b.must_contain) != std::string::npos;
    CHECK(r.status == 2);
    CHECK(form);
    CHECK(named);
    if (r.status == 2 && form && named) ++rejected_well;
    if (report_path) {
      report << b.what << '\t' << r.status << '\t' << (form ? "form" : "no-form") << '\t'
             << (named ? "named" : "unnamed") << '\t' << r.err.substr(0, r.err.find('\n')) << '\n';
    }
  }
  WARN(rejected_well << " of " << total << " bad inputs rejected with the full format");
}
