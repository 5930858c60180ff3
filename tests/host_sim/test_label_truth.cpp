// The mapper's walk as a plan (mapper_walk.h), as the firmware's requests (walk_requests.h), and the
// labels label-truth draws from the object-id images (label_truth.h) against the labels `hybridloc-sim
// record` gives its features from the simulation's truth.
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>

#include "CppUTest/TestHarness.h"
#include "hybridloc/mapping/labels_file.h"
#include "hybridloc/sim/label_truth.h"
#include "hybridloc/sim/mapper_walk.h"
#include "hybridloc/sim/rendered_camera.h"
#include "hybridloc/sim/walk_requests.h"
#include "hybridloc/sim/textures.h"
#include "hybridloc/sim/world_generator.h"

using namespace hybridloc;
using namespace hybridloc::sim;

namespace {

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The label the labels file gives a pixel: the one label of the polygons holding it ("" none or two).
std::string label_at(const mapping::LabelView& view, double u, double v) {
  std::set<std::string> labels;
  for (const mapping::LabelObject& o : view.objects) {
    PixelPolygon p;
    for (const mapping::LabelPixel& q : o.polygon_px) p.push_back(PixelPoint{q.u_px, q.v_px});
    if (polygon_contains(p, u, v)) labels.insert(o.label);
  }
  return labels.size() == 1 ? *labels.begin() : std::string();
}

struct Agreement {
  std::size_t features = 0, agree = 0, wrong = 0, truth_labelled = 0, missed = 0;
  std::string wrong_examples;
};

// Every node point view's features of rec (recorded on world), labelled by `labels` (stations too:
// with_stations).
Agreement agreement(const World& world, const mapping::Recording& rec, const mapping::Labels& labels,
                    bool with_stations = false) {
  Agreement a;
  for (const mapping::RecordedNode& rn : rec.nodes) {
    const mapping::LabelNode* ln = nullptr;
    for (const mapping::LabelNode& n : labels.nodes) ln = n.name == rn.name ? &n : ln;
    for (const mapping::RecordedFeature& f : rn.features) {
      const mapping::RecordedView& view = rn.views[f.view];
      if (view.scan != mapping::RecordedView::kAtNodePoint && !with_stations) continue;
      double u = 0, v = 0;
      if (!project_to_view(world.camera, view.pan_rad, view.tilt_rad, f.feature.position_mm, &u, &v))
        continue;
      std::string drawn;
      if (ln != nullptr) {
        for (const mapping::LabelView& lv : ln->views) drawn = lv.view == f.view ? label_at(lv, u, v) : drawn;
      }
      ++a.features;
      a.truth_labelled += f.label.empty() ? 0 : 1;
      a.agree += drawn == f.label ? 1 : 0;
      a.wrong += !drawn.empty() && drawn != f.label ? 1 : 0;
      if (!drawn.empty() && drawn != f.label) {
        char line[200];
        std::snprintf(line, sizeof line, "wrong: node %s view %zu (%.2f, %.2f) truth '%s' drawn '%s'",
                      rn.name.c_str(), f.view, u, v, f.label.c_str(), drawn.c_str());
        a.wrong_examples += std::string(line) + "\n";
      }
      a.missed += drawn.empty() && !f.label.empty() ? 1 : 0;
    }
  }
  return a;
}

}  // namespace

TEST_GROUP(LabelTruth){};

