// Parameter overrides: the scenario's plant/firmware/patient sections and --set options,
// merged onto the default trees of models/*.yaml before the typed loaders read them.
#include <cctype>
#include <filesystem>

#include "remedi/scenarios/controller_params_yaml.hpp"
#include "remedi/scenarios/params_yaml.hpp"
#include "remedi/scenarios/scenario_parse.hpp"
#include "remedi/scenarios/yaml_util.hpp"

namespace remedi::scenarios::detail {
namespace {

// One row per parameter section, with its file in models/ and its loader in
// resolveParameters().
struct SectionDef {
  const char* name;
  const char* file;     // in models/; nullptr while the section has no parameters yet
  const char* meaning;  // the docs' top-level table
};
constexpr SectionDef kSections[] = {
    {"plant", "plant.yaml", "overrides of `models/plant.yaml`"},
    {"firmware", "firmware.yaml", "overrides of `models/firmware.yaml`"},
    {"patient", "patient.yaml", "overrides of `models/patient.yaml` (tissue law, breathing)"},
    {"controller", "controller.yaml",
     "overrides of `models/controller.yaml` (admittance, IK, 40 N cap, F/T, monitoring, hand "
     "lead, trajectories)"},
};

// A node with the same content and no marks (so messages name the --set, not a line).
YAML::Node withoutMarks(const YAML::Node& n) {
  if (n.IsScalar()) {
    YAML::Node out(n.Scalar());
    out.SetTag(n.Tag());  // a quoted value stays a string
    return out;
  }
  if (n.IsSequence()) {
    YAML::Node out(YAML::NodeType::Sequence);
    for (const auto& e : n) out.push_back(withoutMarks(e));
    return out;
  }
  if (n.IsMap()) {
    YAML::Node out(YAML::NodeType::Map);
    for (const auto& kv : n) out[kv.first.Scalar()] = withoutMarks(kv.second);
    return out;
  }
  return YAML::Node(YAML::NodeType::Null);
}

std::string keysOf(const YAML::Node& map) {
  std::string out;
  for (const auto& kv : map) out += (out.empty() ? "" : ", ") + kv.first.Scalar();
  return out;
}

// Merges `over` into `target` (a node of the default tree). Keys must exist in the default;
// a mapping merges key by key; a list or a value replaces (the typed loader checks it); a
// mapping of positions {3: x} replaces list elements (1-based: joint numbers).
// An override that merge() put into a default tree: its path below the section (list
// positions dropped: "gear_ratio", "ft.bias") and its node, to name it in loader errors.
struct Override {
  std::string path;
  YAML::Node node;
};

// "plant.ft.bias" -> "ft.bias" below section "plant"
std::string belowSection(const std::string& path) {
  const auto dot = path.find('.');
  return dot == std::string::npos ? "" : path.substr(dot + 1);
}

void merge(const Source& src, YAML::Node target, const YAML::Node& over, const std::string& path,
           const std::string& file, std::vector<Override>& overrides) {
  if (over.IsNull()) return;  // "plant:" with nothing under it
  if (!over.IsMap()) {
    src.fail(over, path, "a mapping of parameters (keys of " + file + ")", describe(over));
  }
  const YAML::Node& defaults = target;
  for (const auto& kv : over) {
    const std::string key = kv.first.Scalar();
    const std::string key_path = joinKey(path, key);
    const YAML::Node d = defaults[key];
    if (!d.IsDefined()) {
      const std::string known = keysOf(target);
      src.fail(kv.first, key_path,
               known.empty() ? "no keys: there are no " + path + " parameters yet"
                             : "one of the keys of " + file + " under " + path + ": " + known,
               "unknown key");
    }
    if (d.IsMap()) {
      merge(src, target[key], kv.second, key_path, file, overrides);
    } else if (kv.second.IsMap()) {
      if (!d.IsSequence()) {
        src.fail(kv.second, key_path, "a value or a list", "a mapping");
      }
      YAML::Node list = target[key];
      for (const auto& pos : kv.second) {
        const std::string pkey = key_path + "." + pos.first.Scalar();
        const std::string expected =
            "list positions 1.." + std::to_string(d.size()) + " (joint numbers) as keys";
        std::size_t i = 0;
        try {
          i = std::stoul(pos.first.Scalar());
        } catch (const std::exception&) {
          src.fail(pos.first, pkey, expected, "'" + pos.first.Scalar() + "'");
        }
        if (i < 1 || i > d.size() || std::to_string(i) != pos.first.Scalar()) {
          src.fail(pos.first, pkey, expected, "'" + pos.first.Scalar() + "'");
        }
        if (!pos.second.IsScalar()) src.fail(pos.second, pkey, "a value", describe(pos.second));
        list[i - 1] = pos.second;
        overrides.push_back({belowSection(key_path), pos.second});
      }
    } else {
      target[key] = kv.second;
      overrides.push_back({belowSection(key_path), kv.second});
    }
  }
}

}  // namespace

std::vector<KeyDoc> parameterSectionKeys() {
  std::vector<KeyDoc> out;
  for (const SectionDef& def : kSections) {
    out.push_back({def.name, nullptr, "mapping", "`{}`", def.meaning});
  }
  return out;
}

void applySet(YAML::Node& doc, const std::string& assignment, Source& src,
              const std::string& origin_in) {
  std::string origin = origin_in.empty() ? "--set " + assignment : origin_in;
  for (std::size_t i = 0; (i = origin.find('\n', i)) != std::string::npos;) {
    origin.replace(i, 1, "\\n");  // one line per message
  }
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError(origin +
                     ": expected KEY=VALUE (e.g. duration=2 or plant.encoder_lines=1000), "
                     "got " +
                     (eq == 0 ? "no key" : "no '='"));
  }
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  std::vector<std::string> parts;
  for (std::size_t start = 0;;) {
    const auto dot = key.find('.', start);
    parts.push_back(key.substr(start, dot - start));
    if (parts.back().empty()) {
      throw InputError(origin + ": expected a key path like a.b.c, got '" + key + "'");
    }
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  YAML::Node value;
  if (text.empty()) {
    value = YAML::Node(std::string());
  } else {
    // Checked like a file (syntax, one document, the alias budget) before it is copied.
    value = withoutMarks(loadYamlValue(text, origin));
  }
  YAML::Node cur;
  cur.reset(doc);
  std::string so_far;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    so_far = joinKey(so_far, parts[i]);
    const YAML::Node& ccur = cur;
    YAML::Node next = ccur[parts[i]];
    if (!next.IsDefined() || next.IsNull()) {
      cur[parts[i]] = YAML::Node(YAML::NodeType::Map);
    } else if (!next.IsMap()) {
      src.fail(next, so_far, "a mapping to set '" + parts[i + 1] + "' in (" + origin + ")",
               describe(next));
    }
    YAML::Node child = cur[parts[i]];
    cur.reset(child);
  }
  cur[parts.back()] = value;
  for (const auto& kv : cur) {
    if (kv.first.Scalar() == parts.back()) {
      src.addOrigin(kv.first, origin);
      src.addOrigin(kv.second, origin);
    }
  }
}

