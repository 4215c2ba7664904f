#include "palace/drivers/aravis_camera.hpp"

#include <arv.h>
#include <time.h>

#include <atomic>
#include <condition_variable>
#include <future>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace palace::drivers {

namespace {

// A GError as palace's Error (the GError freed), prefixed with what was being done.
Error AravisError(GError* error, const std::string& what) {
  std::string message = what + ": " + (error && error->message ? error->message : "failed");
  if (error) g_error_free(error);
  return Error{ErrorCode::kIoError, message};
}

TimeUs ClockUs(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<TimeUs>(ts.tv_sec) * kMicrosecondsPerSecond + ts.tv_nsec / 1000;
}

FrameStatus FromArvStatus(ArvBufferStatus status) {
  switch (status) {
    case ARV_BUFFER_STATUS_SUCCESS:
      return FrameStatus::kComplete;
    case ARV_BUFFER_STATUS_MISSING_PACKETS:
    case ARV_BUFFER_STATUS_WRONG_PACKET_ID:
      return FrameStatus::kMissingPackets;
    case ARV_BUFFER_STATUS_TIMEOUT:
      return FrameStatus::kTimeout;
    case ARV_BUFFER_STATUS_SIZE_MISMATCH:
      return FrameStatus::kSizeMismatch;
    case ARV_BUFFER_STATUS_ABORTED:
      return FrameStatus::kAborted;
    default:
      return FrameStatus::kOther;
  }
}

CameraPixelFormat FromArvPixelFormat(ArvPixelFormat format) {
  if (format == ARV_PIXEL_FORMAT_MONO_8) return CameraPixelFormat::kMono8;
  if (format == ARV_PIXEL_FORMAT_MONO_16) return CameraPixelFormat::kMono16;
  if (format == ARV_PIXEL_FORMAT_YUV_422_YUYV_PACKED) return CameraPixelFormat::kYuyv;
  return CameraPixelFormat::kUnknown;
}

// Frames a GigE Vision block id skipped: 16-bit ids (GEV 1.x) wrap from 65535 to 1 (0 is not
// an id); larger ones (GEV 2 extended ids) count on. An id that went back is a restart.
std::uint64_t BlockIdGap(std::uint64_t last, std::uint64_t id) {
  const bool short_ids = last <= 0xffff && id <= 0xffff;
  if (id > last) return short_ids && id - last > 0x8000 ? 0 : id - last - 1;
  if (last <= 0xffff && id >= 1 && last - id > 0x8000) return (0xffff - last) + (id - 1);
  return 0;
}

}  // namespace

struct AravisCamera::Impl {
  CameraConfig config;
  std::string name;
  ArvCamera* camera = nullptr;
  ArvStream* stream = nullptr;
  gulong lost_handler = 0;
  std::atomic<bool> control_lost{false};
  bool started = false;
  bool have_id = false;
  std::uint64_t last_id = 0;              // of the last complete frame
  std::uint64_t incomplete_since_id = 0;  // incomplete frames since
  TimeUs last_frame_us = 0;               // the newest frame, or the start
  TimeUs last_trigger_us = 0;             // the newest trigger sent
  guint64 underruns = 0;                  // the stream's own count at the last look
  TimeUs last_grab_us = 0;                // the previous Grab call
  CameraDeviceCounts counts;
  // Software triggers go out from a thread of their own: a command to a camera that has gone
  // waits out Aravis's GVCP retries (5 × 500 ms), which must not stall the other camera; and
  // both cameras' threads, woken together, send their commands at the same time.
  std::thread trigger_thread;
  std::mutex trigger_mutex;
  std::condition_variable trigger_wake;
  ArvCamera* trigger_camera = nullptr;  // a reference of its own while set (trigger_mutex)
  int triggers_pending = 0;
  bool trigger_stop = false;
  std::atomic<long> triggers_sent{0};
  std::atomic<long> connection{0};
  std::vector<std::thread> closers;  // freeing lost connections  // counts closes: a late failure
                                     // of a closed one is stale