TEST(LabelTruth, RecordAndTheWalkFollowOnePlan) {
  const Simulator home(builtin_home());
  WalkPlan plan;
  CHECK(plan_mapping_walk(home, MapperWalkOptions{}, &plan) == Status::kOk);
  mapping::Recording rec;
  MapperWalkReport report;
  CHECK(record_mapping(home, MapperWalkOptions{}, &rec, &report) == Status::kOk);
  LONGS_EQUAL(rec.scans.size(), plan.steps.size());  // a scan at every step
  LONGS_EQUAL(report.stations, plan.stations);
  std::size_t points = 0;
  for (const WalkStep& s : plan.steps) {
    if (s.kind != WalkStepKind::kNodePoint) continue;
    const NodeSpec& node = home.world().nodes[s.node];
    DOUBLES_EQUAL(node.pose.x_mm, s.pose.x_mm, 0.0);
    DOUBLES_EQUAL(node.pose.theta_rad, s.pose.theta_rad, 0.0);
    STRCMP_EQUAL(node.name.c_str(), rec.nodes[points++].name.c_str());
  }
  LONGS_EQUAL(rec.nodes.size(), points);
  const std::string requests = walk_requests(home.world(), plan, "walk.mcap");
  CHECK_EQUAL(
      0u, requests.find("{\"cmd\":\"sim_place\",\"x_mm\":1400.000,\"y_mm\":3400.000,\"theta_deg\":90.0000}\n"
                        "{\"cmd\":\"record_start\",\"path\":\"walk.mcap\"}\n"));
  LONGS_EQUAL(plan.steps.size() + 1, count_of(requests, "\"sim_place\""));
  LONGS_EQUAL(rec.nodes.size() + plan.stations, count_of(requests, "\"record_node\""));
  CHECK(requests.size() > 37 &&
        requests.compare(requests.size() - 37, 37, "{\"cmd\":\"record_stop\"}\n{\"cmd\":\"stop\"}\n") == 0);
}

TEST(LabelTruth, AnOfficesStationsRepeatTheirNodesName) {
  GeneratorOptions g;
  g.kind = WorldKind::kOffice;
  World office;
  std::string error;
  CHECK_TRUE_TEXT(generate_world(g, &office, &error), error.c_str());
  const Simulator sim(office);
  WalkPlan plan;
  CHECK(plan_mapping_walk(sim, MapperWalkOptions{}, &plan) == Status::kOk);
  CHECK(plan.stations > 0);
  const std::vector<TruthView> views = plan_views(office, plan);
  const int d = office.camera.directions;
  LONGS_EQUAL((office.nodes.size() + plan.stations) * static_cast<std::size_t>(d), views.size());
  for (const WalkStep& s : plan.steps) {
    if (s.kind == WalkStepKind::kStation) CHECK(find_sweep(plan, s.node, s.station) == &s);
  }
  const std::string requests = walk_requests(office, plan, "w.mcap");
  LONGS_EQUAL(office.nodes.size() + plan.stations, count_of(requests, "\"record_node\""));
}

TEST(LabelTruth, TheDrawnPolygonsGiveTheNodePointFeaturesTheirTruthLabels) {
  const World world = builtin_home();
  const Simulator sim(world);
  RenderedRig rig;
  std::string error;
  CHECK_TRUE_TEXT(make_rendered_rig(world, "", "", &rig, &error), error.c_str());
  MapperWalkOptions walk;
  walk.rendered = rig.camera.get();
  mapping::Recording rec;
  CHECK(record_mapping(sim, walk, &rec) == Status::kOk);
  WalkPlan plan;
  CHECK(plan_mapping_walk(sim, walk, &plan) == Status::kOk);
  std::vector<TruthView> views;
  CHECK_TRUE_TEXT(recording_views(world, rec, &views, &error), error.c_str());
  const std::vector<TruthView> planned = plan_views(world, plan);
  LONGS_EQUAL(planned.size(), views.size());
  for (std::size_t i = 0; i < views.size(); ++i) {
    LONGS_EQUAL(planned[i].node, views[i].node);
    LONGS_EQUAL(planned[i].view, views[i].view);
    DOUBLES_EQUAL(planned[i].pan_rad, views[i].pan_rad, 0.0);
  }
  mapping::Labels labels;
  LabelTruthReport report;
  CHECK_TRUE_TEXT(label_truth(sim, *rig.renderer, plan, views, OutlineOptions{}, &labels, &report, &error),
                  error.c_str());
  CHECK_TRUE(labels.has_origin);
  DOUBLES_EQUAL(world.nodes[0].pose.x_mm, labels.origin.x_mm, 0.0);
  LONGS_EQUAL(world.nodes.size(), labels.nodes.size());
  for (const mapping::LabelNode& n : labels.nodes) {
    CHECK(n.region_mm.size() >= 3);
    for (const mapping::LabelView& v : n.views) {
      for (const mapping::LabelObject& o : v.objects) {
        CHECK(o.polygon_px.size() >= 3 && o.polygon_px.size() <= 256);
      }
    }
  }
  const Agreement a = agreement(world, rec, labels);
  std::ostringstream what;
  what << a.features << " features, " << a.truth_labelled << " labelled by record, agree " << a.agree
       << ", wrong " << a.wrong << ", missed " << a.missed << "; " << report.polygons << " polygons, "
       << report.outlines.specks << " specks, " << report.outlines.holes << " with holes, "
       << report.outlines.not_simple << " not simple\n"
       << a.wrong_examples;
  UT_PRINT(what.str().c_str());
  CHECK_TEXT(a.features > 1000, what.str().c_str());
  LONGS_EQUAL_TEXT(0, a.wrong, what.str().c_str());
  LONGS_EQUAL_TEXT(a.features, a.agree, what.str().c_str());  // measured: all 1664 agree
}

