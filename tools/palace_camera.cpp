// palace_camera: the stereo cameras (Aravis: GigE Vision / USB3 Vision, or V4L2), publishing
// stereo_image_pair_t (PALACE_STEREO_IMAGES) stamped at exposure on the host clock, and a
// rate- and size-limited JPEG stream for the ground (docs/drivers.md).
#include <poll.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cli.hpp"
#include "cli_args.hpp"
#include "palace/bus/image_codec.hpp"
#include "palace/camera_control_t.hpp"
#include "palace/core/time.hpp"
#include "palace/drivers/aravis_camera.hpp"
#include "palace/drivers/camera_clock.hpp"
#include "palace/drivers/ground_stream.hpp"
#include "palace/drivers/stereo_pairing.hpp"
#include "palace/drivers/v4l2_camera.hpp"
#include "palace/msgs/decode.hpp"
#include "palace/msgs/lcm_url.hpp"
#include "palace/stereo_image_pair_t.hpp"

namespace {

using namespace palace;
using json = nlohmann::json;
using tools::Fail;

constexpr const char* kUsage =
    R"(usage: palace_camera --backend aravis|v4l2 --left ID --right ID --lcm URL [options]

The stereo cameras: both opened and set alike, each frame stamped at exposure on
CLOCK_MONOTONIC (the camera's own timestamp mapped to the host clock by a lower-envelope fit of
its arrivals; V4L2: the driver's monotonic stamp), left and right paired by stamp, and each
pair published as stereo_image_pair_t. Frames incomplete or dropped are counted, and a pair
that holds one is never published. A lost camera is opened again. Optionally a JPEG stream of
both images for the ground, at most --ground-rate Hz and --ground-max-bytes a message.

  --backend NAME       aravis (GigE Vision, USB3 Vision) or v4l2 (/dev/videoN)
  --left ID, --right ID  Aravis: device id, serial or IP address; V4L2: /dev/videoN
  --lcm URL            the bus (udpm:// with ttl=0, tcpq:// to localhost, memq://, file://)
  --channel NAME       (default PALACE_STEREO_IMAGES)
  --control-channel NAME  camera_control_t streaming on / off (default PALACE_CAMERA_CONTROL)
  --width N --height N   image size (default: the camera's); --roi X,Y,W,H sets offset too
  --pixel-format NAME  Aravis pixel format (default Mono8; Mono16 published as its high byte)
  --exposure-us N|auto  (default: as the camera is)   --gain DB|auto (default: as it is)
  --rate HZ            frames per second (default 10): the trigger rate, or free-run rate
  --trigger MODE       software (Aravis's default: both triggered at once), hardware (Line0,
                       the rig's trigger line), free (V4L2's only mode: unsynchronised)
  --tolerance-us N     the largest |left − right| stamp of a pair (default: 0.4 of the
                       frame period, so never a frame of the next trigger)
  --latency-us N       known delay from the camera's stamp to the host's arrival stamp that
                       the clock fit cannot see (default 0)
  --buffers N          stream buffers per camera (default 8)
  --lost-after S       no frame for S seconds while frames are due: camera lost (default 1)
  --encoding NAME      gray8 (default), png or jpeg     --jpeg-quality Q (default 90)
  --ground-channel NAME  the ground stream's channel (PALACE_STEREO_IMAGES_JPEG); the stream
                       is on when this or --ground-rate is given
  --ground-rate HZ     (default 1)   --ground-max-bytes N (default 30000)
  --ground-quality Q   the highest JPEG quality (default 60); lowered, then the scale
                       halved, until a message fits
  --stamp-truth CLOCK  monotonic or realtime: the cameras' clock is this host's (a simulated
                       camera), so each mapped stamp's error is measured and counted
  --duration S         stop after S seconds (default: run until SIGINT or SIGTERM)
  --pairs N            stop after N pairs published
  --counts FILE        write the counts as JSON when stopping (they go to stdout too)
  -q, --quiet          no messages on stderr
  -h, --help
Exit status: 0 stopped as asked, 1 a camera or the bus could not be opened, or 2 s or more
without a single pair published (and no camera control heard), 2 bad command line.
)";

volatile std::sig_atomic_t g_stop = 0;
void OnCameraSignal(int) {
  g_stop = 1;
}

enum class StampTruth { kNone, kMonotonic, kRealtime };

struct CameraCommand {
  std::string backend;
  drivers::CameraConfig camera[2];
  std::string url, channel = "PALACE_STEREO_IMAGES", control_channel = "PALACE_CAMERA_CONTROL";
  bus::ImageEncoding encoding = bus::ImageEncoding::kGray8;
  int jpeg_quality = 90;
  bool ground = false;
  std::string ground_channel = "PALACE_STEREO_IMAGES_JPEG";
  drivers::GroundStreamOptions ground_options;
  drivers::StereoPairingOptions pairing;
  drivers::CameraClockOptions clock;
  StampTruth truth = StampTruth::kNone;
  double duration_s = 0;
  long max_pairs = 0;
  std::string counts_path;
  bool quiet = false;
};

// "auto" (the camera's own control) or a number in [lo, hi].
int ParseAutoOrNumber(const tools::CliArgs& args, const std::string& name, double lo, double hi,
                      std::optional<double>* value, bool* keep) {
  if (!args.Has(name)) return tools::kExitOk;
  *keep = false;
  if (args.Get(name) == "auto") {
    value->reset();
    return tools::kExitOk;
  }
  auto v = args.Number(name, 0, lo, hi);
  if (!v) return Fail(v.error().message + " (or auto)", 2);
  *value = *v;
  return tools::kExitOk;
}

int ParseCameraSettings(const tools::CliArgs& args, drivers::CameraConfig* c) {
  auto width = args.Number("width", 0, 1, drivers::kMaxFrameSidePx);
  auto height = args.Number("height", 0, 1, drivers::kMaxFrameSidePx);
  auto rate = args.Number("rate", 10, 0.1, 1000);
  auto buffers = args.Number("buffers", 8, 2, 32);
  auto lost = args.Number("lost-after", 1, 0.05, 60);
  for (const auto* e : {&width, &height, &rate, &buffers, &lost})
    if (!*e) return Fail(e->error().message, 2);
  c->width = static_cast<int>(*width);
  c->height = static_cast<int>(*height);
  if (args.Has("roi")) {
    auto roi = args.Numbers("roi", 4);
    if (!roi) return Fail(roi.error().message, 2);
    for (const double v : *roi)
      if (v < 0 || v > drivers::kMaxFrameSidePx || v != static_cast<int>(v))
        return Fail("--roi: offsets and sizes are whole pixels in 0 .. 16384", 2);
    c->roi_x = static_cast<int>((*roi)[0]);
    c->roi_y = static_cast<int>((*roi)[1]);
    c->width = static_cast<int>((*roi)[2]);
    c->height = static_cast<int>((*roi)[3]);
    if (c->width < 1 || c->height < 1) return Fail("--roi: width and height must be ≥ 1", 2);
  }
  if ((c->width > 0) != (c->height > 0)) return Fail("--width and --height go together", 2);
  c->rate_hz = *rate;
  c->n_buffers = static_cast<int>(*buffers);
  c->lost_after_s = *lost;
  if (args.Has("pixel-format")) c->pixel_format = args.Get("pixel-format");
  if (args.Has("trigger")) {
    auto t = drivers::ParseTriggerMode(args.Get("trigger"));
    if (!t) return Fail("--trigger: " + t.error().message, 2);
    c->trigger = *t;
  }
  if (const int code =
          ParseAutoOrNumber(args, "exposure-us", 1, 1e7, &c->exposure_us, &c->keep_exposure))
    return code;
  return ParseAutoOrNumber(args, "gain", -100, 100, &c->gain_db, &c->keep_gain);
}

int ParseOutput(const tools::CliArgs& args, CameraCommand* c) {
  if (args.Has("channel")) c->channel = args.Get("channel");
  if (args.Has("control-channel")) c->control_channel = args.Get("control-channel");
  if (args.Has("encoding")) {
    auto e = bus::ParseImageEncoding(args.Get("encoding"));
    if (!e) return Fail("--encoding: " + e.error().message, 2);
    c->encoding = *e;
  }
  auto quality = args.Number("jpeg-quality", 90, 1, 100);
  auto g_rate = args.Number("ground-rate", 1, 0.01, 100);
  auto g_bytes = args.Number("ground-max-bytes", 30000, 256, 1e8);
  auto g_quality = args.Number("ground-quality", 60, 10, 100);
  auto tolerance = args.Number("tolerance-us", 0.4e6 / c->camera[0].rate_hz, 0, 1e7);
  auto latency = args.Number("latency-us", 0, 0, 1e7);
  auto duration = args.Number("duration", 0, 0, 1e7);
  auto pairs = args.Number("pairs", 0, 0, 1e12);
  for (const auto* e :
       {&quality, &g_rate, &g_bytes, &g_quality, &tolerance, &latency, &duration, &pairs})
    if (!*e) return Fail(e->error().message, 2);
  c->jpeg_quality = static_cast<int>(*quality);
  c->ground = args.Has("ground-channel") || args.Has("ground-rate");
  if (args.Has("ground-channel")) c->ground_channel = args.Get("ground-channel");
  c->ground_options.rate_hz = *g_rate;
  c->ground_options.max_bytes = static_cast<std::size_t>(*g_bytes);
  c->ground_options.quality = static_cast<int>(*g_quality);
  c->ground_options.min_quality = 10;
  c->pairing.tolerance_us = static_cast<TimeUs>(*tolerance);
  c->clock.latency_us = static_cast<TimeUs>(*latency);
  c->duration_s = *duration;
  c->max_pairs = static_cast<long>(*pairs);
  if (args.Has("stamp-truth")) {
    const std::string t = args.Get("stamp-truth");
    if (t != "monotonic" && t != "realtime")
      return Fail("--stamp-truth must be monotonic or realtime, got '" + t + "'", 2);
    c->truth = t == "monotonic" ? StampTruth::kMonotonic : StampTruth::kRealtime;
  }
  c->counts_path = args.Get("counts");
  c->quiet = args.Has("quiet");
  return tools::kExitOk;
}

int ParseCommand(const tools::CliArgs& args, CameraCommand* c) {
  for (const char* required : {"backend", "left", "right", "lcm"})
    if (!args.Has(required)) return Fail(std::string("--") + required + " is required", 2);
  c->backend = args.Get("backend");
  if (c->backend != "aravis" && c->backend != "v4l2")
    return Fail("--backend must be aravis or v4l2, got '" + c->backend + "'", 2);
  c->url = args.Get("lcm");
  if (const std::string problem = msgs::LcmUrlProblem(c->url); !problem.empty())
    return Fail("--lcm: " + problem, 2);
  if (const int code = ParseCameraSettings(args, &c->camera[0])) return code;
  // V4L2 has no trigger: its cameras run free unless told otherwise (which is refused below).
  if (c->backend == "v4l2" && !args.Has("trigger"))
    c->camera[0].trigger = drivers::TriggerMode::kFreeRun;
  c->camera[1] = c->camera[0];
  c->camera[0].id = args.Get("left");
  c->camera[1].id = args.Get("right");
  if (c->camera[0].id == c->camera[1].id) return Fail("--left and --right are the same camera", 2);
  if (c->backend == "v4l2" && c->camera[0].trigger != drivers::TriggerMode::kFreeRun)
    return Fail("--backend v4l2 runs free: give --trigger free (and a --tolerance-us)", 2);
  if (const int code = ParseOutput(args, c)) return code;
  c->pairing.depth = c->camera[0].n_buffers;
  if (auto p = drivers::StereoPairer::Create(c->pairing); !p) return Fail(p.error(), 2);
  if (auto g = drivers::GroundStreamPolicy::Create(c->ground_options); !g)
    return Fail(g.error(), 2);
  return tools::kExitOk;
}

Expected<std::unique_ptr<drivers::CameraDevice>> OpenCamera(const std::string& backend,
                                                            const drivers::CameraConfig& config) {
  if (backend == "aravis") {
    auto c = drivers::AravisCamera::Open(config);
    if (!c) return c.error();
    return std::unique_ptr<drivers::CameraDevice>(std::move(*c));
  }
  auto c = drivers::V4l2Camera::Open(config);
  if (!c) return c.error();
  return std::unique_ptr<drivers::CameraDevice>(std::move(*c));
}

TimeUs RealtimeMinusMonotonicUs() {
  return WallClockNowUs() - MonotonicNowUs();
}

// One camera's loss and its way back.
struct ReconnectRecord {
  int side = 0;
  TimeUs last_frame_us = 0, lost_us = 0, reopened_us = 0, first_frame_us = 0;
  long attempts = 0;
};

// The frames of one camera: slots for the images waiting to be paired, the clock fit.
struct CameraSide {
  std::unique_ptr<drivers::CameraDevice> device;
  std::vector<std::vector<std::uint8_t>> slots;
  std::vector<cv::Size> sizes;   // of each slot's image
  std::vector<TimeUs> truth_us;  // with --stamp-truth: each slot's camera stamp, host clock
  std::vector<int> free_slots;
  std::optional<drivers::CameraClock> clock;
  drivers::RunningStatsUs truth_error, truth_latency;  // with --stamp-truth
  long unstamped = 0;  // incomplete frames without a camera stamp (not paired)
  TimeUs last_frame_us = 0, retry_us = 0;
  int open_record = -1;  // index of the ReconnectRecord still waiting for a first frame
};

class CameraRig {
 public:
  CameraRig(const CameraCommand& c, lcm::LCM* lcm, drivers::StereoPairer pairer,
            drivers::GroundStreamPolicy ground)
      : m_c(c), m_lcm(lcm), m_pairer(std::move(pairer)), m_ground(std::move(ground)) {}
  Status Open();
  void Run();
  json CountsJson(double wall_s) const;
  // Raw, decoded by msgs::DecodeMessage: LCM's typed decode throws on a hostile string length
  // (docs/fuzzing.md), which would end the capture.
  void OnControl(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    palace::camera_control_t m;
    if (!msgs::DecodeMessage(rbuf->data, rbuf->data_size, &m)) return;
    m_want_streaming = m.streaming;
    ++m_control_messages;
  }

 private:
  void Step(TimeUs now_us);
  void SetStreaming(bool on);
  void PollCamera(int side, int timeout_ms, TimeUs now_us);
  void TryReconnect(int side, TimeUs now_us);
  void TakeFrame(int side, int slot, const drivers::GrabbedFrame& frame);
  void Publish(const drivers::StereoPair& pair);
  void PublishGround(const cv::Mat& left, const cv::Mat& right, TimeUs t_us);
  void Release();
  cv::Mat SlotMat(int slot);
  std::vector<std::uint8_t>& Image(int slot) {
    const int per_side = m_c.pairing.depth + 1;
    return m_side[slot / per_side].slots[static_cast<std::size_t>(slot % per_side)];
  }
  const CameraCommand& m_c;
  lcm::LCM* m_lcm;
  drivers::StereoPairer m_pairer;
  drivers::GroundStreamPolicy m_ground;
  CameraSide m_side[2];
  std::vector<drivers::StereoPair> m_pairs;
  std::vector<int> m_released;
  std::vector<ReconnectRecord> m_reconnects;
  palace::stereo_image_pair_t m_msg, m_ground_msg;
  cv::Mat m_ground_left, m_ground_right;
  std::vector<std::uint8_t> m_discard;  // a frame's image when no slot is free
  bool m_streaming = true, m_want_streaming = true;
  long m_control_messages = 0, m_published = 0, m_publish_errors = 0, m_slot_overruns = 0;
  std::size_t m_ground_bytes_max = 0;
  drivers::RunningStatsUs m_truth_skew;  // with --stamp-truth: |skew| of the cameras' stamps
  TimeUs m_next_trigger_us = 0;
};

Status CameraRig::Open() {
  for (int s = 0; s < 2; ++s) {
    CameraSide& side = m_side[s];
    auto device = OpenCamera(m_c.backend, m_c.camera[s]);
    if (!device) return device.error();
    side.device = std::move(*device);
    auto clock = drivers::CameraClock::Create(m_c.clock);
    if (!clock) return clock.error();
    side.clock.emplace(std::move(*clock));
    // The pairer holds at most depth frames a side; one more is being grabbed into. Slot
    // numbers are the rig's: side s has s × (depth + 1) … (s + 1) × (depth + 1) − 1.
    const int per_side = m_c.pairing.depth + 1;
    side.slots.resize(static_cast<std::size_t>(per_side));
    side.sizes.resize(static_cast<std::size_t>(per_side));
    side.truth_us.resize(static_cast<std::size_t>(per_side));
    for (int i = per_side - 1; i >= 0; --i)
      side.free_slots.push_back(s * per_side + i);
  }
  m_pairs.reserve(8);
  m_released.reserve(static_cast<std::size_t>(4 * m_c.pairing.depth + 8));
  for (CameraSide& side : m_side) {
    PALACE_RETURN_IF_ERROR(side.device->Start());
    side.last_frame_us = MonotonicNowUs();
  }
  m_msg.left_camera_id = m_side[0].device->name();
  m_msg.right_camera_id = m_side[1].device->name();
  m_ground_msg.left_camera_id = m_msg.left_camera_id;
  m_ground_msg.right_camera_id = m_msg.right_camera_id;
  return Status::Ok();
}

void CameraRig::SetStreaming(bool on) {
  m_streaming = on;
  for (CameraSide& side : m_side) {
    if (!side.device->connected()) continue;
    if (on) {
      if (Status st = side.device->Start(); !st && !m_c.quiet)
        std::cerr << "palace_camera: " << st.error().message << "\n";
      side.last_frame_us = MonotonicNowUs();
    } else {
      side.device->Stop();
    }
  }
  if (!m_c.quiet) std::cerr << "palace_camera: streaming " << (on ? "on" : "off") << "\n";
}

void CameraRig::TryReconnect(int s, TimeUs now_us) {
  CameraSide& side = m_side[s];
  if (now_us < side.retry_us) return;
  ReconnectRecord& r = m_reconnects[static_cast<std::size_t>(side.open_record)];
  // Cheap while an attempt is under way (the device looks on a thread of its own): asked
  // every 0.1 s, so that a camera back is streaming within about that.
  if (Status st = side.device->Reconnect(); !st) {
    if (st.error().code != ErrorCode::kTimeout) ++r.attempts;  // an attempt that failed
    side.retry_us = MonotonicNowUs() + SecondsToUs(0.1);
    return;
  }
  ++r.attempts;
  r.reopened_us = MonotonicNowUs();
  side.clock->Reset();  // a new connection: the camera's clock may have restarted
  side.last_frame_us = r.reopened_us;
  if (!m_streaming) side.device->Stop();
  if (!m_c.quiet)
    std::cerr << "palace_camera: camera " << side.device->name() << " reconnected after "
              << UsToSeconds(r.reopened_us - r.lost_us) << " s\n";
}

void CameraRig::PollCamera(int s, int timeout_ms, TimeUs now_us) {
  CameraSide& side = m_side[s];
  if (!side.device->connected()) {
    TryReconnect(s, now_us);
    return;
  }
  for (int n = 0; n < 8; ++n, timeout_ms = 0) {  // drain what has come, bounded
    int slot = -1;
    if (!side.free_slots.empty()) {
      slot = side.free_slots.back();
      side.free_slots.pop_back();
    }
    std::vector<std::uint8_t>* image = slot >= 0 ? &Image(slot) : &m_discard;
    drivers::GrabbedFrame frame;
    Expected<bool> got = side.device->Grab(timeout_ms, &frame, image);
    if (!got || !*got) {
      if (slot >= 0) side.free_slots.push_back(slot);
      if (!got) {
        if (!m_c.quiet) std::cerr << "palace_camera: " << got.error().message << "\n";
        ReconnectRecord r;
        r.side = s;
        r.last_frame_us = side.last_frame_us;
        r.lost_us = MonotonicNowUs();
        side.open_record = static_cast<int>(m_reconnects.size());
        m_reconnects.push_back(r);
        side.retry_us = r.lost_us;
      }
      return;
    }
    if (slot < 0) ++m_slot_overruns;  // cannot happen with depth + 1 slots: counted if it does
    TakeFrame(s, slot, frame);
  }
}

void CameraRig::TakeFrame(int s, int slot, const drivers::GrabbedFrame& frame) {
  CameraSide& side = m_side[s];
  side.last_frame_us = frame.host_arrival_us;
  if (side.open_record >= 0) {
    m_reconnects[static_cast<std::size_t>(side.open_record)].first_frame_us = MonotonicNowUs();
    side.open_record = -1;
  }
  if (frame.camera_ns == 0 || slot < 0) {  // no stamp to pair by (or nowhere to keep it)
    ++side.unstamped;
    if (slot >= 0) side.free_slots.push_back(slot);
    return;
  }
  TimeUs t_us = 0;
  if (frame.camera_clock_is_host) {
    t_us = static_cast<TimeUs>(frame.camera_ns / 1000);
  } else {
    t_us = side.clock->Add(frame.camera_ns, frame.host_arrival_us);
    if (m_c.truth != StampTruth::kNone) {
      // The simulated camera's stamp is this host's clock: the truth to measure against.
      TimeUs truth_us = static_cast<TimeUs>(frame.camera_ns / 1000);
      if (m_c.truth == StampTruth::kRealtime) truth_us -= RealtimeMinusMonotonicUs();
      side.truth_error.Add(std::abs(static_cast<double>(t_us - truth_us)));
      side.truth_us[static_cast<std::size_t>(slot % (m_c.pairing.depth + 1))] = truth_us;
      side.truth_latency.Add(static_cast<double>(frame.host_arrival_us - truth_us));
    }
  }
  const bool complete =
      frame.status == drivers::FrameStatus::kComplete && frame.width > 0 && frame.height > 0;
  side.sizes[static_cast<std::size_t>(slot % (m_c.pairing.depth + 1))] =
      cv::Size(frame.width, frame.height);
  m_pairer.Add(s == 0 ? drivers::StereoSide::kLeft : drivers::StereoSide::kRight,
               {t_us, complete, slot}, &m_pairs, &m_released);
  // Released slots are the pairer's refusals; those of emitted pairs after publishing.
  for (const drivers::StereoPair& pair : m_pairs) {
    Publish(pair);
    m_released.push_back(pair.left.slot);
    m_released.push_back(pair.right.slot);
  }
  m_pairs.clear();
  Release();
}

void CameraRig::Release() {
  const int per_side = m_c.pairing.depth + 1;
  for (const int slot : m_released)
    m_side[slot / per_side].free_slots.push_back(slot);
  m_released.clear();
}

cv::Mat CameraRig::SlotMat(int slot) {
  const int per_side = m_c.pairing.depth + 1;
  const cv::Size size = m_side[slot / per_side].sizes[static_cast<std::size_t>(slot % per_side)];
  return cv::Mat(size, CV_8UC1, Image(slot).data());
}

void CameraRig::Publish(const drivers::StereoPair& pair) {
  const cv::Mat left = SlotMat(pair.left.slot);
  const cv::Mat right = SlotMat(pair.right.slot);
  if (Status st = bus::EncodeStereoPair(left, right, m_c.encoding, m_c.jpeg_quality, &m_msg); !st) {
    ++m_publish_errors;  // e.g. the cameras' sizes differ: named once per kind on stderr
    if (!m_c.quiet && m_publish_errors == 1)
      std::cerr << "palace_camera: pair not published: " << st.error().message << "\n";
    return;
  }
  // The pair's stamp is the left (reference) camera's exposure start; the right's differs by
  // the skew, counted.
  m_msg.utime = pair.left.t_us;
  if (m_c.truth != StampTruth::kNone) {
    const int per_side = m_c.pairing.depth + 1;
    const TimeUs skew_us =
        m_side[1].truth_us[static_cast<std::size_t>(pair.right.slot % per_side)] -
        m_side[0].truth_us[static_cast<std::size_t>(pair.left.slot % per_side)];
    m_truth_skew.Add(std::abs(static_cast<double>(skew_us)));
  }
  m_msg.seq = m_published;  // consecutive: a subscriber's gap is bus loss
  m_lcm->publish(m_c.channel, &m_msg);
  ++m_published;
  if (m_c.ground && m_ground.Due(pair.left.t_us)) PublishGround(left, right, pair.left.t_us);
}

void CameraRig::PublishGround(const cv::Mat& left, const cv::Mat& right, TimeUs t_us) {
  auto encode = [&](const drivers::GroundSetting& g) -> Expected<std::size_t> {
    const cv::Mat* l = &left;
    const cv::Mat* r = &right;
    if (g.scale_div > 1) {
      const cv::Size size(left.cols / g.scale_div, left.rows / g.scale_div);
      cv::resize(left, m_ground_left, size, 0, 0, cv::INTER_AREA);
      cv::resize(right, m_ground_right, size, 0, 0, cv::INTER_AREA);
      l = &m_ground_left;
      r = &m_ground_right;
    }
    PALACE_RETURN_IF_ERROR(
        bus::EncodeStereoPair(*l, *r, bus::ImageEncoding::kJpeg, g.quality, &m_ground_msg));
    return static_cast<std::size_t>(m_ground_msg.left_size) +
           static_cast<std::size_t>(m_ground_msg.right_size);
  };
  auto setting = m_ground.Encode(encode);
  if (!setting) return;  // counted (too large), or an encoder error counted the same way
  m_ground_msg.utime = t_us;
  m_ground_msg.seq = m_ground.counts().sent - 1;
  const auto bytes = static_cast<std::size_t>(m_ground_msg.left_size + m_ground_msg.right_size);
  if (bytes > m_ground_bytes_max) m_ground_bytes_max = bytes;
  m_lcm->publish(m_c.ground_channel, &m_ground_msg);
}

void CameraRig::Step(TimeUs now_us) {
  if (m_want_streaming != m_streaming) SetStreaming(m_want_streaming);
  const bool software = m_c.camera[0].trigger == drivers::TriggerMode::kSoftware;
  const auto period_us = static_cast<TimeUs>(1e6 / m_c.camera[0].rate_hz);
  if (software && m_streaming && now_us >= m_next_trigger_us) {
    // Both back to back: their exposures start the command's latency apart (the pair skew).
    for (CameraSide& side : m_side)
      if (side.device->connected()) (void)side.device->Trigger();
    m_next_trigger_us += period_us;
    if (m_next_trigger_us <= now_us) m_next_trigger_us = now_us + period_us;
  }
  const TimeUs to_trigger_us = software ? m_next_trigger_us - MonotonicNowUs() : 5000;
  const int wait_ms = static_cast<int>(std::clamp<TimeUs>(to_trigger_us / 1000, 0, 5));
  PollCamera(0, wait_ms, now_us);
  PollCamera(1, 0, now_us);
  m_pairer.Expire(MonotonicNowUs(), &m_released);
  Release();
}

void CameraRig::Run() {
  const TimeUs start_us = MonotonicNowUs();
  m_next_trigger_us = start_us;
  const int control_fd = m_lcm->getFileno();
  while (!g_stop) {
    const TimeUs now_us = MonotonicNowUs();
    if (m_c.duration_s > 0 && UsToSeconds(now_us - start_us) >= m_c.duration_s) break;
    if (m_c.max_pairs > 0 && m_published >= m_c.max_pairs) break;
    if (control_fd >= 0) {  // camera_control_t, without waiting (file:// in write mode: none)
      pollfd p{control_fd, POLLIN, 0};
      if (poll(&p, 1, 0) > 0 && (p.revents & POLLIN)) (void)m_lcm->handleTimeout(0);
    }
    Step(now_us);
  }
}

json StatsJson(const drivers::RunningStatsUs& s) {
  return {{"count", s.count}, {"mean_us", s.mean_us()}, {"max_us", s.max_us}};
}

json CameraRig::CountsJson(double wall_s) const {
  json cameras = json::object();
  long frames = 0;
  for (int s = 0; s < 2; ++s) {
    const CameraSide& side = m_side[s];
    const drivers::CameraDeviceCounts& d = side.device->counts();
    frames += d.received;
    json clock = {{"offset_us", side.clock->offset_us()},
                  {"drift_ppm", side.clock->drift_ppm()},
                  {"resets", side.clock->counts().resets},
                  {"arrival_above_fit", StatsJson(side.clock->counts().residual)}};
    if (m_c.truth != StampTruth::kNone) {
      clock["stamp_error"] = StatsJson(side.truth_error);
      clock["arrival_latency"] = StatsJson(side.truth_latency);
    }
    cameras[s == 0 ? "left" : "right"] = {{"id", side.device->name()},   {"received", d.received},
                                          {"incomplete", d.incomplete},  {"dropped", d.dropped},
                                          {"underruns", d.underruns},    {"triggers", d.triggers},
                                          {"unstamped", side.unstamped}, {"losses", d.losses},
                                          {"reconnects", d.reconnects},  {"clock", clock}};
  }
  json reconnects = json::array();
  for (const ReconnectRecord& r : m_reconnects) {
    json e = {{"camera", r.side == 0 ? "left" : "right"},
              {"attempts", r.attempts},
              {"detect_s", UsToSeconds(r.lost_us - r.last_frame_us)}};
    if (r.reopened_us) e["lost_to_reopened_s"] = UsToSeconds(r.reopened_us - r.lost_us);
    if (r.first_frame_us) {
      e["reopened_to_first_frame_s"] = UsToSeconds(r.first_frame_us - r.reopened_us);
      e["outage_s"] = UsToSeconds(r.first_frame_us - r.last_frame_us);
      e["first_frame_monotonic_us"] = r.first_frame_us;
    }
    reconnects.push_back(e);
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const double cpu_s = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                       1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  const drivers::StereoPairingCounts& p = m_pairer.counts();
  const drivers::GroundStreamCounts& g = m_ground.counts();
  return {{"backend", m_c.backend},
          {"trigger", drivers::TriggerModeName(m_c.camera[0].trigger)},
          {"cameras", cameras},
          {"pairs_published", m_published},
          {"pairs_refused_incomplete", p.refused_incomplete},
          {"pairs_not_encoded", m_publish_errors},
          {"unpaired_left", p.unpaired_left},
          {"unpaired_right", p.unpaired_right},
          {"skew", StatsJson(p.abs_skew)},
          {"skew_camera_stamps", m_c.truth != StampTruth::kNone ? StatsJson(m_truth_skew) : json()},
          {"ground",
           {{"on", m_c.ground},
            {"sent", g.sent},
            {"skipped_rate", g.skipped_rate},
            {"too_large", g.too_large},
            {"reencodes", g.reencodes},
            {"bytes_max", m_ground_bytes_max}}},
          {"control_messages", m_control_messages},
          {"reconnects", reconnects},
          {"wall_s", wall_s},
          {"cpu_s", cpu_s},
          {"cpu_s_per_frame", frames ? cpu_s / static_cast<double>(frames) : 0.0}};
}

int Run(int argc, char** argv) {
  auto tool_args = tools::ParseToolArgs(argc, argv, kUsage,
                                        {"backend",
                                         "left",
                                         "right",
                                         "lcm",
                                         "channel",
                                         "control-channel",
                                         "width",
                                         "height",
                                         "roi",
                                         "pixel-format",
                                         "exposure-us",
                                         "gain",
                                         "rate",
                                         "trigger",
                                         "tolerance-us",
                                         "latency-us",
                                         "buffers",
                                         "lost-after",
                                         "encoding",
                                         "jpeg-quality",
                                         "ground-channel",
                                         "ground-rate",
                                         "ground-max-bytes",
                                         "ground-quality",
                                         "stamp-truth",
                                         "duration",
                                         "pairs",
                                         "counts"},
                                        {"help", "quiet"});
  if (tool_args.exit_code) return *tool_args.exit_code;
  CameraCommand c;
  if (const int code = ParseCommand(tool_args.args, &c); code != tools::kExitOk) return code;
  lcm::LCM lcm(c.url);
  if (!lcm.good()) return Fail("--lcm " + c.url + ": LCM could not open the provider");
  PALACE_TOOL_ASSIGN_OR_FAIL(auto pairer, drivers::StereoPairer::Create(c.pairing),
                             tools::kExitUsage);
  PALACE_TOOL_ASSIGN_OR_FAIL(auto ground, drivers::GroundStreamPolicy::Create(c.ground_options),
                             tools::kExitUsage);
  CameraRig rig(c, &lcm, std::move(pairer), std::move(ground));
  PALACE_TOOL_CHECK(rig.Open(), tools::kExitFailure);
  if (lcm.getFileno() >= 0) lcm.subscribe(c.control_channel, &CameraRig::OnControl, &rig);
  std::signal(SIGINT, OnCameraSignal);
  std::signal(SIGTERM, OnCameraSignal);
  const TimeUs start_us = MonotonicNowUs();
  rig.Run();
  const json counts = rig.CountsJson(UsToSeconds(MonotonicNowUs() - start_us));
  if (!c.counts_path.empty())
    PALACE_TOOL_CHECK(tools::WriteJsonFile(c.counts_path, counts), tools::kExitFailure);
  std::cout << counts.dump(2) << "\n";
  // A run that streamed for seconds, never told to stop, and published nothing has failed
  // (wrong ids, no trigger reaching the cameras, a blocked network), whatever its counts say.
  const double wall_s = counts["wall_s"].get<double>();
  if (counts["pairs_published"].get<long>() == 0 && counts["control_messages"].get<long>() == 0 &&
      wall_s >= 2)
    return Fail("no stereo pair in " + std::to_string(static_cast<int>(wall_s)) +
                " s: see the counts (frames received, unpaired, incomplete)");
  return tools::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  return palace::tools::RunTool("palace_camera", argc, argv, Run);
}