  ~Impl() {
    {
      std::lock_guard<std::mutex> lock(trigger_mutex);
      trigger_stop = true;
    }
    trigger_wake.notify_all();
    if (trigger_thread.joinable()) trigger_thread.join();
    if (opener.valid()) {
      auto [cam, message] = opener.get();
      if (cam) g_object_unref(cam);
    }
    Close();
    for (std::thread& t : closers)
      t.join();
  }
  void TriggerLoop();
  static void OnControlLost(ArvDevice*, gpointer self) {
    static_cast<Impl*>(self)->control_lost.store(true);
  }
  Status OpenAndConfigure(ArvCamera* opened = nullptr);
  // A reopening under way: arv_camera_new on its own thread, since finding a camera that is
  // not there waits out Aravis's discovery and GVCP timeouts (seconds), which must not stall
  // the other camera. Its result: the camera, or the error's message.
  std::future<std::pair<ArvCamera*, std::string>> opener;
  Status Configure();
  Status ConfigureExposureGain();
  Status CreateStream();
  void Close(bool lost = false);
  bool Stalled(TimeUs now_us) const;
  void TakeBuffer(ArvBuffer* buffer, GrabbedFrame* frame, std::vector<std::uint8_t>* gray8);
};

void AravisCamera::Impl::TriggerLoop() {
  std::unique_lock<std::mutex> lock(trigger_mutex);
  for (;;) {
    trigger_wake.wait(lock,
                      [&] { return trigger_stop || (triggers_pending > 0 && trigger_camera); });
    if (trigger_stop) return;
    triggers_pending = 0;  // a backlog is one trigger: late frames are no use
    ArvCamera* cam = ARV_CAMERA(g_object_ref(trigger_camera));
    const long this_connection = connection.load();
    lock.unlock();
    GError* error = nullptr;
    arv_camera_software_trigger(cam, &error);
    g_object_unref(cam);
    if (error) {
      // Unanswered: the control channel is gone. The next Grab reports the camera lost.
      g_error_free(error);
      if (connection.load() == this_connection) control_lost.store(true);
    } else {
      triggers_sent.fetch_add(1);
    }
    lock.lock();
  }
}

void AravisCamera::Impl::Close(bool lost) {
  {
    std::lock_guard<std::mutex> lock(trigger_mutex);
    if (trigger_camera) g_object_unref(trigger_camera);
    trigger_camera = nullptr;
    triggers_pending = 0;
    connection.fetch_add(1);
  }
  if (camera && lost_handler)
    g_signal_handler_disconnect(arv_camera_get_device(camera), lost_handler);
  lost_handler = 0;
  // Freeing the stream stops its receiving thread; freeing the camera gives up its control
  // channel, a command that a camera that has gone leaves to time out (seconds of GVCP
  // retries). A lost camera's are freed on a thread of their own (joined at the end).
  auto release = [](ArvStream* s, ArvCamera* c) {
    if (s) g_object_unref(s);
    if (c) g_object_unref(c);
  };
  if (lost && (stream || camera))
    closers.emplace_back(release, stream, camera);
  else
    release(stream, camera);
  stream = nullptr;
  camera = nullptr;
  started = false;
}

Status AravisCamera::Impl::OpenAndConfigure(ArvCamera* opened) {
  camera = opened;
  if (!camera) {
    GError* error = nullptr;
    camera = arv_camera_new(config.id.c_str(), &error);
    if (!camera) return AravisError(error, "camera '" + config.id + "'");
  }
  const char* serial = arv_camera_get_device_serial_number(camera, nullptr);
  name = serial && *serial ? serial : config.id;
  control_lost.store(false);
  lost_handler = g_signal_connect(arv_camera_get_device(camera), "control-lost",
                                  G_CALLBACK(&Impl::OnControlLost), this);
  if (Status st = Configure(); !st) {
    Close();
    return st;
  }
  PALACE_RETURN_IF_ERROR(CreateStream());
  std::lock_guard<std::mutex> lock(trigger_mutex);
  trigger_camera = ARV_CAMERA(g_object_ref(camera));
  return Status::Ok();
}

