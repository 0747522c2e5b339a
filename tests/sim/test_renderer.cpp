#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "remedi/sim/plant.hpp"
#include "remedi/sim/renderer.hpp"
#include "remedi/sim/tissue.hpp"
#include "support/mujoco_fixture.hpp"

using namespace remedi;
using Catch::Matchers::Contains;

namespace {
double meanAbsDifference(const std::vector<unsigned char>& a, const std::vector<unsigned char>& b) {
  double sum = 0.0;
  for (size_t i = 0; i < a.size(); ++i) sum += std::abs(int(a[i]) - int(b[i]));
  return sum / double(a.size());
}
}  // namespace

TEST_CASE_METHOD(test::MujocoTest, "Offscreen rendering draws the scene from each camera") {
  sim::Plant plant(test::projectPath("models/remedi_scene.xml"));
  plant.reset((Vector7d() << -0.28, 0.33, 0.19, -0.91, 0.07, -1.0, -1.7).finished());
  sim::Renderer renderer(plant.model(), 320, 180);
  renderer.setCamera("overview");
  renderer.render(plant.model(), plant.data());
  const auto overview = renderer.rgb();
  REQUIRE(overview.size() == 320u * 180u * 3u);
  // Not a blank frame: many distinct grey levels.
  std::vector<bool> seen(256, false);
  for (unsigned char c : overview) seen[c] = true;
  CHECK(std::count(seen.begin(), seen.end(), true) > 64);
  renderer.setCamera("probe_closeup");
  renderer.render(plant.model(), plant.data());
  CHECK(meanAbsDifference(overview, renderer.rgb()) > 10.0);

  const auto png = std::filesystem::temp_directory_path() / "remedi_test_frame.png";
  sim::writePng(png.string(), renderer.rgb(), 320, 180);
  std::ifstream in(png, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  CHECK(std::string(magic + 1, 3) == "PNG");
  std::filesystem::remove(png);
}

TEST_CASE_METHOD(test::MujocoTest, "Renderer errors say what was expected") {
  sim::Plant plant(test::projectPath("models/remedi_scene.xml"));
  CHECK_THROWS_WITH(sim::Renderer(plant.model(), 4000, 3000), Contains("offscreen buffer"));
  sim::Renderer renderer(plant.model(), 64, 48);
  CHECK_THROWS_WITH(renderer.setCamera("nope"), Contains("camera 'nope'") && Contains("overview"));
}

namespace {
// The probe resting on the abdomen, a few mm into the skin.
const Vector7d kContactPose =
    (Vector7d() << -0.3105, 0.2404, 0.2330, -0.8885, 0.0542, -0.9401, -1.7613).finished();
const Vector7d kRaisedPose = (Vector7d() << -0.28, 0.33, 0.19, -0.91, 0.07, -1.0, -1.7).finished();

// Mean absolute difference over the pixel rectangle [x0, x1) x [y0, y1) (y from the top).
double regionDifference(const std::vector<unsigned char>& a, const std::vector<unsigned char>& b,
                        int width, int x0, int y0, int x1, int y1) {
  double sum = 0.0;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      for (int c = 0; c < 3; ++c) {
        const size_t i = (size_t(y) * width + x) * 3 + c;
        sum += std::abs(int(a[i]) - int(b[i]));
      }
    }
  }
  return sum / double((x1 - x0) * (y1 - y0) * 3);
}

sim::OverlayInfo sampleOverlay() {
  sim::OverlayInfo info;
  info.t = 12.345;
  info.state = "RemoteExamination";
  info.contact_force = 12.0;
  info.f_S0_contact = Vector3d(0.5, -0.3, 12.0);
  info.pedal = true;
  info.coupled = true;
  info.orientation_method = "mixed";
  return info;
}
}  // namespace

