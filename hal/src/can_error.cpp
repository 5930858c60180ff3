#include "hybridloc/hal/can_error.h"

namespace hybridloc::hal {

Result<CanErrorInfo> decode_can_error(const CanFrame& frame) {
  if (!frame.error) return Status::kInvalidArgument;
  CanErrorInfo e;
  e.class_bits = frame.id & kCanErrMask;
  e.bus_off = (e.class_bits & kCanErrClassBusOff) != 0;
  e.restarted = (e.class_bits & kCanErrClassRestarted) != 0;
  if ((e.class_bits & kCanErrClassController) != 0 && frame.dlc >= 2) e.controller = frame.data[1];
  e.rx_overflow = (e.controller & kCanErrCtrlRxOverflow) != 0;
  e.tx_overflow = (e.controller & kCanErrCtrlTxOverflow) != 0;
  e.warning = (e.controller & (kCanErrCtrlRxWarning | kCanErrCtrlTxWarning)) != 0;
  e.passive = (e.controller & (kCanErrCtrlRxPassive | kCanErrCtrlTxPassive)) != 0;
  return e;
}

}  // namespace hybridloc::hal