Status AravisCamera::Impl::Configure() {
  GError* error = nullptr;
  const std::string who = "camera " + name;
  arv_camera_set_pixel_format_from_string(camera, config.pixel_format.c_str(), &error);
  if (error) return AravisError(error, who + ": pixel format " + config.pixel_format);
  const ArvPixelFormat format = arv_camera_get_pixel_format(camera, &error);
  if (error) return AravisError(error, who + ": pixel format");
  if (FromArvPixelFormat(format) == CameraPixelFormat::kUnknown)
    return MakeError(ErrorCode::kUnsupported,
                     who + ": pixel format " + config.pixel_format +
                         " is not one palace publishes (Mono8, Mono16, YUV422_YUYV_Packed)");
  if (config.width > 0 && config.height > 0) {
    arv_camera_set_region(camera, config.roi_x, config.roi_y, config.width, config.height, &error);
    if (error) return AravisError(error, who + ": region");
    gint x = 0, y = 0, w = 0, h = 0;
    arv_camera_get_region(camera, &x, &y, &w, &h, &error);
    if (error) return AravisError(error, who + ": region");
    if (x != config.roi_x || y != config.roi_y || w != config.width || h != config.height)
      return MakeError(ErrorCode::kUnsupported,
                       who + ": region " + std::to_string(config.width) + "x" +
                           std::to_string(config.height) + "+" + std::to_string(config.roi_x) +
                           "+" + std::to_string(config.roi_y) + " became " + std::to_string(w) +
                           "x" + std::to_string(h) + "+" + std::to_string(x) + "+" +
                           std::to_string(y) + " (the camera's increments)");
  }
  PALACE_RETURN_IF_ERROR(ConfigureExposureGain());
  arv_camera_set_acquisition_mode(camera, ARV_ACQUISITION_MODE_CONTINUOUS, &error);
  if (error) return AravisError(error, who + ": acquisition mode");
  if (config.trigger == TriggerMode::kFreeRun) {
    arv_camera_clear_triggers(camera, &error);
    if (error) return AravisError(error, who + ": clearing triggers");
    arv_camera_set_frame_rate(camera, config.rate_hz, &error);
    if (error) return AravisError(error, who + ": frame rate");
  } else {
    // FrameStart on the source: the software command, or the rig's trigger line.
    const char* source = config.trigger == TriggerMode::kSoftware ? "Software" : "Line0";
    // A camera's frame rate still paces a triggered one (Aravis's simulated camera looks for
    // a trigger once a frame period): at its highest, it never holds a trigger back. Before
    // the trigger is set: setting a rate turns triggering off on some cameras.
    if (arv_camera_is_frame_rate_available(camera, nullptr)) {
      double lo_hz = 0, hi_hz = 0;
      arv_camera_get_frame_rate_bounds(camera, &lo_hz, &hi_hz, nullptr);
      if (hi_hz > 0) arv_camera_set_frame_rate(camera, hi_hz, nullptr);  // best effort
    }
    arv_camera_set_trigger(camera, source, &error);
    if (error) return AravisError(error, who + ": trigger " + source);
  }
  return Status::Ok();
}

Status AravisCamera::Impl::ConfigureExposureGain() {
  GError* error = nullptr;
  const std::string who = "camera " + name;
  if (!config.keep_exposure) {
    const bool has_auto = arv_camera_is_exposure_auto_available(camera, nullptr);
    if (config.exposure_us) {
      if (has_auto) arv_camera_set_exposure_time_auto(camera, ARV_AUTO_OFF, &error);
      if (!error) arv_camera_set_exposure_time(camera, *config.exposure_us, &error);
      if (error) return AravisError(error, who + ": exposure");
    } else {
      if (!has_auto)
        return MakeError(ErrorCode::kUnsupported, who + ": has no auto exposure (ExposureAuto)");
      arv_camera_set_exposure_time_auto(camera, ARV_AUTO_CONTINUOUS, &error);
      if (error) return AravisError(error, who + ": auto exposure");
    }
  }
  if (!config.keep_gain) {
    const bool has_auto = arv_camera_is_gain_auto_available(camera, nullptr);
    if (config.gain_db) {
      if (has_auto) arv_camera_set_gain_auto(camera, ARV_AUTO_OFF, &error);
      if (!error) arv_camera_set_gain(camera, *config.gain_db, &error);
      if (error) return AravisError(error, who + ": gain");
    } else {
      if (!has_auto) return MakeError(ErrorCode::kUnsupported, who + ": has no auto gain");
      arv_camera_set_gain_auto(camera, ARV_AUTO_CONTINUOUS, &error);
      if (error) return AravisError(error, who + ": auto gain");
    }
  }
  return Status::Ok();
}

Status AravisCamera::Impl::CreateStream() {
  GError* error = nullptr;
  const guint payload = arv_camera_get_payload(camera, &error);
  if (error) return AravisError(error, "camera " + name + ": payload size");
  stream = arv_camera_create_stream(camera, nullptr, nullptr, &error);
  if (!stream) return AravisError(error, "camera " + name + ": stream");
  // The pool, allocated once per connection: Aravis fills these and palace gives each back.
  for (int i = 0; i < config.n_buffers; ++i)
    arv_stream_push_buffer(stream, arv_buffer_new_allocate(payload));
  underruns = 0;
  have_id = false;
  incomplete_since_id = 0;
  return Status::Ok();
}