TEST_CASE_METHOD(test::MujocoTest, "Rendering never changes the simulation") {
  // Two plants stepped the same way, one rendered (with overlay, tracking camera) every 33rd
  // step: the states must agree bit for bit.
  sim::Plant plain(test::projectPath("models/remedi_scene.xml"));
  sim::Plant rendered(test::projectPath("models/remedi_scene.xml"));
  sim::TissueContact tissue_plain(plain, sim::PatientParams{});
  sim::TissueContact tissue_rendered(rendered, sim::PatientParams{});
  // GL quality options change nothing on the MuJoCo side (mjv_updateScene, the tip site):
  // the fast ones keep the test short.
  sim::Renderer renderer(rendered.model(), 160, 120, {.multisamples = 0, .shadows = false});
  renderer.setCamera("probe_track");
  const sim::OverlayInfo info = sampleOverlay();
  for (sim::Plant* p : {&plain, &rendered}) p->reset(kContactPose);
  for (int i = 0; i < 600; ++i) {
    for (sim::Plant* p : {&plain, &rendered}) {
      // Sagging under gravity with a wobble: the probe presses into the skin and slides.
      Vector7d tau = 0.9 * p->gravityTorque(p->q());
      tau[0] += 3.0 * std::sin(0.01 * i);
      p->setJointTorque(tau);
      p->step();
    }
    if (i % 33 == 0) renderer.render(rendered.model(), rendered.data(), &info);
  }
  const mjModel* m = plain.model();
  CHECK(tissue_rendered.truth().in_contact);
  CHECK(std::memcmp(plain.data()->qpos, rendered.data()->qpos, sizeof(mjtNum) * m->nq) == 0);
  CHECK(std::memcmp(plain.data()->qvel, rendered.data()->qvel, sizeof(mjtNum) * m->nv) == 0);
  CHECK(std::memcmp(plain.data()->qacc, rendered.data()->qacc, sizeof(mjtNum) * m->nv) == 0);
  CHECK(plain.time() == rendered.time());
  CHECK(plain.warningCount() == rendered.warningCount());
  CHECK((plain.q() - kContactPose).norm() > 1e-3);  // it did move
}

TEST_CASE_METHOD(test::MujocoTest, "Overlays draw text, a force bar and a force arrow") {
  sim::Plant plant(test::projectPath("models/remedi_scene.xml"));
  plant.reset(kContactPose);
  constexpr int w = 640, h = 480;
  sim::Renderer renderer(plant.model(), w, h);
  renderer.setCamera("overview");
  renderer.render(plant.model(), plant.data());
  const auto bare = renderer.rgb();
  const int bare_geoms = renderer.scene().ngeom;

  sim::OverlayInfo info = sampleOverlay();
  renderer.render(plant.model(), plant.data(), &info);
  const auto with = renderer.rgb();
  CHECK(renderer.scene().ngeom == bare_geoms + 1);                            // the arrow
  CHECK(regionDifference(bare, with, w, 0, 0, w / 3, h / 5) > 5.0);           // status text
  CHECK(regionDifference(bare, with, w, 0, h - h / 8, w / 3, h) > 20.0);      // force bar
  CHECK(regionDifference(bare, with, w, w - w / 4, 0, w, h / 8) == 0.0);      // no fault
  CHECK(regionDifference(bare, with, w, w - w / 4, h - h / 4, w, h) == 0.0);  // scene only

  info.fault = "contact force above the limit";
  info.contact_force = 45.0;
  renderer.render(plant.model(), plant.data(), &info);
  const auto fault = renderer.rgb();
  CHECK(regionDifference(bare, fault, w, w - w / 4, 0, w, h / 8) > 20.0);  // red banner
  CHECK(regionDifference(with, fault, w, 0, h - h / 8, w / 3, h) > 2.0);   // longer, red bar

  info.f_S0_contact.setZero();
  renderer.render(plant.model(), plant.data(), &info);
  CHECK(renderer.scene().ngeom == bare_geoms);  // no force, no arrow

  // Colours: green well below the limit, red at it, yellow between.
  const auto green = sim::forceColour(5.0, 40.0), yellow = sim::forceColour(30.0, 40.0),
             red = sim::forceColour(40.0, 40.0);
  CHECK(green[1] > 2 * green[0]);
  CHECK(red[0] > 4 * red[1]);
  CHECK((yellow[0] > 0.9f && yellow[1] > 0.7f));
  CHECK(sim::forceColour(100.0, 40.0) == red);
}

