#include "palace/bus/network_check.hpp"

#include <ifaddrs.h>
#include <net/if.h>

namespace palace::bus {

std::set<std::string> NonLoopbackInterfacesUp() {
  std::set<std::string> names;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return {"(getifaddrs failed)"};
  for (const ifaddrs* a = list; a != nullptr; a = a->ifa_next)
    if ((a->ifa_flags & IFF_UP) && !(a->ifa_flags & IFF_LOOPBACK)) names.insert(a->ifa_name);
  freeifaddrs(list);
  return names;
}

Status RequireLoopbackOnlyNetwork() {
  const auto up = NonLoopbackInterfacesUp();
  if (up.empty()) return Status::Ok();
  std::string names;
  for (const auto& n : up)
    names += (names.empty() ? "" : ", ") + n;
  return MakeError(ErrorCode::kFailedPrecondition,
                   "refusing to use udpm: interfaces up besides loopback: " + names +
                       " (run inside a loopback-only network namespace: unshare -n, see "
                       "docs/messages.md)");
}

}  // namespace palace::bus
