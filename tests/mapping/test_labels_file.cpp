// The labels file (mapping/include/hybridloc/mapping/labels_file.h): the doc's example parses, formats
// back to the same labels, labels the features inside its polygons (two labels over one feature: none),
// and every refusal of docs/recording-format.md is made by name.
#include <cstdio>
#include <string>
#include <vector>

#include "hybridloc/mapping/labels_file.h"
#include "hybridloc/mapping/recording.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::mapping;

namespace {

const char* kExample = R"({"format": "hybridloc-labels", "version": 1,
 "origin": {"x_mm": 7800, "y_mm": 3400, "theta_deg": 180},
 "nodes": [
   {"name": "kitchen",
    "region_mm": [[5900, 2800], [10000, 2800], [10000, 5000], [5900, 5000]],
    "views": [{"view": 0, "objects": [{"label": "clock", "polygon_px": [[12.5, 40], [80, 40], [80, 95]]}]}]}
 ]})";

// kitchen with two views; features at the given pixels in view 0, one in view 1.
Recording kitchen(const std::vector<std::pair<float, float>>& pixels) {
  Recording rec;
  RecordedNode n;
  n.name = "kitchen";
  n.views.resize(2);
  for (const auto& p : pixels) {
    RecordedFeature f;
    f.u_px = p.first;
    f.v_px = p.second;
    f.view = 0;
    n.features.push_back(f);
  }
  RecordedFeature other;
  other.u_px = 50.0f;
  other.v_px = 60.0f;
  other.view = 1;
  other.label = "old";
  n.features.push_back(other);
  rec.nodes.push_back(n);
  return rec;
}

// The refusal of `json` (parse_labels), or "" when it parses.
std::string refusal(const std::string& json) {
  Labels l;
  std::string error;
  return parse_labels(json, &l, &error) ? std::string() : error;
}

std::string with_object(const std::string& object) {
  return R"({"format": "hybridloc-labels", "version": 1, "nodes": [{"name": "kitchen", "views": [{"view": 0,
      "objects": [)" +
         object + "]}]}]}";
}

void check_refused(const std::string& json, const char* words) {
  const std::string e = refusal(json);
  if (e.find(words) == std::string::npos) {
    FAIL((std::string("wanted a refusal with '") + words + "', got '" + e + "'").c_str());
  }
}

}  // namespace

TEST_GROUP(LabelsFile){};

TEST(LabelsFile, TheDocsExampleParses) {
  Labels l;
  std::string error;
  CHECK_TRUE_TEXT(parse_labels(kExample, &l, &error), error.c_str());
  CHECK(l.has_origin);
  DOUBLES_EQUAL(7800.0, l.origin.x_mm, 0.0);
  DOUBLES_EQUAL(3.14159265358979, l.origin.theta_rad, 1e-12);
  LONGS_EQUAL(1, l.nodes.size());
  LONGS_EQUAL(4, l.nodes[0].region_mm.size());
  DOUBLES_EQUAL(10000.0, l.nodes[0].region_mm[1].x_mm, 0.0);
  LONGS_EQUAL(1, l.nodes[0].views.size());
  STRCMP_EQUAL("clock", l.nodes[0].views[0].objects[0].label.c_str());
  DOUBLES_EQUAL(12.5, l.nodes[0].views[0].objects[0].polygon_px[0].u_px, 0.0);
}

TEST(LabelsFile, FormatParsesBackToTheSameLabels) {
  Labels l;
  std::string error;
  CHECK(parse_labels(kExample, &l, &error));
  Labels again;
  CHECK_TRUE_TEXT(parse_labels(format_labels(l), &again, &error), error.c_str());
  STRCMP_EQUAL(format_labels(l).c_str(), format_labels(again).c_str());
  DOUBLES_EQUAL(l.origin.theta_rad, again.origin.theta_rad, 1e-12);
  LONGS_EQUAL(3, again.nodes[0].views[0].objects[0].polygon_px.size());
}

TEST(LabelsFile, FeaturesInsideAPolygonGetItsLabel) {
  Labels l;
  std::string error;
  CHECK(parse_labels(kExample, &l, &error));
  // Inside the triangle (12.5,40) (80,40) (80,95): (70, 50); outside: (20, 90), no pixel: (-1, -1).
  Recording rec = kitchen({{70.0f, 50.0f}, {20.0f, 90.0f}, {-1.0f, -1.0f}});
  rec.nodes[0].features[1].label = "stale";
  CHECK_TRUE_TEXT(apply_labels(l, &rec, &error), error.c_str());
  STRCMP_EQUAL("clock", rec.nodes[0].features[0].label.c_str());
  STRCMP_EQUAL("", rec.nodes[0].features[1].label.c_str());  // a labelled view: cleared
  STRCMP_EQUAL("", rec.nodes[0].features[2].label.c_str());
  STRCMP_EQUAL("old", rec.nodes[0].features[3].label.c_str());  // view 1 is not labelled: kept
  DOUBLES_EQUAL(7800.0, rec.origin.x_mm, 0.0);
  LONGS_EQUAL(4, rec.nodes[0].region_mm.size());
}

TEST(LabelsFile, AFeatureInsidePolygonsOfTwoLabelsStaysUnlabelled) {
  Labels l;
  std::string error;
  CHECK(parse_labels(with_object(R"({"label": "clock", "polygon_px": [[0, 0], [100, 0], [100, 100]]},
      {"label": "vase", "polygon_px": [[0, 0], [100, 0], [100, 50]]},
      {"label": "clock", "polygon_px": [[0, 0], [100, 0], [100, 80]]})"),
                     &l, &error));
  Recording rec = kitchen({{90.0f, 10.0f}, {90.0f, 70.0f}});
  CHECK(apply_labels(l, &rec, &error));
  STRCMP_EQUAL("", rec.nodes[0].features[0].label.c_str());       // clock and vase
  STRCMP_EQUAL("clock", rec.nodes[0].features[1].label.c_str());  // clock twice
}

