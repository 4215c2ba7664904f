// Non-owning views of row-major images, and an owning image that hands them out.
//
// Pixel (0, 0) is the centre of the top-left pixel; x (column) grows right, y (row) down.
// A view never allocates; the 10 Hz loop passes views into buffers allocated at start-up.
#pragma once

#include <cassert>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace palace {

template <typename Pixel>
class ImageView {
 public:
  ImageView() = default;
  // stride_px: distance between row starts, in pixels (>= width_px).
  ImageView(Pixel* data, int width_px, int height_px, std::ptrdiff_t stride_px)
      : m_data(data), m_width(width_px), m_height(height_px), m_stride(stride_px) {
    assert(width_px >= 0 && height_px >= 0 && stride_px >= width_px);
  }
  ImageView(Pixel* data, int width_px, int height_px)
      : ImageView(data, width_px, height_px, width_px) {}

  // A view of const pixels converts implicitly from a view of mutable ones.
  template <typename Other>
  requires(std::is_same_v<const Other, Pixel> && !std::is_same_v<Other, Pixel>)
      ImageView(const ImageView<Other>& other)  // NOLINT
      : m_data(other.data()),
        m_width(other.width()),
        m_height(other.height()),
        m_stride(other.stride()) {}

  int width() const { return m_width; }
  int height() const { return m_height; }
  std::ptrdiff_t stride() const { return m_stride; }
  bool empty() const { return m_width == 0 || m_height == 0; }
  Pixel* data() const { return m_data; }

  Pixel* row(int y) const {
    assert(y >= 0 && y < m_height);
    return m_data + static_cast<std::ptrdiff_t>(y) * m_stride;
  }
  Pixel& operator()(int x, int y) const {
    assert(x >= 0 && x < m_width);
    return row(y)[x];
  }
  bool Contains(double x, double y) const {
    return x >= -0.5 && y >= -0.5 && x < m_width - 0.5 && y < m_height - 0.5;
  }

 private:
  Pixel* m_data = nullptr;
  int m_width = 0;
  int m_height = 0;
  std::ptrdiff_t m_stride = 0;
};

// An owning, contiguous image. Allocates only in its constructor and Resize().
template <typename Pixel>
class Image {
 public:
  Image() = default;
  Image(int width_px, int height_px, Pixel fill = Pixel{})
      : m_width(width_px),
        m_height(height_px),
        m_pixels(static_cast<std::size_t>(width_px) * static_cast<std::size_t>(height_px), fill) {}

  void Resize(int width_px, int height_px, Pixel fill = Pixel{}) {
    m_width = width_px;
    m_height = height_px;
    m_pixels.assign(static_cast<std::size_t>(width_px) * static_cast<std::size_t>(height_px), fill);
  }
  int width() const { return m_width; }
  int height() const { return m_height; }
  bool empty() const { return m_pixels.empty(); }
  Pixel* data() { return m_pixels.data(); }
  const Pixel* data() const { return m_pixels.data(); }
  Pixel& operator()(int x, int y) { return view()(x, y); }
  const Pixel& operator()(int x, int y) const { return view()(x, y); }

  ImageView<Pixel> view() { return {m_pixels.data(), m_width, m_height}; }
  ImageView<const Pixel> view() const { return {m_pixels.data(), m_width, m_height}; }

 private:
  int m_width = 0;
  int m_height = 0;
  std::vector<Pixel> m_pixels;
};

using ImageU8 = Image<std::uint8_t>;
using ImageF32 = Image<float>;
using ImageViewU8 = ImageView<std::uint8_t>;
using ConstImageViewU8 = ImageView<const std::uint8_t>;
using ImageViewF32 = ImageView<float>;
using ConstImageViewF32 = ImageView<const float>;

}  // namespace palace
