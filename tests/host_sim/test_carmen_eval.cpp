// The evaluation of issue 3: error and summary definitions, seeded guesses shared
// by every method, the fine pose on real Intel pairs (error bounds of the full run,
// with margin), zero allocations in the fine pose on a real pair, and the command line.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hybridloc/carmen/eval.h"
#include "hybridloc/carmen/eval_cli.h"
#include "hybridloc/carmen/fine_pose_aligner.h"
#include "hybridloc/carmen/log.h"
#include "hybridloc/carmen/pcl_icp.h"
#include "hybridloc/carmen/relations.h"
#include "support/heap_guard.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::carmen;

namespace {

constexpr double kIntelOffsetS = 976052857.337;

std::string data(const char* file) {
  return std::string(HYBRIDLOC_SHARED_DATA_DIR) + "/laser/" + file;
}

struct Intel {
  Log log;
  std::vector<Relation> relations;
  MatchResult match;
};

void load_intel(Intel* in) {
  ParseError e;
  CHECK_TEXT(read_log(data("intel.gfs.log"), &in->log, &e), e.to_string().c_str());
  CHECK_TEXT(read_relations(data("intel.relations"), &in->relations, &e), e.to_string().c_str());
  MatchOptions m;
  m.time_offset_s = kIntelOffsetS;
  m.tolerance_s = 0.006;
  in->match = match_relations(in->log.scans, in->relations, m);
}

PairOutcome outcome(double trans_mm, double rot_deg) {
  PairOutcome o;
  o.estimated = true;
  o.trans_err_mm = trans_mm;
  o.rot_err_deg = rot_deg;
  o.success = trans_mm < kSuccessTranslationMm && rot_deg < kSuccessRotationDeg;
  return o;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

int run_cli(const std::vector<std::string>& args, std::string* out_text, std::string* err_text) {
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  const int rc = carmen_main(static_cast<int>(argv.size()), argv.data(), out, err);
  *out_text = out.str();
  *err_text = err.str();
  return rc;
}

}  // namespace

TEST_GROUP(CarmenEval){};

TEST(CarmenEval, ErrorsAndSummariesHaveTheirDocumentedMeaning) {
  const algo::Pose2 truth{100.0, -50.0, algo::deg_to_rad(179.0)};
  const algo::Pose2 est{103.0, -46.0, algo::deg_to_rad(-179.5)};
  DOUBLES_EQUAL(5.0, translation_error_mm(est, truth), 1e-9);
  DOUBLES_EQUAL(1.5, rotation_error_deg(est, truth), 1e-9);  // across ±180°

  std::vector<PairOutcome> o = {outcome(10, 0.1), outcome(20, 0.2), outcome(30, 3.0), outcome(200, 0.3)};
  o.push_back(PairOutcome{});  // no estimate: counts as a pair, not a success, not in the error statistics
  o[0].ms = 1.0;
  o[1].ms = 3.0;
  o[2].ms = 2.0;
  o[3].ms = 4.0;
  const Summary s = summarize(o);
  LONGS_EQUAL(5, s.pairs);
  LONGS_EQUAL(4, s.estimated);
  LONGS_EQUAL(2, s.successes);
  DOUBLES_EQUAL(0.4, s.success_rate, 1e-12);
  DOUBLES_EQUAL(25.0, s.trans_mm.median, 1e-9);
  DOUBLES_EQUAL(65.0, s.trans_mm.mean, 1e-9);
  DOUBLES_EQUAL(174.5, s.trans_mm.p95, 1e-9);  // linear interpolation between order statistics
  DOUBLES_EQUAL(0.25, s.rot_deg.median, 1e-9);
  DOUBLES_EQUAL(2.5, s.ms.median, 1e-9);
  const Summary none = summarize({});
  LONGS_EQUAL(0, none.pairs);
  DOUBLES_EQUAL(0.0, none.success_rate, 0.0);
}

TEST(CarmenEval, GuessesAreSeededAndSharedByRunsAndPrefixes) {
  Intel in;
  load_intel(&in);
  const PointOptions po;
  const Sigma sigma;
  const std::vector<PairCase> a = make_cases(in.log, in.match, sigma, 1, 0, po);
  const std::vector<PairCase> b = make_cases(in.log, in.match, sigma, 1, 5, po);
  const std::vector<PairCase> c = make_cases(in.log, in.match, sigma, 2, 5, po);
  LONGS_EQUAL(111, a.size());
  LONGS_EQUAL(5, b.size());
  for (std::size_t i = 0; i < b.size(); ++i) {
    DOUBLES_EQUAL(a[i].guess.x_mm, b[i].guess.x_mm, 0.0);
    DOUBLES_EQUAL(a[i].guess.theta_rad, b[i].guess.theta_rad, 0.0);
  }
  CHECK(std::fabs(c[0].guess.x_mm - a[0].guess.x_mm) > 1e-6);
  // The noise has the requested spread: sample standard deviations within 25 % over 111 pairs.
  double sx = 0.0, sy = 0.0, st = 0.0;
  for (const PairCase& p : a) {
    sx += std::pow(p.guess.x_mm - p.pair.truth.x_mm, 2);
    sy += std::pow(p.guess.y_mm - p.pair.truth.y_mm, 2);
    st += std::pow(algo::rad_to_deg(algo::wrap_angle_rad(p.guess.theta_rad - p.pair.truth.theta_rad)), 2);
  }
  const double n = static_cast<double>(a.size());
  DOUBLES_EQUAL(100.0, std::sqrt(sx / n), 25.0);
  DOUBLES_EQUAL(100.0, std::sqrt(sy / n), 25.0);
  DOUBLES_EQUAL(5.0, std::sqrt(st / n), 1.25);
  // Scans become points: 180 beams, the no-return readings dropped.
  for (const PairCase& p : a) {
    CHECK(p.reference_mm.size() > 100 && p.reference_mm.size() <= 180);
    CHECK(p.query_mm.size() > 100 && p.query_mm.size() <= 180);
  }
}

TEST(CarmenEval, FinePoseOnIntelPairsMeetsTheBoundsOfTheFullRun) {
  Intel in;
  load_intel(&in);
  const std::vector<PairCase> all = make_cases(in.log, in.match, Sigma{}, 1, 0, PointOptions{});
  // Every 11th pair: 11 pairs across the whole log, the same guesses as the full run.
  std::vector<PairCase> cases;
  for (std::size_t i = 0; i < all.size(); i += 11) cases.push_back(all[i]);
  LONGS_EQUAL(11, cases.size());
  algo::FinePoseConfig config;
  config.variant = algo::FineVariant::kDefault;
  FinePoseAligner fine(config);
  std::vector<Aligner*> aligners = {&fine};
  const std::vector<MethodRun> runs = evaluate(cases, aligners);
  const Summary& s = runs[0].summary;
  LONGS_EQUAL(11, s.estimated);
  // Full run at sigma (100 mm, 100 mm, 5°), 111 pairs (docs/carmen.md): 86.5 % success, median 12.8 mm
  // and 0.24°. These 11 pairs, measured: 9 successes, median 11.7 mm and 0.32°. Bounds with margin:
  CHECK_TEXT(s.successes >= 8, std::to_string(s.successes).c_str());
  CHECK_TEXT(s.trans_mm.median < 25.0, std::to_string(s.trans_mm.median).c_str());
  CHECK_TEXT(s.rot_deg.median < 0.6, std::to_string(s.rot_deg.median).c_str());
  // Far better than the guesses it started from (median 121 mm and 3.5° off on these pairs).
  std::vector<double> guess_mm;
  for (const PairCase& c : cases) guess_mm.push_back(translation_error_mm(c.guess, c.pair.truth));
  CHECK(s.trans_mm.median < 0.3 * percentile(guess_mm, 0.5));
}

TEST(CarmenEval, FinePoseOnARealPairAllocatesNothing) {
  Intel in;
  load_intel(&in);
  const std::vector<PairCase> cases = make_cases(in.log, in.match, Sigma{}, 1, 3, PointOptions{});
  for (algo::FineVariant v : {algo::FineVariant::kDefault, algo::FineVariant::kPaper}) {
    algo::FinePoseConfig config;
    config.variant = v;
    FinePoseAligner fine(config);  // the map and the estimator are allocated here, once
    std::string error;
    error.reserve(256);
    for (const PairCase& c : cases) {
      algo::Pose2 estimate;
      test::HeapGuard guard;
      const bool ready = fine.set_reference(c.reference_mm, &error);
      const bool aligned = ready && fine.align(c.query_mm, c.guess, &estimate, &error);
      LONGS_EQUAL(0, guard.stop());
      CHECK_TEXT(aligned, error.c_str());
      CHECK(fine.last_result().iterations >= 1);
    }
  }
}

TEST(CarmenEval, ThePclIcpPeerAlignsFromTheSameGuessOrSaysItIsUnavailable) {
  std::string reason;
  std::unique_ptr<Aligner> icp = make_pcl_icp_aligner(PclIcpOptions{}, &reason);
  if (!icp) {
    CHECK(!reason.empty());
    CHECK(pcl_version().empty());
    return;
  }
  STRCMP_EQUAL("pcl-icp", icp->name().c_str());
  Intel in;
  load_intel(&in);
  const std::vector<PairCase> cases = make_cases(in.log, in.match, Sigma{}, 1, 3, PointOptions{});
  std::vector<Aligner*> aligners = {icp.get()};
  const std::vector<MethodRun> runs = evaluate(cases, aligners);
  // Measured: 14, 44 and 33 mm from guesses 84, 85 and 230 mm off.
  for (const PairOutcome& o : runs[0].outcomes) {
    CHECK(o.estimated);
    CHECK(o.trans_err_mm < 80.0);
    CHECK(o.rot_err_deg < 1.5);
  }
  std::string error;
  CHECK_FALSE(icp->set_reference({}, &error));
  CHECK(error.find("empty reference") != std::string::npos);
}

TEST(CarmenEval, CommandLineRejectsBadArgumentsClearly) {
  EvalCommand c;
  std::string error;
  CHECK_FALSE(parse_eval_args({"--log", "a.log"}, &c, &error));
  CHECK(error.find("--relations") != std::string::npos);
  CHECK_FALSE(parse_eval_args({"--log", "a", "--relations", "b", "--sigma", "1,2"}, &c, &error));
  CHECK(error.find("X_MM,Y_MM,DEG") != std::string::npos);
  CHECK_FALSE(parse_eval_args({"--log", "a", "--relations", "b", "--sigma", "1,-2,3"}, &c, &error));
  CHECK_FALSE(parse_eval_args({"--log", "a", "--relations", "b", "--peer", "ndt"}, &c, &error));
  CHECK(error.find("unknown peer 'ndt'") != std::string::npos);
  CHECK_FALSE(parse_eval_args({"--log", "a", "--relations", "b", "--seed", "x"}, &c, &error));
  CHECK_FALSE(parse_eval_args({"--log", "a", "--relations", "b", "--match-tolerance", "-1"}, &c, &error));
  CHECK_FALSE(parse_eval_args({"--log", "a", "--relations", "b", "--fine", "samples=abc"}, &c, &error));
  CHECK_FALSE(parse_eval_args({"--log", "a", "--relations", "b", "--fine", "bogus=1"}, &c, &error));
  CHECK_FALSE(parse_eval_args({"--log", "a", "--relations", "b", "--variant", "fast"}, &c, &error));
  CHECK_FALSE(parse_eval_args({"--log", "a", "--relations", "b", "--max-pairs"}, &c, &error));
  CHECK(error.find("--max-pairs needs a value") != std::string::npos);
  CHECK_FALSE(parse_eval_args({"--log", "a", "--relations", "b", "--frobnicate", "1"}, &c, &error));

  CHECK_TEXT(parse_eval_args({"--log",
                              "a",
                              "--relations",
                              "b",
                              "--time-offset",
                              "976052857.337",
                              "--match-tolerance",
                              "0.006",
                              "--sigma",
                              "300,300,15",
                              "--seed",
                              "7",
                              "--max-pairs",
                              "10",
                              "--peer",
                              "pcl-icp",
                              "--json",
                              "j",
                              "--out",
                              "t.tsv",
                              "--variant",
                              "default",
                              "--fine",
                              "samples=300,default_rho=3,e_theta_deg=10",
                              "--quiet"},
                             &c, &error),
             error.c_str());
  DOUBLES_EQUAL(976052857.337, c.match.time_offset_s, 1e-6);
  DOUBLES_EQUAL(0.006, c.match.tolerance_s, 1e-12);
  DOUBLES_EQUAL(300.0, c.sigma.x_mm, 0.0);
  DOUBLES_EQUAL(15.0, c.sigma.theta_deg, 0.0);
  LONGS_EQUAL(7, c.seed);
  LONGS_EQUAL(10, c.max_pairs);
  CHECK(c.peer_pcl_icp);
  CHECK(c.quiet);
  LONGS_EQUAL(1, c.variants.size());
  LONGS_EQUAL(300, c.fine.samples);
  DOUBLES_EQUAL(3.0, c.fine.default_rho, 0.0);
  DOUBLES_EQUAL(algo::deg_to_rad(10.0), c.fine.e_theta_rad, 1e-12);

  std::string out, err;
  LONGS_EQUAL(2, run_cli({"hybridloc-carmen"}, &out, &err));
  LONGS_EQUAL(2, run_cli({"hybridloc-carmen", "frob"}, &out, &err));
  LONGS_EQUAL(
      1, run_cli({"hybridloc-carmen", "eval", "--log", "/nonexistent.log", "--relations", "x"}, &out, &err));
  CHECK_TEXT(err.find("/nonexistent.log: cannot open: No such file or directory") != std::string::npos,
             err.c_str());
}

TEST(CarmenEval, EvalPrintsOurSummaryLastAndWritesJsonAndTsv) {
  const std::string dir = (std::filesystem::temp_directory_path() / "hybridloc_carmen_eval_test").string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::string out, err;
  const int rc = run_cli(
      {"hybridloc-carmen", "eval", "--log", data("intel.gfs.log"), "--relations", data("intel.relations"),
       "--time-offset", "976052857.337", "--match-tolerance", "0.006", "--max-pairs", "3", "--json",
       dir + "/r.json", "--out", dir + "/r.tsv", "--report", dir + "/report"},
      &out, &err);
  LONGS_EQUAL_TEXT(0, rc, err.c_str());
  CHECK(out.find("127 matched") != std::string::npos);
  CHECK(out.find("16 on the same scan skipped, 111 pairs; evaluating 3") != std::string::npos);
  // The last line printed is the summary of our method.
  std::string last = out.substr(0, out.size() - 1);
  last = last.substr(last.rfind('\n') + 1);
  CHECK_TEXT(last.rfind("default: 3 pairs, success ", 0) == 0, last.c_str());
  CHECK(out.find("\npaper: 3 pairs") != std::string::npos);

  const std::string json = slurp(dir + "/r.json");
  for (const char* key : {"\"paper\": {\"pairs\": 3, \"success_rate\": ", "\"default\": {\"pairs\": 3, ",
                          "\"trans_mm\": {\"median\": ", "\"rot_deg\": {\"median\": ",
                          "\"ms\": {\"median\": ", "\"p95\": ", "\"mean\": "}) {
    CHECK_TEXT(json.find(key) != std::string::npos, key);
  }
  const std::string tsv = slurp(dir + "/r.tsv");
  std::size_t lines = 0;
  for (char ch : tsv) lines += ch == '\n';
  LONGS_EQUAL(1 + 2 * 3, lines);  // header, 3 pairs x 2 variants
  CHECK(std::filesystem::exists(dir + "/report/report.md"));
  CHECK(std::filesystem::exists(dir + "/report/errors.svg"));
  CHECK(std::filesystem::exists(dir + "/report/pair_0.svg"));
  std::filesystem::remove_all(dir);
}
