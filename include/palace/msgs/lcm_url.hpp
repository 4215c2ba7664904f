#pragma once
// LCM provider URLs that keep every packet on this machine (docs/messages.md, "Network").
// Header-only; part of palace::msgs.
#include <string>
#include <string_view>

namespace palace::msgs {

// LCM's udpm URL for images: local only (ttl=0), with a receive buffer that holds a burst of
// 640×480 stereo pairs (rmem_max is 4 MiB on our machines).
inline constexpr std::string_view kLocalUdpmUrl =
    "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";

// Why `url` may send packets off this machine, or "" when it cannot:
//  - memq:// and file:// never touch the network;
//  - tcpq:// only to 127.0.0.1 or localhost;
//  - udpm:// only with an explicit ttl=0 option (a missing ttl is refused: LCM's own default is
//    0, but the LCM_DEFAULT_URL environment variable or a later LCM may say otherwise, so the
//    URL must say it). ttl=0 keeps multicast on the host, but the packets still go out of the
//    interface the multicast route names: tests also run in a loopback-only namespace.
//  - an empty URL (LCM's default, which LCM_DEFAULT_URL can change) and any other provider are
//    refused.
inline std::string LcmUrlProblem(std::string_view url) {
  const auto scheme_end = url.find("://");
  if (url.empty()) return "empty LCM URL (LCM's default may be changed by LCM_DEFAULT_URL)";
  if (scheme_end == std::string_view::npos)
    return "LCM URL '" + std::string(url) + "' has no provider://";
  const std::string_view scheme = url.substr(0, scheme_end);
  const std::string_view rest = url.substr(scheme_end + 3);
  if (scheme == "memq" || scheme == "file") return "";
  if (scheme == "tcpq") {
    if (rest.starts_with("127.0.0.1") || rest.starts_with("localhost")) return "";
    return "LCM URL '" + std::string(url) + "': tcpq only to 127.0.0.1 or localhost";
  }
  if (scheme != "udpm")
    return "LCM URL '" + std::string(url) + "': provider '" + std::string(scheme) +
           "' is not one of memq, file, tcpq, udpm";
  const auto query = rest.find('?');
  std::string_view options = query == std::string_view::npos ? "" : rest.substr(query + 1);
  bool ttl_zero = false;
  while (!options.empty()) {
    const auto amp = options.find('&');
    const std::string_view option = options.substr(0, amp);
    if (option.starts_with("ttl=")) {
      if (option != "ttl=0")
        return "LCM URL '" + std::string(url) + "': " + std::string(option) +
               " would let multicast leave this machine; use ttl=0";
      ttl_zero = true;
    }
    options = amp == std::string_view::npos ? "" : options.substr(amp + 1);
  }
  if (!ttl_zero) return "LCM URL '" + std::string(url) + "': udpm needs an explicit ttl=0";
  return "";
}

}  // namespace palace::msgs
