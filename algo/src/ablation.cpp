// ablate() (ablation.h).
#include "hybridloc/algo/ablation.h"

#include <cstring>

namespace hybridloc::algo {

bool ablate(const char* name, LocalizerConfig* config) {
  if (name == nullptr || config == nullptr) return false;
  if (std::strcmp(name, "object_evidence") == 0) {
    config->object_evidence = 0.0f;
  } else if (std::strcmp(name, "object_choice") == 0) {
    config->object_choice = false;
  } else if (std::strcmp(name, "seed_handoff") == 0) {
    config->seed_handoff = false;
  } else if (std::strcmp(name, "one_place") == 0) {
    config->fine.one_place = false;
  } else if (std::strcmp(name, "look_alike") == 0) {
    config->look_alike_check = false;
  } else if (std::strcmp(name, "twins") == 0) {
    config->twin_check = false;
  } else if (std::strcmp(name, "conflict") == 0) {
    config->conflict_check = false;
  } else if (std::strcmp(name, "object_pose") == 0) {
    config->object_pose_check = false;
  } else if (std::strcmp(name, "region_handoff") == 0) {
    config->region_handoff = false;
  } else if (std::strcmp(name, "local_search") == 0) {
    config->local_search = false;
  } else if (std::strcmp(name, "laser_guess") == 0) {
    config->laser_guess = false;
  } else if (std::strcmp(name, "unseen") == 0) {
    config->unseen_check = false;
  } else {
    return false;
  }
  return true;
}

}  // namespace hybridloc::algo