namespace {

// The typed loaders name the source they are given. They read the merged tree under a
// placeholder name; an error is then pinned on the override it is about (the scenario's
// line or the --set option), or else on models/<section>.yaml, where the other nodes are from.
constexpr const char* kMerged = "@merged@";

InputError locate(const InputError& e, const Source& src, const std::string& section,
                  const std::string& default_file, const std::vector<Override>& overrides) {
  const std::string msg = e.what();
  if (msg.rfind(kMerged, 0) != 0) return e;
  std::size_t p = std::string(kMerged).size();
  if (p < msg.size() && msg[p] == ':' && p + 1 < msg.size() && std::isdigit(msg[p + 1])) {
    p = msg.find(':', p + 1);
  }
  const std::size_t key_start = p + 2;  // after ": "
  const std::size_t key_end = msg.find(": ", key_start);
  if (key_end == std::string::npos)
    return InputError(default_file + msg.substr(std::string(kMerged).size()));
  const std::string key = msg.substr(key_start, key_end - key_start);
  const std::string base = key.substr(0, key.find('['));
  for (const Override& o : overrides) {
    if (o.path == base) {
      return InputError(src.where(o.node, section + "." + key) + msg.substr(key_end));
    }
  }
  return InputError(default_file + msg.substr(std::string(kMerged).size()));
}

}  // namespace

