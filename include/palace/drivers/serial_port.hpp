// A serial line (termios): raw bytes, 8 data bits, no parity, one stop bit at a standard baud
// rate, reads that wait at most a given time. For the laser rangefinder; tested on a
// pseudo-terminal pair.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "palace/core/expected.hpp"

namespace palace::drivers {

struct SerialOptions {
  int baud = 9600;  // one of the standard rates, 1200..921600
};

// The bits one byte takes on the wire at 8N1 (start, 8 data, stop): its time is this / baud.
inline constexpr int kSerialBitsPerByte = 10;

class SerialPort {
 public:
  // Opens and configures the device (raw, 8N1, no flow control, the receiver on, modem lines
  // ignored). Errors name the device: missing, not a terminal, an unsupported baud.
  static Expected<SerialPort> Open(const std::string& device, const SerialOptions& options = {});
  SerialPort(SerialPort&& other) noexcept;
  SerialPort& operator=(SerialPort&& other) noexcept;
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;
  ~SerialPort();

  // Waits at most timeout_ms for bytes and reads what has arrived (up to size); 0 on timeout.
  // An error when the device is gone (hung up, removed), naming it.
  Expected<std::size_t> Read(std::uint8_t* buffer, std::size_t size, int timeout_ms);
  // Writes all of data (a command to the device), waiting at most timeout_ms.
  Status Write(const std::uint8_t* data, std::size_t size, int timeout_ms);

  const std::string& device() const { return m_device; }
  int baud() const { return m_baud; }

 private:
  SerialPort(int fd, std::string device, int baud)
      : m_fd(fd), m_device(std::move(device)), m_baud(baud) {}
  int m_fd = -1;
  std::string m_device;
  int m_baud = 0;
};

}  // namespace palace::drivers
