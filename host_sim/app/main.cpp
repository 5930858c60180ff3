// hybridloc-sim: the host simulation's command line.
//   hybridloc-sim experiments [--world FILE] [--seed N] [--positions N] [--fine paper|default]
//                             [--camera rendered|features] [--textures DIR] [--eigenspace FILE] --out DIR
//   hybridloc-sim render ... --left OUT.png [--right OUT.png]   (render_command.h)
//   hybridloc-sim poses [--world FILE] --count N --seed S          (poses_command.h)
//   hybridloc-sim generate --kind apartment|office --seed N [--people N] --out FILE   (generate_command.h)
//   hybridloc-sim record (--world FILE | --builtin home) --out FILE ...            (record_command.h)
//   hybridloc-sim walk (--world FILE | --builtin home) --out walk.jsonl ...          (walk_command.h)
//   hybridloc-sim label-truth (--world FILE | --builtin home) --recording walk.mcap --out labels.json
//                                                                      (label_truth_command.h)
//   hybridloc-sim [COMMAND] --help | -h | --version    (usage / version on stdout, exit 0)
// --camera: rendered (default) renders the stereo images and extracts PCA-SIFT features with stereo
// depth; features is the idealized feature-level camera (fast).
#include <cstdlib>
#include <iostream>
#include <string>

#include "hybridloc/algo/ablation.h"
#include "hybridloc/algo/map_image.h"
#include "hybridloc/algo/place_answer.h"
#include "hybridloc/base/program_options.h"
#include "hybridloc/sim/experiments.h"
#include "poses_command.h"
#include "generate_command.h"
#include "label_truth_command.h"
#include "record_command.h"
#include "render_command.h"
#include "walk_command.h"

namespace {

void print_usage(std::ostream& os) {
  os << "usage: hybridloc-sim experiments [--world FILE] [--seed N] [--positions N] "
        "[--fine paper|default] [--fine-ablate NAME]... [--static-scenes] [--no-stations] [--camera "
        "rendered|features] "
        "[--textures DIR] [--eigenspace FILE] "
        "--out DIR\n"
        "       hybridloc-sim render [--world FILE] [--textures DIR] --x-mm X --y-mm Y --theta-deg T "
        "[--direction K] [--seed N] --left OUT.png [--right OUT.png]\n"
        "       hybridloc-sim poses [--world FILE] --count N --seed S\n"
        "       hybridloc-sim ablations   (the --fine-ablate names, with what each switches off)\n"
        "       hybridloc-sim steps       (the post-filter table, as docs/fine_pose.md shows it)\n"
        "       hybridloc-sim generate --kind apartment|office --seed N [--people N] --out FILE\n"
        "       hybridloc-sim record (--world FILE | --builtin home) --out FILE [--seed N] [--camera "
        "rendered|features] [--textures DIR] [--eigenspace FILE] [--no-regions] [--no-stations]\n"
        "       hybridloc-sim walk (--world FILE | --builtin home) --out walk.jsonl [--seed N] [--path "
        "walk.mcap] [--no-stations]\n"
        "       hybridloc-sim label-truth (--world FILE | --builtin home) --recording walk.mcap --out "
        "labels.json [--seed N]\n"
        "       hybridloc-sim [COMMAND] --help | -h | --version\n"
        "--fine-ablate names (hybridloc-sim ablations says what each switches off):\n ";
  for (std::size_t k = 0; k < hybridloc::algo::ablation_count(); ++k)
    os << " " << hybridloc::algo::ablation_at(k).name;
  os << "\n";
}

int usage(const char* why) {
  if (why != nullptr) std::cerr << "hybridloc-sim: " << why << "\n";
  print_usage(std::cerr);
  return 2;
}

bool parse_u64(const std::string& s, std::uint64_t* v) {
  if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || s.size() > 18) return false;
  *v = std::stoull(s);
  return true;
}

