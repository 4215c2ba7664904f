// The network rule (docs/messages.md, "Network"): udpm:// traffic must never leave the machine.
// Tests and benchmarks that use udpm run inside a private network namespace with only loopback
// (unshare -n), and check that they are in one before they open a socket.
#pragma once

#include <set>
#include <string>

#include "palace/core/expected.hpp"

namespace palace::bus {

// Names of the interfaces that are up and not loopback, in this process's network namespace
// (getifaddrs; /sys/class/net would show the namespace that mounted /sys).
std::set<std::string> NonLoopbackInterfacesUp();

// Ok when nothing but loopback is up; otherwise an error naming the interfaces.
Status RequireLoopbackOnlyNetwork();

}  // namespace palace::bus