// The labels file's reader takes what label-truth writes, and apply_labels gives the features the
// labels the polygons say (here with their pixels projected from their points, as the MCAP walk has
// them), stations too: an office with stations, the rendered camera.
TEST(LabelTruth, TheLabelsFileLabelsAnOfficeWalkWithStations) {
  GeneratorOptions g;
  g.kind = WorldKind::kOffice;
  World office;
  std::string error;
  CHECK_TRUE_TEXT(generate_world(g, &office, &error), error.c_str());
  const Simulator sim(office);
  RenderedRig rig;
  CHECK_TRUE_TEXT(make_rendered_rig(office, "", "", &rig, &error), error.c_str());
  MapperWalkOptions walk;
  walk.rendered = rig.camera.get();
  mapping::Recording rec;
  CHECK(record_mapping(sim, walk, &rec) == Status::kOk);
  WalkPlan plan;
  CHECK(plan_mapping_walk(sim, MapperWalkOptions{}, &plan) == Status::kOk);
  std::vector<TruthView> views;
  CHECK_TRUE_TEXT(recording_views(office, rec, &views, &error), error.c_str());
  LONGS_EQUAL(plan_views(office, plan).size(), views.size());
  const TextureSet no_pictures;  // as label-truth: the object-id image does not depend on the pictures
  const Renderer renderer(office, no_pictures);
  mapping::Labels labels, parsed;
  CHECK_TRUE_TEXT(label_truth(sim, renderer, plan, views, OutlineOptions{}, &labels, nullptr, &error),
                  error.c_str());
  CHECK_TRUE_TEXT(mapping::parse_labels(mapping::format_labels(labels), &parsed, &error), error.c_str());
  mapping::Recording relabelled = rec;
  for (mapping::RecordedNode& rn : relabelled.nodes) {
    for (mapping::RecordedFeature& f : rn.features) {
      const mapping::RecordedView& view = rn.views[f.view];
      double u = -1, v = -1;
      if (project_to_view(office.camera, view.pan_rad, view.tilt_rad, f.feature.position_mm, &u, &v)) {
        f.u_px = static_cast<float>(u);
        f.v_px = static_cast<float>(v);
      }
      f.label = "stale";
    }
  }
  CHECK_TRUE_TEXT(mapping::apply_labels(parsed, &relabelled, &error), error.c_str());
  std::size_t features = 0, agree = 0, wrong = 0, at_stations = 0;
  for (std::size_t n = 0; n < rec.nodes.size(); ++n) {
    for (std::size_t i = 0; i < rec.nodes[n].features.size(); ++i) {
      const std::string& truth = rec.nodes[n].features[i].label;
      const std::string& drawn = relabelled.nodes[n].features[i].label;
      ++features;
      agree += truth == drawn ? 1 : 0;
      wrong += !drawn.empty() && drawn != truth ? 1 : 0;
      at_stations +=
          rec.nodes[n].views[rec.nodes[n].features[i].view].scan != mapping::RecordedView::kAtNodePoint;
    }
  }
  const Agreement a = agreement(office, rec, labels, true);
  std::ostringstream what;
  what << "office, rendered camera: " << features << " features (" << at_stations << " at stations), agree "
       << agree << ", wrong " << wrong << " (by the test's own polygon lookup: agree " << a.agree
       << ", wrong " << a.wrong << ")\n"
       << a.wrong_examples.substr(0, 600);
  UT_PRINT(what.str().c_str());
  LONGS_EQUAL_TEXT(a.agree, agree, what.str().c_str());
  CHECK_TEXT(at_stations > 0, what.str().c_str());
  LONGS_EQUAL_TEXT(features, agree, what.str().c_str());  // measured: all 3681 agree
}
