// hybridloc-carmen on inputs where nothing can be measured, and on values out of range: a clear
// refusal or "nothing measured" with a non-zero exit, never "0 pairs, success 0.0 %, median 0.0".
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hybridloc/carmen/eval.h"
#include "hybridloc/carmen/eval_cli.h"
#include "hybridloc/carmen/eval_output.h"
#include "hybridloc/carmen/stats.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::carmen;

namespace {

int run_cli(const std::vector<std::string>& args, std::string* out, std::string* err) {
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  std::ostringstream o, e;
  const int rc = carmen_main(static_cast<int>(argv.size()), argv.data(), o, e);
  *out = o.str();
  *err = e.str();
  return rc;
}

// A FLASER line of 180 beams, every range `range_m`, at time t_s.
std::string flaser(double range_m, double t_s) {
  std::ostringstream o;
  o << "FLASER 180";
  for (int i = 0; i < 180; ++i) o << ' ' << range_m;
  o << " 0 0 0 0 0 0 " << t_s << " host " << t_s << "\n";
  return o.str();
}

struct Files {
  std::string dir;
  explicit Files(const char* tag)
      : dir((std::filesystem::temp_directory_path() /
             (std::string("hybridloc_carmen_nothing_") + tag + std::to_string(::getpid())))
                .string()) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  ~Files() { std::filesystem::remove_all(dir); }
  std::string write(const char* name, const std::string& text) const {
    const std::string path = dir + "/" + name;
    std::ofstream f(path, std::ios::binary);
    f << text;
    return path;
  }
};

// Scans at t = 100 and 101 s see walls 2 m away; the scan at 102 s has no return at all.
const std::string kLog = flaser(2.0, 100.0) + flaser(2.5, 101.0) + flaser(0.0, 102.0);

std::vector<std::string> eval_args(const std::string& log, const std::string& relations) {
  return {"hybridloc-carmen", "eval", "--log", log, "--relations", relations, "--quiet"};
}

}  // namespace

TEST_GROUP(CarmenNothingMeasured){};

TEST(CarmenNothingMeasured, AnEmptyLogExitsNonZeroSayingItHasNoScan) {
  Files f("empty");
  std::string out, err;
  const int rc = run_cli(eval_args(f.write("e.log", ""), f.write("r", "100 101 0 0 0 0 0 0\n")), &out, &err);
  LONGS_EQUAL(1, rc);
  STRCMP_CONTAINS("error: nothing to evaluate: ", err.c_str());
  STRCMP_CONTAINS("e.log has no FLASER scan (0 lines read)", err.c_str());
  CHECK_TEXT(out.find("success") == std::string::npos, out.c_str());
}

TEST(CarmenNothingMeasured, AGarbageLogExitsNonZero) {
  Files f("garbage");
  const std::string garbage =
      std::string("\x01\xfe garbage ###\n\x7f\x80 more junk\n") + std::string(3000, 'z');
  std::string out, err;
  LONGS_EQUAL(
      1, run_cli(eval_args(f.write("g.log", garbage), f.write("r", "100 101 0 0 0 0 0 0\n")), &out, &err));
  STRCMP_CONTAINS("has no FLASER scan", err.c_str());
  CHECK_TEXT(out.find("success") == std::string::npos, out.c_str());
  // The 3000-byte token is not echoed whole by info either.
  LONGS_EQUAL(0, run_cli({"hybridloc-carmen", "info", "--log", f.dir + "/g.log"}, &out, &err));
  STRCMP_CONTAINS("no FLASER scan, no returns", out.c_str());
  CHECK_TEXT(out.size() < 400, out.c_str());
}

TEST(CarmenNothingMeasured, ADirectoryAsTheLogIsReportedAsADirectory) {
  Files f("dir");
  std::string out, err;
  LONGS_EQUAL(1, run_cli(eval_args(f.dir, f.write("r", "100 101 0 0 0 0 0 0\n")), &out, &err));
  STRCMP_CONTAINS((f.dir + ": is a directory, not a file").c_str(), err.c_str());
  LONGS_EQUAL(1, run_cli(eval_args(f.write("l.log", kLog), f.dir), &out, &err));
  STRCMP_CONTAINS((f.dir + ": is a directory, not a file").c_str(), err.c_str());
}

TEST(CarmenNothingMeasured, NoMatchingRelationExitsNonZeroNamingTheTimeOffset) {
  Files f("nomatch");
  std::string out, err;
  LONGS_EQUAL(1,
              run_cli(eval_args(f.write("l.log", kLog), f.write("r", "500 501 0 0 0 0 0 0\n")), &out, &err));
  STRCMP_CONTAINS(
      "nothing to evaluate: no relation has both ends within the tolerance of a scan (check "
      "--time-offset",
      err.c_str());
  LONGS_EQUAL(1, run_cli(eval_args(f.write("l.log", kLog), f.write("r2", "# none\n")), &out, &err));
  STRCMP_CONTAINS("has no relation", err.c_str());
  LONGS_EQUAL(
      1, run_cli(eval_args(f.write("l.log", kLog), f.write("r3", "100 100.001 0 0 0 0 0 0\n")), &out, &err));
  STRCMP_CONTAINS("every matched relation has both ends on the same scan", err.c_str());
}

