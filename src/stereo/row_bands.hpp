// Row bands on threads, for the stages that split an image into independent bands of rows (the
// matcher, the sub-pixel refinement). Internal to palace::stereo.
#pragma once

#include <thread>
#include <vector>

namespace palace::stereo::detail {

// Calls band(i) for i in [0, bands): band 0 on the calling thread, the others on their own
// threads, all joined before it returns.
template <class Band>
void RunBands(int bands, const Band& band) {
  if (bands <= 1) {
    band(0);
    return;
  }
  std::vector<std::thread> workers;
  workers.reserve(static_cast<std::size_t>(bands - 1));
  for (int i = 1; i < bands; ++i)
    workers.emplace_back(band, i);
  band(0);
  for (auto& w : workers)
    w.join();
}

}  // namespace palace::stereo::detail
