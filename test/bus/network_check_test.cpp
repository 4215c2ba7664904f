#include "palace/bus/network_check.hpp"

#include <gtest/gtest.h>

namespace palace::bus {
namespace {

// On this machine (outside a namespace) the default route's interface is up, so the check
// must refuse and name it; inside `unshare -n` with lo up it passes (the udpm tests).
TEST(NetworkCheck, ErrorNamesEveryInterfaceThatIsUp) {
  const auto up = NonLoopbackInterfacesUp();
  const Status st = RequireLoopbackOnlyNetwork();
  EXPECT_EQ(st.ok(), up.empty());
  if (!st.ok()) {
    for (const auto& name : up)
      EXPECT_NE(st.error().message.find(name), std::string::npos) << st.error().message;
    EXPECT_NE(st.error().message.find("unshare -n"), std::string::npos);
  }
}

}  // namespace
}  // namespace palace::bus
