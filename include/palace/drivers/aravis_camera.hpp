// The Aravis backend (GigE Vision and USB3 Vision cameras; Aravis 0.8, a private dependency of
// palace::camera_io, so that this header names none of its types): the camera opened by id,
// set to the pixel format, region, exposure, gain, rate and trigger of its CameraConfig; a pool
// of n_buffers stream buffers allocated once; frames popped with a bounded wait, their
// status, block id gaps and the stream's underruns counted; a camera whose control channel is
// lost (heartbeat) or that stalls is closed and reopened by Reconnect.
#pragma once

#include <memory>

#include "palace/drivers/camera_device.hpp"

namespace palace::drivers {

class AravisCamera final : public CameraDevice {
 public:
  // Opens and configures the camera (not started). An error names the id and the feature
  // refused (a pixel format, region or auto mode the camera lacks).
  static Expected<std::unique_ptr<AravisCamera>> Open(const CameraConfig& config);
  ~AravisCamera() override;

  Status Start() override;
  void Stop() override;
  Expected<bool> Grab(int timeout_ms, GrabbedFrame* frame,
                      std::vector<std::uint8_t>* gray8) override;
  Status Trigger() override;
  Status Reconnect() override;
  bool connected() const override;
  const std::string& name() const override;
  const CameraDeviceCounts& counts() const override;

  struct Impl;

 private:
  explicit AravisCamera(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> m_impl;
};

}  // namespace palace::drivers
