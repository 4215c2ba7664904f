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

void TakeGray8(const FrameHeader& header, const std::uint8_t* data, std::size_t size,
               GrabbedFrame* frame, std::vector<std::uint8_t>* gray8) {
  auto layout = ValidateFrame(header, data, size);
  if (!layout) {
    frame->status = FrameStatus::kOther;
    return;
  }
  gray8->resize(static_cast<std::size_t>(layout->width) * static_cast<std::size_t>(layout->height));
  CopyGray8(*layout, data, gray8->data());
  frame->width = layout->width;
  frame->height = layout->height;
}

}  // namespace palace::drivers
