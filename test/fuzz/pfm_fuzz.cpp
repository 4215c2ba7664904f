// Portable Float Map files (palace/core/pfm.hpp, ParsePfm = ReadPfm of a file's bytes). An image
// that parses must hold width·height·channels floats.
#include "fuzz_support.hpp"
#include "palace/core/pfm.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto image = palace::ParsePfm(palace::fuzz::AsText(data, size), "fuzz.pfm");
  if (!image) return 0;
  PALACE_FUZZ_CHECK(image->channels == 1 || image->channels == 3);
  PALACE_FUZZ_CHECK(image->width > 0 && image->height > 0);
  PALACE_FUZZ_CHECK(image->data.size() == static_cast<std::size_t>(image->width) *
                                              static_cast<std::size_t>(image->height) *
                                              static_cast<std::size_t>(image->channels));
  (void)image->at(image->width - 1, image->height - 1, image->channels - 1);
  return 0;
}