bool AravisCamera::Impl::Stalled(TimeUs now_us) const {
  const auto lost_us = static_cast<TimeUs>(config.lost_after_s * 1e6);
  if (now_us - last_frame_us < lost_us) return false;
  switch (config.trigger) {
    case TriggerMode::kFreeRun:
      return true;
    // Frames are due only after a trigger: one sent since the last frame.
    case TriggerMode::kSoftware:
      return last_trigger_us > last_frame_us;
    case TriggerMode::kHardware:
      return false;  // the line may be quiet; heartbeat decides
  }
  return false;
}

void AravisCamera::Impl::TakeBuffer(ArvBuffer* buffer, GrabbedFrame* frame,
                                    std::vector<std::uint8_t>* gray8) {
  const TimeUs mono_us = ClockUs(CLOCK_MONOTONIC);
  // Aravis stamps a frame's first packet on the wall clock: to CLOCK_MONOTONIC by the two
  // clocks' difference now (a wall-clock step between the two reads is the only error).
  const TimeUs real_minus_mono_us = ClockUs(CLOCK_REALTIME) - mono_us;
  const guint64 system_ns = arv_buffer_get_system_timestamp(buffer);
  frame->host_arrival_us =
      system_ns ? static_cast<TimeUs>(system_ns / 1000) - real_minus_mono_us : mono_us;
  if (frame->host_arrival_us > mono_us) frame->host_arrival_us = mono_us;
  frame->camera_ns = arv_buffer_get_timestamp(buffer);
  frame->camera_clock_is_host = false;
  frame->frame_id = arv_buffer_get_frame_id(buffer);
  frame->status = FromArvStatus(arv_buffer_get_status(buffer));
  if (frame->status == FrameStatus::kComplete &&
      arv_buffer_get_payload_type(buffer) != ARV_BUFFER_PAYLOAD_TYPE_IMAGE)
    frame->status = FrameStatus::kOther;
  if (frame->status == FrameStatus::kComplete) {
    size_t size = 0;
    const auto* data = static_cast<const std::uint8_t*>(arv_buffer_get_image_data(buffer, &size));
    gint x_padding = 0, y_padding = 0;
    arv_buffer_get_image_padding(buffer, &x_padding, &y_padding);
    FrameHeader h;
    h.width = arv_buffer_get_image_width(buffer);
    h.height = arv_buffer_get_image_height(buffer);
    h.format = FromArvPixelFormat(arv_buffer_get_image_pixel_format(buffer));
    const std::int64_t bpp = h.format == CameraPixelFormat::kMono8 ? 1 : 2;
    h.stride_bytes = h.width * bpp + x_padding;
    h.payload_bytes = static_cast<std::int64_t>(size);
    TakeGray8(h, data, size, frame, gray8);
  }
  // Dropped: the block ids a complete frame skipped since the last complete one, less the
  // incomplete frames received between (counted as such; their own ids are not trusted).
  frame->dropped_before = 0;
  if (frame->status == FrameStatus::kComplete) {
    const std::uint64_t gap = have_id ? BlockIdGap(last_id, frame->frame_id) : 0;
    frame->dropped_before = gap > incomplete_since_id ? gap - incomplete_since_id : 0;
    have_id = true;
    last_id = frame->frame_id;
    incomplete_since_id = 0;
  } else {
    ++incomplete_since_id;
  }
  arv_stream_push_buffer(stream, buffer);
  ++counts.received;
  if (frame->status != FrameStatus::kComplete) ++counts.incomplete;
  counts.dropped += static_cast<long>(frame->dropped_before);
  last_frame_us = mono_us;
}

