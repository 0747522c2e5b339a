#include "remedi/scenarios/anatomy_yaml.hpp"

#include <numbers>

#include "remedi/scenarios/imaging_columns.hpp"
#include "remedi/scenarios/param_fields.hpp"
#include "remedi/scenarios/yaml_util.hpp"

namespace remedi::scenarios {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

template <class A>
void tissueFields(A& a, sim::AcousticTissue& t) {
  a.number("echogenicity", t.echogenicity, {.min = 0.0, .max = 10.0});
  a.number("scatterer_density", t.scatterer_density, {.min = 0.0});
  a.number("attenuation", t.attenuation, {.min = 0.0, .max = 50.0});
  a.number("impedance", t.impedance, {.min = 0.1, .max = 20.0});
  a.boolean("reflector", t.reflector);
  a.boolean("anechoic", t.anechoic);
}

std::string text(const std::string& source, const YAML::Node& n, const std::string& key) {
  if (!n.IsDefined() || !n.IsScalar() || n.Scalar().empty()) {
    fail(source, n, key, "a name", n.IsDefined() ? describe(n) : "nothing (the key is missing)");
  }
  return n.Scalar();
}

Vector3d vec3(const std::string& source, const YAML::Node& n, const std::string& key,
              double scale) {
  const auto v = readNumbers(source, n, key, 3);
  return Vector3d(v[0], v[1], v[2]) * scale;
}

std::string names(const std::vector<sim::AcousticTissue>& ts) {
  std::string s;
  for (const auto& t : ts) s += (s.empty() ? "" : ", ") + t.name;
  return s;
}

int tissueIndex(const sim::AnatomyParams& a, const std::string& name) {
  for (std::size_t i = 0; i < a.tissues.size(); ++i) {
    if (a.tissues[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

// One organ: its keys depend on its shape, which is read first.
struct OrganFile {
  sim::OrganShape& o;
  const sim::AnatomyParams& anatomy;
  std::string shape;
  template <class A>
  void serialize(A& a) {
    a.custom("name",
             [&](const YAML::Node& n, const std::string& k) { o.name = text(src(a), n, k); });
    a.custom("view", [&](const YAML::Node& n, const std::string& k) {
      o.view = text(src(a), n, k);
      if (usViewIndex(o.view) < 0) {
        std::string known;
        for (const char* v : kUsViews) known += (known.empty() ? "" : ", ") + std::string(v);
        fail(src(a), n, k, "one of " + known + " (the us_view_ log columns)", o.view);
      }
    });
    a.custom("tissue", [&](const YAML::Node& n, const std::string& k) {
      const std::string t = text(src(a), n, k);
      o.tissue = tissueIndex(anatomy, t);
      if (o.tissue < 0) fail(src(a), n, k, "one of the tissues: " + names(anatomy.tissues), t);
    });
    a.custom("shape", [&](const YAML::Node& n, const std::string& k) {
      if (shape == "ellipsoid")
        o.kind = sim::OrganShapeKind::kEllipsoid;
      else if (shape == "box")
        o.kind = sim::OrganShapeKind::kBox;
      else if (shape == "capsule")
        o.kind = sim::OrganShapeKind::kCapsule;
      else
        fail(src(a), n, k, "ellipsoid, box or capsule", describe(n));
    });
    auto v3 = [&](const char* key, Vector3d& out, double scale) {
      a.custom(key, [&out, &a, scale](const YAML::Node& n, const std::string& k) {
        out = vec3(src(a), n, k, scale);
      });
    };
    if (shape == "capsule") {
      v3("from_mm", o.center_T, 1e-3);
      v3("to_mm", o.to_T, 1e-3);
      double r = 0.0;
      a.number("radius_mm", r, {.positive = true});
      o.size = Vector3d(r * 1e-3, 0.0, 0.0);
    } else {
      v3("center_mm", o.center_T, 1e-3);
      v3(shape == "box" ? "half_sizes_mm" : "semi_axes_mm", o.size, 1e-3);
      v3("euler_deg", o.euler, kDeg);
      a.check([&](const auto& r) {
        if (!(o.size.minCoeff() > 0.0)) {
          r.fail(shape == "box" ? "half_sizes_mm" : "semi_axes_mm", "three positive numbers");
        }
      });
    }
    v3("breathing_shift_mm", o.breathing_shift_T, 1e-3);
  }
  template <class A>
  static std::string src(A& a) {
    if constexpr (requires { a.source(); }) {
      return a.source();
    } else {
      return "";
    }
  }
};

}  // namespace

sim::AnatomyParams readAnatomy(const YAML::Node& node, const std::string& source,
                               const std::string& key) {
  sim::AnatomyParams out;
  ParamReader top(node, source, key + ".", KeyCheck::kUnknownKeys);
  top.checkKeys({"background", "tissues", "organs"});
  const YAML::Node tissues = node["tissues"];
  if (!tissues.IsMap() || tissues.size() == 0) {
    fail(source, tissues, key + ".tissues", "a mapping of tissue names to their properties",
         tissues.IsDefined() ? describe(tissues) : "nothing (the key is missing)");
  }
  for (const auto& kv : tissues) {
    sim::AcousticTissue t;
    t.name = kv.first.Scalar();
    ParamKeys keys;
    tissueFields(keys, t);
    ParamReader r(kv.second, source, key + ".tissues." + t.name + ".", KeyCheck::kUnknownKeys);
    r.checkKeys(keys.keys);
    tissueFields(r, t);
    out.tissues.push_back(t);
  }
  const std::string bg = text(source, node["background"], key + ".background");
  out.background = tissueIndex(out, bg);
  if (out.background < 0) {
    fail(source, node["background"], key + ".background",
         "one of the tissues: " + names(out.tissues), bg);
  }
  const YAML::Node organs = node["organs"];
  if (!organs.IsSequence()) {
    fail(source, organs, key + ".organs", "a list of shapes",
         organs.IsDefined() ? describe(organs) : "nothing (the key is missing)");
  }
  for (std::size_t i = 0; i < organs.size(); ++i) {
    const YAML::Node n = organs[i];
    const std::string prefix = key + ".organs[" + std::to_string(i) + "]";
    if (!n.IsMap())
      fail(source, n, prefix, "a mapping (name, view, tissue, shape, ...)", describe(n));
    sim::OrganShape o;
    OrganFile f{o, out, n["shape"].IsScalar() ? n["shape"].Scalar() : std::string()};
    ParamKeys keys;
    f.serialize(keys);
    ParamReader r(n, source, prefix + ".", KeyCheck::kUnknownKeys);
    r.checkKeys(keys.keys);
    f.serialize(r);
    out.organs.push_back(o);
  }
  return out;
}

}  // namespace remedi::scenarios