void resolveParameters(const Source& src, const MapReader& top, Scenario& sc) {
  std::vector<std::vector<Override>> overrides;
  // The defaults alone first, so that an error in models/ is reported as such: each file's
  // tree is read by its loader before the scenario's overrides are merged into it (one parse
  // per file; yaml-cpp's parse is most of a short run's start-up).
  sim::PlantParams plant_defaults;
  FirmwareParams firmware_defaults;
  ArmParams arm;
  arm.q_init = sc.q_init;
  arm.q_park = sc.q_park;
  auto checkDefaults = [&](const std::string& section, const YAML::Node& tree,
                           const std::string& file) {
    if (section == "plant") plant_defaults = loadPlantParams(tree, file);
    if (section == "firmware")
      firmware_defaults = loadFirmwareParams(tree, file, *sc.model, plant_defaults);
    if (section == "patient") loadPatientParams(tree, file);
    if (section == "controller") loadControllerParams(tree, file, arm, firmware_defaults);
  };
  for (const SectionDef& def : kSections) {
    ParameterSection s;
    s.name = def.name;
    if (def.file) {
      s.default_file = sc.root + "/models/" + def.file;
      s.tree = loadYamlFile(s.default_file);
      if (!s.tree.IsMap()) {
        fail(s.default_file, s.tree, "(top level)", "a mapping of parameters", describe(s.tree));
      }
      checkDefaults(def.name, s.tree, s.default_file);
    } else {
      s.tree = YAML::Node(YAML::NodeType::Map);
    }
    overrides.emplace_back();
    if (top.has(def.name)) {
      merge(src, s.tree, top.get(def.name), def.name,
            def.file ? "models/" + std::string(def.file) : std::string("(none yet)"),
            overrides.back());
    }
    sc.parameters.push_back(s);
  }
  const std::string& plant_file = sc.parameters[0].default_file;
  const std::string& firmware_file = sc.parameters[1].default_file;
  const std::string& patient_file = sc.parameters[2].default_file;
  const std::string& controller_file = sc.parameters[3].default_file;
  try {
    sc.plant = loadPlantParams(sc.parameters[0].tree, kMerged);
  } catch (const InputError& e) {
    throw locate(e, src, "plant", plant_file, overrides[0]);
  }
  try {
    sc.firmware = loadFirmwareParams(sc.parameters[1].tree, kMerged, *sc.model, sc.plant);
  } catch (const InputError& e) {
    throw locate(e, src, "firmware", firmware_file, overrides[1]);
  }
  try {
    sc.patient = loadPatientParams(sc.parameters[2].tree, kMerged);
  } catch (const InputError& e) {
    throw locate(e, src, "patient", patient_file, overrides[2]);
  }
  try {
    sc.controller = loadControllerParams(sc.parameters[3].tree, kMerged, arm, sc.firmware);
  } catch (const InputError& e) {
    throw locate(e, src, "controller", controller_file, overrides[3]);
  }
  // The ranges above are the controller's own; constructing it once proves it (set-up only).
  try {
    const ArmController probe(*sc.model, sc.controller);
  } catch (const std::invalid_argument& e) {
    throw InputError(controller_file + " (merged with the scenario's controller:): " + e.what());
  }
}

}  // namespace remedi::scenarios::detail