TEST(CarmenNothingMeasured, PairsWithoutAnyEstimateExitNonZeroCountedByCause) {
  Files f("noest");
  std::string out, err;
  // The query scan at 102 s has no return: no method can align it.
  const int rc =
      run_cli(eval_args(f.write("l.log", kLog), f.write("r", "100 102 0 0 0 0 0 0\n")), &out, &err);
  LONGS_EQUAL(1, rc);
  STRCMP_CONTAINS(
      "default: 1 pairs, success 0.0 % (0), 1 without estimate (1 fine pose: empty input), no pose "
      "from any pair",
      out.c_str());
  CHECK_TEXT(out.find("median 0.0") == std::string::npos, out.c_str());
  STRCMP_CONTAINS(
      "error: nothing measured: default gave no estimate for any of the 1 pairs (1 fine pose: "
      "empty input)",
      err.c_str());
}

TEST(CarmenNothingMeasured, StatisticsOverNoEstimateAreNullInJson) {
  const Stats s = describe({});
  CHECK_TRUE(std::isnan(s.median) && std::isnan(s.mean) && std::isnan(s.p95));
  MethodRun run;
  run.name = "default";
  run.outcomes.resize(2);
  run.outcomes[0].error = "fine pose: empty input";
  run.outcomes[1].error = "fine pose: empty input";
  run.summary = summarize(run.outcomes);
  STRCMP_EQUAL("2 fine pose: empty input", failure_counts(run).c_str());
  const std::string json = to_json({run});
  STRCMP_CONTAINS("\"trans_mm\": {\"median\": null, \"mean\": null, \"p95\": null}", json.c_str());
  STRCMP_CONTAINS("\"estimated\": 0", json.c_str());
}

TEST(CarmenNothingMeasured, OutOfRangeFineValuesAreRefusedBeforeTheRun) {
  EvalCommand c;
  std::string error;
  const std::vector<std::string> base = {"--log", "a", "--relations", "b", "--fine"};
  const char* const cases[][2] = {
      {"samples=0", "--fine: samples must be a whole number in [1, 1024], got '0'"},
      {"samples=2000", "--fine: samples must be a whole number in [1, 1024], got '2000'"},
      {"K=0", "--fine: K must be in (0, 1e+06], got '0'"},
      {"rho=-1", "--fine: rho must be in [0, 100], got '-1'"},
      {"max_iterations=65535", "--fine: max_iterations must be a whole number in [1, 1000], got '65535'"},
      {"e_theta_deg=400", "--fine: e_theta_deg must be in [0, 180], got '400'"},
      {"default_d_threshold_mm=0", "--fine: default_d_threshold_mm must be in (0, 100000], got '0'"},
      {"bogus=1", "--fine: unknown key 'bogus'"},
  };
  for (const auto& tc : cases) {
    std::vector<std::string> args = base;
    args.push_back(tc[0]);
    CHECK_FALSE_TEXT(parse_eval_args(args, &c, &error), tc[0]);
    STRCMP_EQUAL(tc[1], error.c_str());
  }
  std::vector<std::string> args = base;
  args.push_back("max_iterations=1000,samples=1024,K=1e6");
  CHECK_TRUE_TEXT(parse_eval_args(args, &c, &error), error.c_str());  // the documented maxima are accepted
  LONGS_EQUAL(1000, c.fine.max_iterations);
}

TEST(CarmenNothingMeasured, HugeOrNegativeCommandLineValuesAreRefused) {
  EvalCommand c;
  std::string error;
  auto refused = [&](const char* flag, const char* value) {
    return !parse_eval_args({"--log", "a", "--relations", "b", flag, value}, &c, &error);
  };
  CHECK_TRUE(refused("--sigma", "1e300,100,5"));
  STRCMP_CONTAINS("--sigma: X_MM,Y_MM must be numbers in [0, 10000] and DEG in [0, 180]", error.c_str());
  CHECK_TRUE(refused("--sigma", "100,100,500"));
  CHECK_TRUE(refused("--time-offset", "1e300"));
  STRCMP_CONTAINS("--time-offset: '1e300' is outside [-1e+10, 1e+10]", error.c_str());
  CHECK_TRUE(refused("--match-tolerance", "-1"));
  CHECK_TRUE(refused("--max-range", "0"));
  CHECK_TRUE(refused("--max-range", "1e9"));
  CHECK_TRUE(refused("--max-pairs", "99999999999"));
  CHECK_TRUE(refused("--seed", "-3"));
  const std::string long_value(5000, '9');
  CHECK_TRUE(refused("--time-offset", long_value.c_str()));
  CHECK_TEXT(error.size() < 120, error.c_str());  // not echoed whole
}

TEST(CarmenNothingMeasured, AFailedWriteOfTheResultsIsANonZeroExit) {
  Files f("full");
  std::string out, err;
  std::vector<std::string> args = eval_args(f.write("l.log", kLog), f.write("r", "100 101 0 0 0 0 0 0\n"));
  args.push_back("--json");
  args.push_back("/dev/full");
  LONGS_EQUAL(1, run_cli(args, &out, &err));
  STRCMP_CONTAINS("error: cannot write /dev/full", err.c_str());
  args.back() = f.dir + "/r.json";  // the same run with a writable file succeeds
  LONGS_EQUAL_TEXT(0, run_cli(args, &out, &err), err.c_str());
}
