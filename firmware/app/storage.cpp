// The firmware program's static storage (see storage.h).
#include "storage.h"

namespace hybridloc::firmware {
namespace {
FirmwareStorage g_storage;
}  // namespace

FirmwareStorage& storage() {
  return g_storage;
}

}  // namespace hybridloc::firmware
