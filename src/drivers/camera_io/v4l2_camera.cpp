#include "palace/drivers/v4l2_camera.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "palace/drivers/v4l2_logic.hpp"

namespace palace::drivers {

namespace {

// ioctl, again while a signal interrupts it.
int V4l2Ioctl(int fd, unsigned long request, void* arg) {
  int r = 0;
  do {
    r = ioctl(fd, request, arg);
  } while (r < 0 && errno == EINTR);
  return r;
}

Unexpected V4l2Error(const std::string& device, const std::string& what) {
  return MakeError(ErrorCode::kIoError, device + ": " + what + ": " + std::strerror(errno));
}

}  // namespace

// One mmap'd driver buffer (outside the anonymous namespace: Impl, a member of an exported
// class, holds them).
struct V4l2MappedBuffer {
  void* start = MAP_FAILED;
  std::size_t length = 0;
};

struct V4l2Camera::Impl {
  CameraConfig config;
  int fd = -1;
  std::vector<V4l2MappedBuffer> buffers;
  std::optional<V4l2BufferRing> ring;
  V4l2FormatChoice format;
  int width = 0, height = 0;
  std::int64_t stride = 0;
  TimeUs readout_us = 0;  // a frame period: from an end-of-frame stamp back to the start
  bool streaming = false;
  TimeUs last_frame_us = 0;
  CameraDeviceCounts counts;

  ~Impl() { Close(); }
  Status OpenDevice();
  Status SetFormat();
  Status MapBuffers();
  void Close();
};

void V4l2Camera::Impl::Close() {
  if (fd >= 0 && streaming) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    (void)V4l2Ioctl(fd, VIDIOC_STREAMOFF, &type);
  }
  streaming = false;
  for (V4l2MappedBuffer& b : buffers)
    if (b.start != MAP_FAILED) munmap(b.start, b.length);
  buffers.clear();
  ring.reset();
  if (fd >= 0) close(fd);
  fd = -1;
}

Status V4l2Camera::Impl::OpenDevice() {
  const std::string& dev = config.id;
  fd = open(dev.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return V4l2Error(dev, "open");
  v4l2_capability cap{};
  if (V4l2Ioctl(fd, VIDIOC_QUERYCAP, &cap) < 0) return V4l2Error(dev, "VIDIOC_QUERYCAP");
  const std::uint32_t caps =
      (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING))
    return MakeError(ErrorCode::kUnsupported, dev + ": not a streaming video capture device");
  PALACE_RETURN_IF_ERROR(SetFormat());
  return MapBuffers();
}

Status V4l2Camera::Impl::SetFormat() {
  const std::string& dev = config.id;
  std::vector<std::uint32_t> offered;
  for (std::uint32_t i = 0; i < 64; ++i) {
    v4l2_fmtdesc d{};
    d.index = i;
    d.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (V4l2Ioctl(fd, VIDIOC_ENUM_FMT, &d) < 0) break;
    offered.push_back(d.pixelformat);
  }
  auto choice = ChooseV4l2Format(offered);
  if (!choice) return choice.error().WithContext(dev);
  format = *choice;
  v4l2_format f{};
  f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (V4l2Ioctl(fd, VIDIOC_G_FMT, &f) < 0) return V4l2Error(dev, "VIDIOC_G_FMT");
  f.fmt.pix.pixelformat = format.fourcc;
  if (config.width > 0 && config.height > 0) {
    f.fmt.pix.width = static_cast<std::uint32_t>(config.width);
    f.fmt.pix.height = static_cast<std::uint32_t>(config.height);
  }
  f.fmt.pix.field = V4L2_FIELD_NONE;
  if (V4l2Ioctl(fd, VIDIOC_S_FMT, &f) < 0) return V4l2Error(dev, "VIDIOC_S_FMT");
  if (f.fmt.pix.pixelformat != format.fourcc)
    return MakeError(ErrorCode::kUnsupported, dev + ": the driver gave " +
                                                  FourccName(f.fmt.pix.pixelformat) + " for " +
                                                  FourccName(format.fourcc));
  width = static_cast<int>(f.fmt.pix.width);
  height = static_cast<int>(f.fmt.pix.height);
  stride = f.fmt.pix.bytesperline;
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  parm.parm.capture.timeperframe.numerator = 1000;
  parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(config.rate_hz * 1000);
  // Not every driver sets its rate: the period it reports is the readout allowance.
  (void)V4l2Ioctl(fd, VIDIOC_S_PARM, &parm);
  const v4l2_fract tpf = parm.parm.capture.timeperframe;
  readout_us = tpf.denominator ? static_cast<TimeUs>(1e6 * tpf.numerator / tpf.denominator) : 0;
  return Status::Ok();
}

Status V4l2Camera::Impl::MapBuffers() {
  const std::string& dev = config.id;
  v4l2_requestbuffers req{};
  req.count = static_cast<std::uint32_t>(config.n_buffers);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (V4l2Ioctl(fd, VIDIOC_REQBUFS, &req) < 0) return V4l2Error(dev, "VIDIOC_REQBUFS");
  if (req.count < 2) return MakeError(ErrorCode::kUnsupported, dev + ": fewer than 2 buffers");
  auto r = V4l2BufferRing::Create(static_cast<int>(req.count));
  if (!r) return r.error();
  ring = std::move(*r);
  buffers.resize(req.count);
  for (std::uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (V4l2Ioctl(fd, VIDIOC_QUERYBUF, &b) < 0) return V4l2Error(dev, "VIDIOC_QUERYBUF");
    buffers[i].length = b.length;
    buffers[i].start = mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd, b.m.offset);
    if (buffers[i].start == MAP_FAILED) return V4l2Error(dev, "mmap");
  }
  return Status::Ok();
}

