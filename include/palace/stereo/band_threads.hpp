// Row bands on threads, for the stages that split an image into independent bands of rows (the
// matcher, the sub-pixel refinement). The threads are started once, at the first call that
// needs them, and wait between calls, so a frame neither starts threads nor allocates
// (docs/stereo.md, "Allocation"); a thread per band per frame cost both.
#pragma once

#include <memory>

namespace palace::stereo {

class BandThreads {
 public:
  BandThreads();
  ~BandThreads();  // stops and joins the threads
  BandThreads(BandThreads&&) noexcept;
  BandThreads& operator=(BandThreads&&) noexcept;

  // Calls band(i) for i in [0, bands): band 0 on the calling thread, the others on the kept
  // threads (bands − 1 of them, started when first needed), all done before it returns. One
  // call at a time per object.
  template <class Band>
  void Run(int bands, const Band& band) {
    if (bands <= 1) {
      band(0);
      return;
    }
    RunErased(
        bands, [](const void* b, int i) { (*static_cast<const Band*>(b))(i); }, &band);
  }

 private:
  using Call = void (*)(const void* band, int index);
  void RunErased(int bands, Call call, const void* band);

  struct Pool;
  std::unique_ptr<Pool> m_pool;
};

}  // namespace palace::stereo
