// Recording files (the mapping layer): arbitrary bytes parse or are refused with a short "line N: message"; a
// parsed recording holds no scan or region beyond the localizer's capacities, and its formatted text
// parses back and formats to the same text.
#include <string>

#include "fuzz_util.h"
#include "hybridloc/algo/config.h"
#include "hybridloc/mapping/recording_file.h"

using namespace hybridloc;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  mapping::Recording r;
  std::string error;
  if (!mapping::parse_recording(text, &r, &error)) {
    fuzz::require(error.rfind("line ", 0) == 0);
    fuzz::require(error.size() < 600);  // never an echo of a long input
    return 0;
  }
  fuzz::require(error.empty());
  for (const mapping::RecordedScan& s : r.scans) fuzz::require(s.points_mm.size() <= algo::kMaxScanPoints);
  for (const mapping::RecordedNode& n : r.nodes) {
    fuzz::require(n.scan < r.scans.size());
    fuzz::require(n.region_mm.empty() ||
                  (n.region_mm.size() >= 3 && n.region_mm.size() <= algo::kMaxRegionVertices));
    for (const mapping::RecordedFeature& f : n.features) fuzz::require(f.view < n.views.size());
    for (const mapping::RecordedView& v : n.views) fuzz::require(mapping::scan_of(n, v) < r.scans.size());
  }
  const std::string once = mapping::format_recording(r);
  mapping::Recording again;
  std::string again_error;
  fuzz::require(mapping::parse_recording(once, &again, &again_error));
  fuzz::require(mapping::format_recording(again) == once);
  return 0;
}
