// The V4L2 backend (/dev/videoN): VIDIOC_QUERYCAP (capture and streaming required), the
// format chosen from VIDIOC_ENUM_FMT (v4l2_logic.hpp) at the configured size (S_FMT; the
// driver may round it, and the size it gives is the one used), the frame rate (S_PARM, where
// the driver takes it), n_buffers mmap buffers (REQBUFS, QUERYBUF, mmap), QBUF / DQBUF with
// poll timeouts, stamps from the driver's CLOCK_MONOTONIC timestamps (others refused), and
// sequence gaps counted as dropped. Free-run only: V4L2 has no trigger. Built, but this
// machine has no video device: only its logic (v4l2_logic.hpp) is tested here.
#pragma once

#include <memory>

#include "palace/drivers/camera_device.hpp"

namespace palace::drivers {

class V4l2Camera final : public CameraDevice {
 public:
  static Expected<std::unique_ptr<V4l2Camera>> Open(const CameraConfig& config);
  ~V4l2Camera() override;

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
  explicit V4l2Camera(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> m_impl;
};

}  // namespace palace::drivers