TEST(LabelsFile, RefusesAnUnknownFormatOrVersion) {
  check_refused(R"({"format": "labels", "version": 1, "nodes": []})", "unknown format");
  check_refused(R"({"version": 1, "nodes": []})", "unknown format");
  check_refused(R"({"format": "hybridloc-labels", "version": 2, "nodes": []})", "unknown version 2");
  check_refused(R"({"format": "hybridloc-labels", "nodes": []})", "unknown version");
  check_refused(R"({"format": "hybridloc-labels", "version": 1})", "nodes is missing");
  check_refused("not json", "not JSON");
  check_refused("[1, 2]", "not a JSON object");
  CHECK(refusal(R"({"format": "hybridloc-labels", "version": 1, "nodes": []})").empty());
}

TEST(LabelsFile, RefusesAPolygonWithFewerThanThreeVertices) {
  check_refused(with_object(R"({"label": "clock", "polygon_px": [[0, 0], [10, 0]]})"),
                "nodes[0].views[0].objects[0].polygon_px has 2 vertices (3-256)");
  check_refused(with_object(R"({"label": "clock", "polygon_px": [[0, 0], [10, 0], [5]]})"),
                "is not an [x, y] pair");
  check_refused(with_object(R"({"label": "clock"})"), "polygon_px is missing");
}

TEST(LabelsFile, RefusesALabelTooLongOrEmpty) {
  check_refused(with_object(R"({"label": "a-very-long-label", "polygon_px": [[0, 0], [10, 0], [5, 5]]})"),
                "label \"a-very-long-label\" is 17 bytes (1-15)");
  check_refused(with_object(R"({"label": "", "polygon_px": [[0, 0], [10, 0], [5, 5]]})"), "is 0 bytes");
  check_refused(with_object(R"({"label": "two words", "polygon_px": [[0, 0], [10, 0], [5, 5]]})"), "a space");
  CHECK(refusal(with_object(R"({"label": "fifteen-bytes-x", "polygon_px": [[0, 0], [10, 0], [5, 5]]})"))
            .empty());
}

TEST(LabelsFile, RefusesANumberThatIsNotFinite) {
  check_refused(with_object(R"({"label": "clock", "polygon_px": [[0, 0], [1e999, 0], [5, 5]]})"),
                "a number is not finite");
  check_refused(
      R"({"format": "hybridloc-labels", "version": 1, "origin": {"x_mm": 1e400, "y_mm": 0, "theta_deg": 0},
      "nodes": []})",
      "a number is not finite");
  check_refused(
      R"({"format": "hybridloc-labels", "version": 1, "origin": {"x_mm": 0, "y_mm": "3", "theta_deg": 0},
      "nodes": []})",
      "origin.y_mm is not a number");
  check_refused(
      R"({"format": "hybridloc-labels", "version": 1, "nodes": [{"name": "a", "views": [{"view": -1}]}]})",
      "view is not a whole number");
}

TEST(LabelsFile, RefusesARegionOutOfItsVertexRange) {
  check_refused(
      R"({"format": "hybridloc-labels", "version": 1, "nodes": [{"name": "a", "region_mm": [[0, 0], [1, 1]]}]})",
      "nodes[0].region_mm has 2 vertices (3-64)");
  check_refused(R"({"format": "hybridloc-labels", "version": 1, "nodes": [{"name": "a"}, {"name": "a"}]})",
                "listed twice");
}

TEST(LabelsFile, RefusesAnUnknownNodeAndAViewOutOfRangeAndLeavesTheRecording) {
  Recording rec = kitchen({{70.0f, 50.0f}});
  Labels l;
  std::string error;
  CHECK(parse_labels(
      R"({"format": "hybridloc-labels", "version": 1, "origin": {"x_mm": 5, "y_mm": 0, "theta_deg": 0},
      "nodes": [{"name": "hall", "views": []}]})",
      &l, &error));
  CHECK_FALSE(apply_labels(l, &rec, &error));
  STRCMP_EQUAL("labels: node \"hall\" is not in the recording", error.c_str());
  DOUBLES_EQUAL(0.0, rec.origin.x_mm, 0.0);  // unchanged
  CHECK(parse_labels(with_object(R"({"label": "clock", "polygon_px": [[0, 0], [100, 0], [100, 100]]})")
                         .replace(std::string(with_object("")).find("\"view\": 0"), 9, "\"view\": 2"),
                     &l, &error));
  CHECK_FALSE(apply_labels(l, &rec, &error));
  STRCMP_EQUAL("labels: node \"kitchen\": view 2 out of range (2 views)", error.c_str());
  STRCMP_EQUAL("", rec.nodes[0].features[0].label.c_str());
}

TEST(LabelsFile, LoadNamesTheFile) {
  Labels l;
  std::string error;
  CHECK_FALSE(load_labels("/nonexistent/labels.json", &l, &error));
  STRCMP_EQUAL("/nonexistent/labels.json: cannot open", error.c_str());
  const std::string path = "/tmp/hybridloc_labels_test.json";
  CHECK(parse_labels(kExample, &l, &error));
  CHECK(write_labels(path, l, &error));
  Labels back;
  CHECK_TRUE_TEXT(load_labels(path, &back, &error), error.c_str());
  STRCMP_EQUAL(format_labels(l).c_str(), format_labels(back).c_str());
  std::remove(path.c_str());
}
