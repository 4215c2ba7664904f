#include "palace/drivers/camera_device.hpp"

namespace palace::drivers {

const char* TriggerModeName(TriggerMode mode) {
  switch (mode) {
    case TriggerMode::kFreeRun:
      return "free";
    case TriggerMode::kSoftware:
      return "software";
    case TriggerMode::kHardware:
      return "hardware";
  }
  return "?";
}

Expected<TriggerMode> ParseTriggerMode(const std::string& name) {
  for (TriggerMode m : {TriggerMode::kFreeRun, TriggerMode::kSoftware, TriggerMode::kHardware})
    if (name == TriggerModeName(m)) return m;
  return MakeError(ErrorCode::kInvalidArgument,
                   "trigger '" + name + "' is not one of software, hardware, free");
}

}  // namespace palace::drivers
