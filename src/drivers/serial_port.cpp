#include "palace/drivers/serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace palace::drivers {
namespace {

Error SerialError(const std::string& device, const std::string& what) {
  return Error{ErrorCode::kIoError, device + ": " + what};
}

bool BaudConstant(int baud, speed_t* speed) {
  static const std::pair<int, speed_t> kRates[] = {
      {1200, B1200},     {2400, B2400},     {4800, B4800},    {9600, B9600},
      {19200, B19200},   {38400, B38400},   {57600, B57600},  {115200, B115200},
      {230400, B230400}, {460800, B460800}, {921600, B921600}};
  for (const auto& [rate, constant] : kRates)
    if (rate == baud) {
      *speed = constant;
      return true;
    }
  return false;
}

}  // namespace

Expected<SerialPort> SerialPort::Open(const std::string& device, const SerialOptions& options) {
  speed_t speed = B9600;
  if (!BaudConstant(options.baud, &speed))
    return Error{ErrorCode::kInvalidArgument, device + ": baud " + std::to_string(options.baud) +
                                                  " is not a standard rate (1200 .. 921600)"};
  const int fd = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return SerialError(device, std::string("cannot open: ") + std::strerror(errno));
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) {
    const int e = errno;
    ::close(fd);
    return SerialError(device, std::string("not a serial line: ") + std::strerror(e));
  }
  ::cfmakeraw(&tio);
  tio.c_cflag &= ~static_cast<tcflag_t>(PARENB | CSTOPB | CSIZE | CRTSCTS);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0 ||
      ::tcsetattr(fd, TCSANOW, &tio) != 0) {
    const int e = errno;
    ::close(fd);
    return SerialError(device, std::string("cannot configure: ") + std::strerror(e));
  }
  ::tcflush(fd, TCIFLUSH);  // bytes from before the port was ours
  return SerialPort(fd, device, options.baud);
}

SerialPort::SerialPort(SerialPort&& other) noexcept
    : m_fd(std::exchange(other.m_fd, -1)),
      m_device(std::move(other.m_device)),
      m_baud(other.m_baud) {}

SerialPort& SerialPort::operator=(SerialPort&& other) noexcept {
  if (this != &other) {
    if (m_fd >= 0) ::close(m_fd);
    m_fd = std::exchange(other.m_fd, -1);
    m_device = std::move(other.m_device);
    m_baud = other.m_baud;
  }
  return *this;
}

SerialPort::~SerialPort() {
  if (m_fd >= 0) ::close(m_fd);
}

Expected<std::size_t> SerialPort::Read(std::uint8_t* buffer, std::size_t size, int timeout_ms) {
  pollfd p{m_fd, POLLIN, 0};
  const int ready = ::poll(&p, 1, timeout_ms);
  if (ready < 0) {
    if (errno == EINTR) return std::size_t{0};
    return SerialError(m_device, std::string("poll: ") + std::strerror(errno));
  }
  if (ready == 0) return std::size_t{0};
  const ssize_t n = ::read(m_fd, buffer, size);
  if (n > 0) return static_cast<std::size_t>(n);
  if (n < 0 && (errno == EAGAIN || errno == EINTR)) return std::size_t{0};
  // Readable but nothing to read (end of file), POLLHUP, or EIO: the device is gone.
  return SerialError(m_device, n == 0 ? "hung up" : std::string("read: ") + std::strerror(errno));
}

Status SerialPort::Write(const std::uint8_t* data, std::size_t size, int timeout_ms) {
  std::size_t done = 0;
  while (done < size) {
    pollfd p{m_fd, POLLOUT, 0};
    const int ready = ::poll(&p, 1, timeout_ms);
    if (ready <= 0) return SerialError(m_device, ready == 0 ? "write timed out" : "poll failed");
    const ssize_t n = ::write(m_fd, data + done, size - done);
    if (n < 0) {
      if (errno == EAGAIN || errno == EINTR) continue;
      return SerialError(m_device, std::string("write: ") + std::strerror(errno));
    }
    done += static_cast<std::size_t>(n);
  }
  return Status::Ok();
}

}  // namespace palace::drivers