AravisCamera::AravisCamera(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
AravisCamera::~AravisCamera() = default;

Expected<std::unique_ptr<AravisCamera>> AravisCamera::Open(const CameraConfig& config) {
  if (config.n_buffers < 2 || config.n_buffers > 64)
    return MakeError(ErrorCode::kInvalidArgument, "camera buffers must be 2 .. 64");
  if (!(config.lost_after_s > 0))
    return MakeError(ErrorCode::kInvalidArgument, "camera lost_after_s must be positive");
  auto impl = std::make_unique<Impl>();
  impl->config = config;
  impl->name = config.id;
  PALACE_RETURN_IF_ERROR(impl->OpenAndConfigure());
  if (config.trigger == TriggerMode::kSoftware)
    impl->trigger_thread = std::thread([p = impl.get()] { p->TriggerLoop(); });
  return std::unique_ptr<AravisCamera>(new AravisCamera(std::move(impl)));
}

Status AravisCamera::Start() {
  Impl& m = *m_impl;
  if (!m.camera)
    return MakeError(ErrorCode::kFailedPrecondition, "camera " + m.name + " is not open");
  GError* error = nullptr;
  arv_camera_start_acquisition(m.camera, &error);
  if (error) return AravisError(error, "camera " + m.name + ": start");
  m.started = true;
  m.last_frame_us = ClockUs(CLOCK_MONOTONIC);
  return Status::Ok();
}

void AravisCamera::Stop() {
  Impl& m = *m_impl;
  if (m.camera && m.started) arv_camera_stop_acquisition(m.camera, nullptr);
  m.started = false;
}

Expected<bool> AravisCamera::Grab(int timeout_ms, GrabbedFrame* frame,
                                  std::vector<std::uint8_t>* gray8) {
  Impl& m = *m_impl;
  if (!m.stream)
    return MakeError(ErrorCode::kFailedPrecondition, "camera " + m.name + " is closed");
  const TimeUs call_us = ClockUs(CLOCK_MONOTONIC);
  // The caller was held up (the other camera's reconnect): not this camera's stall.
  if (m.last_grab_us &&
      call_us - m.last_grab_us > static_cast<TimeUs>(m.config.lost_after_s * 0.25e6))
    m.last_frame_us = call_us;
  m.last_grab_us = call_us;
  ArvBuffer* buffer =
      arv_stream_timeout_pop_buffer(m.stream, static_cast<guint64>(timeout_ms) * 1000);
  guint64 completed = 0, failures = 0, underruns = 0;
  arv_stream_get_statistics(m.stream, &completed, &failures, &underruns);
  // Frames Aravis had no buffer for never reach us: their block ids count them dropped; the
  // stream's own count is reported beside.
  if (underruns > m.underruns) m.counts.underruns += static_cast<long>(underruns - m.underruns);
  m.underruns = underruns;
  if (buffer) {
    m.TakeBuffer(buffer, frame, gray8);
    return true;
  }
  const bool lost = m.control_lost.load() || (m.started && m.Stalled(ClockUs(CLOCK_MONOTONIC)));
  if (!lost) return false;
  ++m.counts.losses;
  m.Close(/*lost=*/true);
  return MakeError(ErrorCode::kIoError, "camera " + m.name + " lost");
}

Status AravisCamera::Trigger() {
  Impl& m = *m_impl;
  if (!m.camera)
    return MakeError(ErrorCode::kFailedPrecondition, "camera " + m.name + " is closed");
  if (!m.trigger_thread.joinable())
    return MakeError(ErrorCode::kFailedPrecondition,
                     "camera " + m.name + " is not software-triggered");
  {
    std::lock_guard<std::mutex> lock(m.trigger_mutex);
    ++m.triggers_pending;
  }
  m.trigger_wake.notify_one();
  m.last_trigger_us = ClockUs(CLOCK_MONOTONIC);
  return Status::Ok();
}

Status AravisCamera::Reconnect() {
  Impl& m = *m_impl;
  if (m.stream) m.Close(/*lost=*/true);
  if (!m.opener.valid())
    m.opener = std::async(std::launch::async, [id = m.config.id] {
      GError* error = nullptr;
      ArvCamera* cam = arv_camera_new(id.c_str(), &error);
      std::string message = cam ? "" : AravisError(error, "camera '" + id + "'").message;
      return std::make_pair(cam, message);
    });
  if (m.opener.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
    return MakeError(ErrorCode::kTimeout, "camera " + m.name + ": still looking for it");
  auto [cam, message] = m.opener.get();
  if (!cam) return MakeError(ErrorCode::kIoError, message);
  PALACE_RETURN_IF_ERROR(m.OpenAndConfigure(cam));
  if (Status st = Start(); !st) {
    m.Close(/*lost=*/true);
    return st;
  }
  ++m.counts.reconnects;
  return Status::Ok();
}

bool AravisCamera::connected() const {
  return m_impl->stream != nullptr;
}
const std::string& AravisCamera::name() const {
  return m_impl->name;
}
const CameraDeviceCounts& AravisCamera::counts() const {
  m_impl->counts.triggers = m_impl->triggers_sent.load();
  return m_impl->counts;
}

}  // namespace palace::drivers