// The post-filter table (algo/post_filter.h) as the Markdown table of docs/fine_pose.md.
int print_post_filter_steps() {
  using namespace hybridloc::algo;
  std::cout << "| step | kind | default | looks at | when it fires / off |\n|---|---|---|---|---|\n";
  static const LocalizationResult laser_alone = [] {
    LocalizationResult r;
    r.fallback = Fallback::kNoFeatures;
    return r;
  }();
  for (const PostFilterStep& s : kPostFilterSteps) {
    const bool veto = s.kind == StepKind::kVeto;
    std::string scope;
    if (s.scope & kScopeObjects) scope += "objects' answers";
    if (s.scope & kScopeLaserOnly) scope += std::string(scope.empty() ? "" : ", ") + "laser-only answers";
    if (s.scope & kScopeNoCandidates) scope += "nothing recognized";
    if (s.scope & kScopeConverged) scope += "; converged";
    if (s.scope & kScopeDefaultVariant) scope += "; default variant";
    const char* by_default = s.by_default == StepDefault::kAlways ? "always"
                             : s.by_default == StepDefault::kOn   ? "on"
                                                                  : "off";
    std::cout << "| `" << s.name << "` | " << (veto ? "veto" : "refiner") << " | " << by_default << " | "
              << scope << " | ";
    if (veto) std::cout << place_answer_name(s.answer) << ": " << s.reason_text(laser_alone);
    if (veto && s.by_default != StepDefault::kAlways) std::cout << "; off: ";
    if (!veto || s.by_default != StepDefault::kAlways) std::cout << s.when_off;
    std::cout << " |\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // --help, -h, --version anywhere (`hybridloc-sim record --help` too): on stdout, exit 0.
  const hybridloc::ProgramOption asked = hybridloc::find_program_option(argc, argv);
  if (asked == hybridloc::ProgramOption::kHelp) {
    print_usage(std::cout);
    return 0;
  }
  if (asked == hybridloc::ProgramOption::kVersion) {
    std::cout.flush();
    hybridloc::print_version(stdout, "hybridloc-sim", hybridloc::algo::kMapImageFormatVersion);
    return 0;
  }
  if (argc < 2) return usage(nullptr);
  const std::string cmd = argv[1];
  if (cmd == "render") return hybridloc::sim::run_render(argc - 2, argv + 2);
  if (cmd == "poses") return hybridloc::sim::run_poses(argc - 2, argv + 2);
  if (cmd == "generate") return hybridloc::sim::run_generate(argc - 2, argv + 2);
  if (cmd == "record") return hybridloc::sim::run_record(argc - 2, argv + 2);
  if (cmd == "walk") return hybridloc::sim::run_walk(argc - 2, argv + 2);
  if (cmd == "label-truth") return hybridloc::sim::run_label_truth(argc - 2, argv + 2);
  if (cmd == "steps") return print_post_filter_steps();
  if (cmd == "ablations") {  // the --fine-ablate names, one a line, with what switching each off leaves
    for (std::size_t k = 0; k < hybridloc::algo::ablation_count(); ++k) {
      const hybridloc::algo::AblationInfo info = hybridloc::algo::ablation_at(k);
      std::cout << info.name << "\t" << info.what << "\n";
    }
    return 0;
  }
  if (cmd != "experiments") return usage(("unknown command '" + cmd + "'").c_str());
  hybridloc::sim::ExperimentOptions opt;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string* out) {
      if (i + 1 >= argc) return false;
      *out = argv[++i];
      return true;
    };
    std::string v;
    if (a == "--world") {
      if (!value(&opt.world_path)) return usage("--world needs a file");
    } else if (a == "--seed") {
      if (!value(&v) || !parse_u64(v, &opt.seed)) return usage("--seed needs a non-negative integer");
    } else if (a == "--positions") {
      std::uint64_t n = 0;
      if (!value(&v) || !parse_u64(v, &n) || n == 0 || n > 100000)
        return usage("--positions needs 1..100000");
      opt.positions = static_cast<int>(n);
    } else if (a == "--fine") {
      if (!value(&v)) return usage("--fine needs paper or default");
      if (v == "paper")
        opt.variant = hybridloc::algo::FineVariant::kPaper;
      else if (v == "default")
        opt.variant = hybridloc::algo::FineVariant::kDefault;
      else
        return usage("--fine needs paper or default");
    } else if (a == "--static-scenes") {
      opt.scene_changes = false;
    } else if (a == "--no-stations") {
      opt.stations = false;
    } else if (a == "--fine-ablate") {
      hybridloc::algo::LocalizerConfig probe;
      if (!value(&v) || !hybridloc::algo::ablate(v.c_str(), &probe)) {
        std::string names;
        for (std::size_t k = 0; k < hybridloc::algo::ablation_count(); ++k)
          names += std::string(names.empty() ? "" : ", ") + hybridloc::algo::ablation_at(k).name;
        return usage(("--fine-ablate needs one of " + names).c_str());
      }
      opt.ablations.push_back(v);
    } else if (a == "--camera") {
      if (!value(&v)) return usage("--camera needs rendered or features");
      if (v == "rendered") {
        opt.camera = hybridloc::sim::CameraMode::kRendered;
      } else if (v == "features") {
        opt.camera = hybridloc::sim::CameraMode::kFeatures;
      } else {
        return usage("--camera needs rendered or features");
      }
    } else if (a == "--textures") {
      if (!value(&opt.textures_dir)) return usage("--textures needs a directory");
    } else if (a == "--eigenspace") {
      if (!value(&opt.eigenspace_path)) return usage("--eigenspace needs a file");
    } else if (a == "--out") {
      if (!value(&opt.out_dir)) return usage("--out needs a directory");
    } else {
      return usage(("unknown option '" + a + "'").c_str());
    }
  }
  if (opt.out_dir.empty()) return usage("--out DIR is required");
  std::string error;
  const bool ran = hybridloc::sim::run_experiments(opt, std::cout, &error);
  std::cout.flush();
  if (!ran) {
    std::cerr << "hybridloc-sim: " << error << "\n";
    return 1;
  }
  if (!std::cout) {
    std::cerr << "hybridloc-sim: cannot write the progress and the summary to standard output\n";
    return 1;
  }
  return 0;
}