V4l2Camera::V4l2Camera(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
V4l2Camera::~V4l2Camera() = default;

Expected<std::unique_ptr<V4l2Camera>> V4l2Camera::Open(const CameraConfig& config) {
  if (config.trigger != TriggerMode::kFreeRun)
    return MakeError(ErrorCode::kUnsupported, "V4L2 cameras run free: use --trigger free");
  if (config.n_buffers < 2 || config.n_buffers > 32)
    return MakeError(ErrorCode::kInvalidArgument, "V4L2 buffers must be 2 .. 32");
  auto impl = std::make_unique<Impl>();
  impl->config = config;
  PALACE_RETURN_IF_ERROR(impl->OpenDevice());
  return std::unique_ptr<V4l2Camera>(new V4l2Camera(std::move(impl)));
}

Status V4l2Camera::Start() {
  Impl& m = *m_impl;
  if (m.fd < 0) return MakeError(ErrorCode::kFailedPrecondition, m.config.id + " is closed");
  if (m.streaming) return Status::Ok();
  for (std::size_t i = 0; i < m.buffers.size(); ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = static_cast<std::uint32_t>(i);
    if (m.ring->is_queued(static_cast<int>(i))) continue;
    if (V4l2Ioctl(m.fd, VIDIOC_QBUF, &b) < 0) return V4l2Error(m.config.id, "VIDIOC_QBUF");
    PALACE_RETURN_IF_ERROR(m.ring->Queued(static_cast<int>(i)));
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (V4l2Ioctl(m.fd, VIDIOC_STREAMON, &type) < 0) return V4l2Error(m.config.id, "VIDIOC_STREAMON");
  m.streaming = true;
  return Status::Ok();
}

void V4l2Camera::Stop() {
  Impl& m = *m_impl;
  if (m.fd < 0 || !m.streaming) return;
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  (void)V4l2Ioctl(m.fd, VIDIOC_STREAMOFF, &type);  // every buffer back to us, unqueued
  m.streaming = false;
  auto fresh = V4l2BufferRing::Create(static_cast<int>(m.buffers.size()));
  if (fresh) m.ring = std::move(*fresh);
}

Expected<bool> V4l2Camera::Grab(int timeout_ms, GrabbedFrame* frame,
                                std::vector<std::uint8_t>* gray8) {
  Impl& m = *m_impl;
  if (m.fd < 0) return MakeError(ErrorCode::kFailedPrecondition, m.config.id + " is closed");
  pollfd p{m.fd, POLLIN, 0};
  const int r = poll(&p, 1, timeout_ms);
  if (r < 0 && errno != EINTR) return V4l2Error(m.config.id, "poll");
  if (r <= 0) return false;
  if (p.revents & (POLLERR | POLLHUP | POLLNVAL)) {
    ++m.counts.losses;
    m.Close();
    return MakeError(ErrorCode::kIoError, m.config.id + " lost");
  }
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  if (V4l2Ioctl(m.fd, VIDIOC_DQBUF, &b) < 0) {
    if (errno == EAGAIN) return false;
    ++m.counts.losses;
    const Unexpected e = V4l2Error(m.config.id, "VIDIOC_DQBUF");
    m.Close();
    return e;
  }
  auto gap = m.ring->Dequeued(static_cast<int>(b.index), b.sequence);
  if (!gap) return gap.error();
  frame->frame_id = b.sequence;
  frame->dropped_before = *gap;
  frame->host_arrival_us = MonotonicNowUs();
  frame->camera_clock_is_host = true;
  auto t_us = V4l2StampToUs(b.timestamp.tv_sec, b.timestamp.tv_usec, b.flags, m.readout_us);
  frame->camera_ns = t_us ? static_cast<std::uint64_t>(*t_us) * 1000 : 0;
  frame->status = (b.flags & V4L2_BUF_FLAG_ERROR) || !t_us ? FrameStatus::kMissingPackets
                                                           : FrameStatus::kComplete;
  if (frame->status == FrameStatus::kComplete) {
    FrameHeader h{m.width,         m.height,
                  m.stride,        static_cast<std::int64_t>(b.bytesused),
                  m.format.format, FrameStatus::kComplete};
    const V4l2MappedBuffer& mb = m.buffers[b.index];
    const auto* data = static_cast<const std::uint8_t*>(mb.start);
    TakeGray8(h, data, mb.length, frame, gray8);
  }
  ++m.counts.received;
  if (frame->status != FrameStatus::kComplete) ++m.counts.incomplete;
  m.counts.dropped += static_cast<long>(*gap);
  if (V4l2Ioctl(m.fd, VIDIOC_QBUF, &b) < 0) return V4l2Error(m.config.id, "VIDIOC_QBUF");
  PALACE_RETURN_IF_ERROR(m.ring->Queued(static_cast<int>(b.index)));
  return true;
}

Status V4l2Camera::Trigger() {
  return MakeError(ErrorCode::kUnsupported, "V4L2 cameras have no software trigger");
}

Status V4l2Camera::Reconnect() {
  Impl& m = *m_impl;
  m.Close();
  PALACE_RETURN_IF_ERROR(m.OpenDevice());
  PALACE_RETURN_IF_ERROR(Start());
  ++m.counts.reconnects;
  return Status::Ok();
}

bool V4l2Camera::connected() const {
  return m_impl->fd >= 0;
}
const std::string& V4l2Camera::name() const {
  return m_impl->config.id;
}
const CameraDeviceCounts& V4l2Camera::counts() const {
  return m_impl->counts;
}

}  // namespace palace::drivers
