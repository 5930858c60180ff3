// The mapper, in the simulator: its walk through the world records what the robot's sensors give
// (mapper_walk.h), and the map is built from that recording alone (the mapping layer, recording_map.h).
#include "hybridloc/sim/map_builder.h"

#include "hybridloc/sim/mapper_walk.h"
#include "hybridloc/mapping/recording_map.h"

namespace hybridloc::sim {

Status build_map(const Simulator& sim, const MapBuildOptions& options, algo::Map* map, MapBuildReport* report,
                 mapping::Recording* recording_out) {
  if (map == nullptr) return Status::kInvalidArgument;
  map->clear();
  if (report != nullptr) *report = MapBuildReport{};
  MapperWalkOptions walk;
  walk.seed = options.seed;
  walk.rendered = options.rendered;
  walk.draw_regions = options.draw_regions;
  walk.station_reach_mm = options.station_reach_mm;
  mapping::Recording rec;
  MapperWalkReport walked;
  const Status recorded = record_mapping(sim, walk, &rec, &walked);
  if (recorded != Status::kOk) {
    if (report != nullptr)
      report->failure = walked.failure.empty() ? status_message(recorded) : walked.failure;
    return recorded;
  }
  mapping::RecordingMapOptions build;
  build.seed = options.seed;
  build.landmark_min_features = options.landmark_min_features;
  const Status built = mapping::build_map_from_recording(rec, build, map, report);
  if (report != nullptr) report->path_mm = walked.path_mm;
  if (recording_out != nullptr) *recording_out = std::move(rec);
  return built;
}

}  // namespace hybridloc::sim
