// A camera as palace_camera drives it, whatever the backend (Aravis: GigE Vision and USB3
// Vision, aravis_camera.hpp; V4L2, v4l2_camera.hpp): configured once, streamed, each frame
// handed over as its grey image with the device's own stamp and the host's arrival stamp, a
// lost camera detected and opened again. Every wait is bounded. Part of palace::camera_io,
// which holds the device I/O and links the backends' libraries privately.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "palace/core/expected.hpp"
#include "palace/core/time.hpp"
#include "palace/drivers/camera_frame.hpp"

namespace palace::drivers {

enum class TriggerMode {
  kFreeRun,   // the camera's own frame rate
  kSoftware,  // a trigger command per frame (palace_camera sends both cameras theirs)
  kHardware,  // an external line (Line0 / the rig's trigger cable) fires both exposures
};
const char* TriggerModeName(TriggerMode mode);
Expected<TriggerMode> ParseTriggerMode(const std::string& name);  // "free", "software", "hardware"

struct CameraConfig {
  std::string id;  // Aravis: device id ("Vendor-Model-Serial"), serial or IP; V4L2: /dev/videoN
  int roi_x = 0, roi_y = 0;
  int width = 0, height = 0;           // 0: the camera's current size
  std::string pixel_format = "Mono8";  // Aravis only; V4L2 chooses (v4l2_logic.hpp)
  std::optional<double> exposure_us;   // none: the camera's auto exposure
  std::optional<double> gain_db;       // none: the camera's auto gain
  bool keep_exposure = true;           // neither given on the command line: leave as is
  bool keep_gain = true;
  double rate_hz = 10;  // free-run frame rate; the trigger rate otherwise
  TriggerMode trigger = TriggerMode::kSoftware;
  int n_buffers = 8;  // the stream's buffer pool
  // No frame for this long while frames are expected: the camera is lost (closed; Reconnect).
  double lost_after_s = 1.0;
};

// One frame, as the device gave it.
struct GrabbedFrame {
  std::uint64_t frame_id = 0;         // the device's counter (GigE block id, V4L2 sequence)
  std::uint64_t camera_ns = 0;        // the device's stamp (its clock; V4L2: CLOCK_MONOTONIC)
  bool camera_clock_is_host = false;  // V4L2: camera_ns is already on the host clock
  TimeUs host_arrival_us = 0;         // CLOCK_MONOTONIC when the frame's data arrived
  FrameStatus status = FrameStatus::kComplete;
  int width = 0, height = 0;         // of *gray8 when complete
  std::uint64_t dropped_before = 0;  // frames the counter skipped since the previous one
};

// A backend's received bytes as grey into *gray8 (resized: after start-up it keeps its size)
// and frame->width/height, when ValidateFrame takes the header; otherwise frame->status says
// the frame is unusable (kOther) and *gray8 is left as it is.
void TakeGray8(const FrameHeader& header, const std::uint8_t* data, std::size_t size,
               GrabbedFrame* frame, std::vector<std::uint8_t>* gray8);

struct CameraDeviceCounts {
  long received = 0;    // frames handed over (complete or not)
  long incomplete = 0;  // of those, not complete (never published)
  long dropped = 0;     // frames the device's counter skipped (never received)
  long underruns = 0;   // frames the stream had no free buffer for (Aravis; among dropped)
  long triggers = 0;    // software triggers sent
  long losses = 0;      // the camera lost (stalled, or its control channel gone)
  long reconnects = 0;  // opened again
};

class CameraDevice {
 public:
  virtual ~CameraDevice() = default;
  // Starts (or, after Stop, restarts) acquisition.
  virtual Status Start() = 0;
  virtual void Stop() = 0;
  // Waits at most timeout_ms for a frame. true: *frame filled and, when complete, its 8-bit
  // grey image in *gray8 (resized to width × height: nothing allocated once it has that size);
  // false: none came. An error when the camera is lost: it is closed, and Reconnect opens it.
  virtual Expected<bool> Grab(int timeout_ms, GrabbedFrame* frame,
                              std::vector<std::uint8_t>* gray8) = 0;
  // A software trigger (TriggerMode::kSoftware); an error when the camera does not take it.
  virtual Status Trigger() = 0;
  // Opens, configures and starts the camera again after a loss.
  virtual Status Reconnect() = 0;
  virtual bool connected() const = 0;
  // The camera's name as published (its serial or device id).
  virtual const std::string& name() const = 0;
  virtual const CameraDeviceCounts& counts() const = 0;
};

}  // namespace palace::drivers