TEST_CASE_METHOD(test::MujocoTest, "The probe_track camera keeps the probe tip in the centre") {
  sim::Plant plant(test::projectPath("models/remedi_scene.xml"));
  constexpr int w = 320, h = 240;
  sim::Renderer renderer(plant.model(), w, h);
  const auto names = renderer.cameraNames();
  CHECK(std::find(names.begin(), names.end(), "probe_track") != names.end());
  CHECK(std::find(names.begin(), names.end(), "overview") != names.end());
  CHECK_THROWS_WITH(renderer.setCamera("nope"), Contains("overview") && Contains("probe_track"));
  renderer.setCamera("probe_track");
  CHECK(renderer.cameraName() == "probe_track");

  const int tip = plant.id(mjOBJ_SITE, "tip");
  const int probe = plant.id(mjOBJ_BODY, "probe");
  for (const Vector7d& q : {kContactPose, kRaisedPose}) {
    plant.reset(q);
    // Geometry: the ray through the image centre passes through the tip.
    renderer.render(plant.model(), plant.data());
    // Without stereo MuJoCo draws from the average of its two eye cameras.
    const mjvGLCamera cam =
        mjv_averageCamera(&renderer.scene().camera[0], &renderer.scene().camera[1]);
    const Vector3d p_tip = Eigen::Map<const Vector3d>(plant.data()->site_xpos + 3 * tip);
    const Vector3d to_tip = p_tip - Vector3d(cam.pos[0], cam.pos[1], cam.pos[2]);
    const Vector3d forward(cam.forward[0], cam.forward[1], cam.forward[2]);
    CHECK(std::acos(std::min(1.0, to_tip.normalized().dot(forward.normalized()))) < 1e-3);

    // Pixels: a segmentation render (each geom in its id colour) shows probe geoms next to
    // the image centre, where the tip is.
    renderer.scene().flags[mjRND_SEGMENT] = 1;
    renderer.scene().flags[mjRND_IDCOLOR] = 1;
    renderer.render(plant.model(), plant.data());
    renderer.scene().flags[mjRND_SEGMENT] = 0;
    renderer.scene().flags[mjRND_IDCOLOR] = 0;
    const auto& rgb = renderer.rgb();
    int probe_pixels = 0;
    double nearest = 1e9;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const unsigned char* px = rgb.data() + (size_t(y) * w + x) * 3;
        const int segid = px[0] + (px[1] << 8) + (px[2] << 16) - 1;
        if (segid < 0 || segid >= renderer.scene().ngeom) continue;
        const mjvGeom& g = renderer.scene().geoms[segid];
        if (g.objtype != mjOBJ_GEOM || plant.model()->geom_bodyid[g.objid] != probe) continue;
        ++probe_pixels;
        nearest = std::min(nearest, std::hypot(x + 0.5 - w / 2.0, y + 0.5 - h / 2.0));
      }
    }
    INFO("probe pixels " << probe_pixels << ", nearest to centre " << nearest << " px");
    CHECK(probe_pixels > 200);
    CHECK(nearest < 0.03 * w);
  }
}

TEST_CASE_METHOD(test::MujocoTest,
                 "The overlay's text from the glyph atlas has MuJoCo's own pixels") {
  // The oracle: the same frames with MuJoCo drawing the text (mjr_overlay, mjr_label through
  // GL). Sizes with both font scales (150 % from 600 px up), a fault banner in the big font
  // (1280 wide) and in the normal one (640: it would cover the status block), forces whose
  // colours are blends, and the video's options (FXAA after the text).
  struct Case {
    int w, h;
    double force;
    const char* fault;
  };
  for (const Case& c :
       {Case{1280, 720, 12.0, nullptr}, Case{1280, 720, 33.3, "E-stop pressed"},
        Case{640, 480, 27.1, "contact force above the limit"}, Case{320, 240, 45.0, nullptr}}) {
    CAPTURE(c.w, c.h, c.force);
    sim::Plant plant(test::projectPath("models/remedi_scene.xml"));
    plant.reset(kContactPose);
    sim::RenderOptions options{.multisamples = 0, .shadows = false, .fxaa = true, .slices = 16};
    options.glyph_atlas = false;
    sim::Renderer mujoco(plant.model(), c.w, c.h, options);
    options.glyph_atlas = true;
    sim::Renderer atlas(plant.model(), c.w, c.h, options);
    sim::OverlayInfo info = sampleOverlay();
    info.contact_force = c.force;
    if (c.fault) info.fault = c.fault;
    for (sim::Renderer* r : {&mujoco, &atlas}) {
      r->setCamera("overview");
      r->render(plant.model(), plant.data(), &info);
    }
    std::size_t differing = 0;
    for (std::size_t i = 0; i < mujoco.rgb().size(); ++i) {
      if (mujoco.rgb()[i] != atlas.rgb()[i]) ++differing;
    }
    CHECK(differing == 0);
  }
}
