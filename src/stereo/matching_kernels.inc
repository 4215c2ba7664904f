// Kernel bodies of matching_kernels.cpp, compiled once per instruction set: that file includes
// this one three times, each time inside its own namespace and `#pragma GCC target`, so every
// vector operation below is built for that ISA (GCC does not re-optimise a body built for the
// baseline when it is inlined into a wider target; broadcasts, for one, stay lane-by-lane).
// PALACE_KERNEL_ISA names the build: 0 baseline, 1 AVX2, 2 AVX-512 (GCC's C++ front end does
// not update __AVX2__ and friends after a target pragma, so the including file says). No
// includes here.

// GCC vector extensions lowered to what the enclosing target has. The x86 builds use 16 lanes
// of 16 bits (the AVX-512 build keeps 256-bit vectors: 512-bit ones measured 10 % slower on the
// AMD Zen 4 here, which splits them in two). The portable build uses 8, the width of an SSE2 or
// NEON register: GCC lowers wider generic vectors on those partly lane by lane (the semi-global
// row on aarch64 came out mostly scalar), and on x86-64 the portable build (SSE2) measured 8.7×
// the AVX-512 build's time with them, 3.2× with 8 lanes. The lane count changes no result.
#if PALACE_KERNEL_ISA >= 1
using Vec = std::uint16_t __attribute__((vector_size(32)));
constexpr int kLanes = 16;
const Vec kIota = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};
#else
using Vec = std::uint16_t __attribute__((vector_size(16)));
constexpr int kLanes = 8;
const Vec kIota = {0, 1, 2, 3, 4, 5, 6, 7};
#endif

PALACE_INLINE Vec Load(const std::uint16_t* p) {
  Vec v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
PALACE_INLINE void Store(std::uint16_t* p, Vec v) {
  std::memcpy(p, &v, sizeof v);
}
PALACE_INLINE Vec Min(Vec a, Vec b) {
  return a < b ? a : b;
}
PALACE_INLINE Vec Splat(std::uint16_t s) {
  return Vec{} + s;
}
#if PALACE_KERNEL_ISA >= 1
// phminposuw: the minimum of eight lanes in one instruction.
PALACE_INLINE std::uint16_t HorizontalMin(Vec v) {
  const auto w = __builtin_bit_cast(__m256i, v);
  const __m128i half = _mm_min_epu16(_mm256_castsi256_si128(w), _mm256_extracti128_si256(w, 1));
  return static_cast<std::uint16_t>(_mm_cvtsi128_si32(_mm_minpos_epu16(half)));
}
#else
// Three halvings, each a shuffle and a lane-wise min (NEON's uminv does it in one; GCC finds
// neither form from a loop over the lanes).
PALACE_INLINE std::uint16_t HorizontalMin(Vec v) {
  v = Min(v, __builtin_shufflevector(v, v, 4, 5, 6, 7, 0, 1, 2, 3));
  v = Min(v, __builtin_shufflevector(v, v, 2, 3, 0, 1, 6, 7, 4, 5));
  v = Min(v, __builtin_shufflevector(v, v, 1, 0, 3, 2, 5, 4, 7, 6));
  return v[0];
}
#endif

// Lanes of v equal to s as a mask of two bits per lane (lane i: bits 2i and 2i + 1), the layout
// of a byte mask.
PALACE_INLINE std::uint32_t EqualMask(Vec v, Vec s) {
#if PALACE_KERNEL_ISA >= 1
  return static_cast<std::uint32_t>(_mm256_movemask_epi8(__builtin_bit_cast(__m256i, Vec(v == s))));
#else
  // Each lane's two bits in place, then gathered by three halvings (the bits are disjoint).
  const Vec bits = {3, 3 << 2, 3 << 4, 3 << 6, 3 << 8, 3 << 10, 3 << 12, 3 << 14};
  Vec m = Vec(v == s) & bits;
  m |= __builtin_shufflevector(m, m, 4, 5, 6, 7, 0, 1, 2, 3);
  m |= __builtin_shufflevector(m, m, 2, 3, 0, 1, 6, 7, 4, 5);
  m |= __builtin_shufflevector(m, m, 1, 0, 3, 2, 5, 4, 7, 6);
  return m[0];
#endif
}

// Winner-take-all over c[k_min … D): see WinnerTakeAllRow.
PALACE_INLINE void DecidePixel(const std::uint16_t* __restrict c, int D, int k_min,
                               std::int32_t* best_k, std::uint32_t* best, std::uint32_t* second) {
  const Vec none = Splat(0xffff), lo = Splat(static_cast<std::uint16_t>(k_min));
  const Vec step = Splat(static_cast<std::uint16_t>(kLanes));
  Vec m = none;
  if (k_min == 0) {
    for (int j = 0; j < D; j += kLanes)
      m = Min(m, Load(c + j));
  } else {
    Vec k = kIota;
    for (int j = 0; j < D; j += kLanes, k += step)
      m = Min(m, k >= lo ? Load(c + j) : none);
  }
  const std::uint16_t b = HorizontalMin(m);
  // The first k ≥ k_min holding it.
  const Vec bv = Splat(b);
  int bk = D - 1;
  for (int j = k_min & ~(kLanes - 1); j < D; j += kLanes) {
    std::uint32_t mask = EqualMask(Load(c + j), bv);
    if (j < k_min) mask &= ~0u << (2 * (k_min - j));
    if (mask != 0) {
      bk = j + __builtin_ctz(mask) / 2;
      break;
    }
  }
  // Excluded: k < k_min and bk − 1 … bk + 1, i.e. k − (bk − 1) < 3 in wrapping arithmetic.
  const Vec near_low = Splat(static_cast<std::uint16_t>(bk - 1)), three = Splat(3);
  Vec s = none, k = kIota;
  for (int j = 0; j < D; j += kLanes, k += step) {
    const auto keep = (k >= lo) & ((k - near_low) >= three);
    s = Min(s, keep ? Load(c + j) : none);
  }
  const std::uint16_t sm = HorizontalMin(s);
  *best_k = bk;
  *best = b;
  *second = sm == 0xffff ? 0xffffffffu : sm;
}

// Folds pixel x's costs c[k] into the right image's best matches: right pixel x − d (d = D − 1 − k)
// keeps the lowest cost, the lowest d on ties. Pixels must come in descending x, so that a tie
// (a later, lower d) replaces.
PALACE_INLINE void FoldRightMatches(const std::uint16_t* __restrict c, int D, int x, int k_min,
                                    RightMatches right) {
  std::uint16_t* __restrict best_cost = right.cost + (x - D + 1);
  std::uint16_t* __restrict best_d = right.d + (x - D + 1);
  const Vec step = Splat(static_cast<std::uint16_t>(kLanes));
  const Vec lo = Splat(static_cast<std::uint16_t>(k_min));
  const Vec top = Splat(static_cast<std::uint16_t>(D - 1));
  Vec k = kIota;
  for (int j = 0; j < D; j += kLanes, k += step) {
    const Vec cj = Load(c + j), old = Load(best_cost + j);
    const auto take = (cj <= old) & (k >= lo);
    Store(best_cost + j, take ? cj : old);
    Store(best_d + j, take ? top - k : Load(best_d + j));
  }
}

// One path step for kLanes disparities from j: C + min(prev[k], prev[k ± 1] + p1, jump) − m.
PALACE_INLINE Vec PathStep(Vec C, const std::uint16_t* prev, Vec p1, Vec jump, Vec m) {
  const Vec neighbour = Min(Load(prev - 1), Load(prev + 1)) + p1;
  return C + (Min(Min(Load(prev), neighbour), jump) - m);
}

void CensusRow(const std::uint8_t* const rows[5], int W, std::uint32_t* __restrict out) {
  const std::uint8_t* __restrict centre = rows[2] + 2;
  for (int x = 0; x < W; ++x)
    out[x] = 0;
  int bit = 23;
  for (int dy = 0; dy < 5; ++dy) {
    for (int dx = 0; dx < 5; ++dx) {
      if (dy == 2 && dx == 2) continue;
      const std::uint8_t* __restrict n = rows[dy] + dx;
      const auto b = static_cast<unsigned>(bit--);
      for (int x = 0; x < W; ++x)
        out[x] |= static_cast<std::uint32_t>(n[x] < centre[x]) << b;
    }
  }
}

#if PALACE_KERNEL_ISA >= 1
PALACE_INLINE unsigned PopCount(std::uint32_t v) {
  return static_cast<unsigned>(__builtin_popcount(v));
}
#else
// Bit counting in the lanes' own arithmetic, which the loop below vectorises on any CPU (GCC
// leaves __builtin_popcount there scalar on SSE2 and on aarch64, one value at a time).
PALACE_INLINE unsigned PopCount(std::uint32_t v) {
  v = v - ((v >> 1) & 0x55555555u);
  v = (v & 0x33333333u) + ((v >> 2) & 0x33333333u);
  v = (v + (v >> 4)) & 0x0f0f0f0fu;
  v += v >> 8;
  v += v >> 16;
  return v & 0x3fu;
}
#endif

void UpdateCensusColumns(std::uint16_t* __restrict colsum, std::uint8_t* __restrict ring_row,
                         const std::uint32_t* __restrict left,
                         const std::uint32_t* __restrict right_padded, int W, int D) {
  for (int x = 0; x < W; ++x) {
    const auto o = static_cast<std::ptrdiff_t>(x) * D;
    std::uint16_t* __restrict c = colsum + o;
    std::uint8_t* __restrict h_old = ring_row + o;
    const std::uint32_t* __restrict r = right_padded + x + 1;
    const std::uint32_t l = left[x];
    for (int k = 0; k < D; ++k) {
      const auto h = static_cast<std::uint8_t>(PopCount(l ^ r[k]));
      c[k] = static_cast<std::uint16_t>(c[k] + h - h_old[k]);
      h_old[k] = h;
    }
  }
}

void UpdateSadColumns(std::uint16_t* __restrict colsum, std::uint8_t* __restrict ring_row,
                      const std::uint8_t* __restrict left,
                      const std::uint8_t* __restrict right_padded, int W, int D) {
  for (int x = 0; x < W; ++x) {
    const auto o = static_cast<std::ptrdiff_t>(x) * D;
    std::uint16_t* __restrict c = colsum + o;
    std::uint8_t* __restrict h_old = ring_row + o;
    const std::uint8_t* __restrict r = right_padded + x + 1;
    const std::uint8_t l = left[x];
    for (int k = 0; k < D; ++k) {
      const auto h = static_cast<std::uint8_t>(std::max(l, r[k]) - std::min(l, r[k]));  // |l − r|
      c[k] = static_cast<std::uint16_t>(c[k] + h - h_old[k]);
      h_old[k] = h;
    }
  }
}

void WindowSums(const std::uint16_t* __restrict colsum, int W, int D, int r,
                std::uint16_t* __restrict cost) {
  std::uint16_t* __restrict first = cost + static_cast<std::ptrdiff_t>(r) * D;
  for (int k = 0; k < D; ++k)
    first[k] = 0;
  for (int x = 0; x <= 2 * r; ++x) {
    const std::uint16_t* __restrict c = colsum + static_cast<std::ptrdiff_t>(x) * D;
    for (int k = 0; k < D; ++k)
      first[k] = static_cast<std::uint16_t>(first[k] + c[k]);
  }
  for (int x = r + 1; x < W - r; ++x) {
    const std::uint16_t* __restrict prev = cost + static_cast<std::ptrdiff_t>(x - 1) * D;
    const std::uint16_t* __restrict add = colsum + static_cast<std::ptrdiff_t>(x + r) * D;
    const std::uint16_t* __restrict sub = colsum + static_cast<std::ptrdiff_t>(x - r - 1) * D;
    std::uint16_t* __restrict out = cost + static_cast<std::ptrdiff_t>(x) * D;
    for (int k = 0; k < D; ++k)
      out[k] = static_cast<std::uint16_t>(prev[k] + add[k] - sub[k]);
  }
}

void WinnerTakeAllRow(const std::uint16_t* __restrict cost, int W, int D, int r,
                      std::int32_t* __restrict best_k, std::uint32_t* __restrict best,
                      std::uint32_t* __restrict second) {
  for (int x = r; x < W - r; ++x)
    DecidePixel(cost + static_cast<std::ptrdiff_t>(x) * D, D, std::max(0, D - 1 - (x - r)),
                best_k + x, best + x, second + x);
}

void RightBestRow(const std::uint16_t* __restrict cost, int W, int D, int r, RightMatches right) {
  for (int x = W - r - 1; x >= r; --x)
    FoldRightMatches(cost + static_cast<std::ptrdiff_t>(x) * D, D, x, std::max(0, D - 1 - (x - r)),
                     right);
}

// kPaths: 1 + the paths from the row above (2: straight down only; 4: and both diagonals), fixed
// at compile time so that the loop over them unrolls. kWarmUp: the paths from above alone (a
// band's warm-up row, see SemiGlobalRow): no left → right path, no sum, no backward pass.
template <int kPaths, bool kWarmUp>
PALACE_INLINE void SemiGlobalRowPaths(const std::uint16_t* __restrict cost, int D, int x0, int x1,
                                      std::uint16_t p1, std::uint16_t p2, bool first_row,
                                      SemiGlobalRows* rows, RightMatches right,
                                      std::uint16_t* __restrict path_sum,
                                      std::int32_t* __restrict best_k,
                                      std::uint32_t* __restrict best,
                                      std::uint32_t* __restrict second) {
  const int S = PathStride(D);
  const Vec p1v = Splat(p1);
  std::uint16_t* __restrict cur = rows->top[rows->current];
  std::uint16_t* __restrict cur_min = rows->top_min[rows->current];
  const std::uint16_t* __restrict above = rows->top[1 - rows->current];
  const std::uint16_t* __restrict above_min = rows->top_min[1 - rows->current];
  const std::uint16_t* zero = rows->zero + kPathGuard;
  auto offset = [S](int x, int p) {
    return (static_cast<std::ptrdiff_t>(x) * 3 + p) * S + kPathGuard;
  };
  std::uint16_t* h[2] = {rows->horizontal + kPathGuard, rows->horizontal + S + kPathGuard};

  // Forward: left → right and the three paths from the row above. A restarting path reads the
  // zero row with minimum 0, which makes its step exactly C.
  std::uint16_t lr_min = 0;
  for (int x = x0; x < x1; ++x) {
    const std::uint16_t* C = cost + static_cast<std::ptrdiff_t>(x) * D;
    const std::uint16_t* prev[4] = {
        x == x0 ? zero : h[(x - x0 + 1) & 1],
        first_row ? zero : above + offset(x, 0),
        first_row || x == x0 ? zero : above + offset(x - 1, 1),
        first_row || x == x1 - 1 ? zero : above + offset(x + 1, 2),
    };
    const std::uint16_t prev_min[4] = {
        x == x0 ? std::uint16_t{0} : lr_min,
        first_row ? std::uint16_t{0} : above_min[x * 3 + 0],
        first_row || x == x0 ? std::uint16_t{0} : above_min[(x - 1) * 3 + 1],
        first_row || x == x1 - 1 ? std::uint16_t{0} : above_min[(x + 1) * 3 + 2],
    };
    std::uint16_t* out[4] = {h[(x - x0) & 1], cur + offset(x, 0), cur + offset(x, 1),
                             cur + offset(x, 2)};
    Vec m[kPaths], jump[kPaths], mn[kPaths];
    constexpr int kFirst = kWarmUp ? 1 : 0;
    for (int p = kFirst; p < kPaths; ++p) {
      m[p] = Splat(prev_min[p]);
      jump[p] = Splat(static_cast<std::uint16_t>(prev_min[p] + p2));
      mn[p] = Splat(0xffff);
    }
    std::uint16_t* s = path_sum + static_cast<std::ptrdiff_t>(x) * D;
    for (int j = 0; j < D; j += kLanes) {
      const Vec c = Load(C + j);
      Vec sum{};
      for (int p = kFirst; p < kPaths; ++p) {
        const Vec v = PathStep(c, prev[p] + j, p1v, jump[p], m[p]);
        Store(out[p] + j, v);
        mn[p] = Min(mn[p], v);
        sum += v;
      }
      if constexpr (!kWarmUp) Store(s + j, sum);
    }
    if constexpr (!kWarmUp) lr_min = HorizontalMin(mn[0]);
    for (int p = 1; p < kPaths; ++p)
      cur_min[x * 3 + p - 1] = HorizontalMin(mn[p]);
  }

  if constexpr (kWarmUp) {
    rows->current = 1 - rows->current;
    return;
  }
  // Backward: right → left, the total, and the decision on it.
  std::uint16_t rl_min = 0;
  for (int x = x1 - 1; x >= x0; --x) {
    const std::uint16_t* C = cost + static_cast<std::ptrdiff_t>(x) * D;
    const std::uint16_t* prev = x == x1 - 1 ? zero : h[(x1 - x) & 1];
    std::uint16_t* out = h[(x1 - 1 - x) & 1];
    const Vec m = Splat(x == x1 - 1 ? std::uint16_t{0} : rl_min);
    const Vec jump = m + Splat(p2);
    Vec mn = Splat(0xffff);
    std::uint16_t* s = path_sum + static_cast<std::ptrdiff_t>(x) * D;
    for (int j = 0; j < D; j += kLanes) {
      const Vec v = PathStep(Load(C + j), prev + j, p1v, jump, m);
      Store(out + j, v);
      mn = Min(mn, v);
      Store(s + j, Load(s + j) + v);
    }
    rl_min = HorizontalMin(mn);
    const int k_min = std::max(0, D - 1 - (x - x0));
    DecidePixel(s, D, k_min, best_k + x, best + x, second + x);
    if (right.cost != nullptr) FoldRightMatches(s, D, x, k_min, right);
  }
  rows->current = 1 - rows->current;
}

void SemiGlobalRow(const std::uint16_t* cost, int D, int x0, int x1, std::uint16_t p1,
                   std::uint16_t p2, bool diagonals, bool first_row, SemiGlobalRows* rows,
                   RightMatches right, std::uint16_t* path_sum, std::int32_t* best_k,
                   std::uint32_t* best, std::uint32_t* second) {
  const bool warm_up = best_k == nullptr;
  if (diagonals && warm_up)
    SemiGlobalRowPaths<4, true>(cost, D, x0, x1, p1, p2, first_row, rows, right, path_sum, best_k,
                                best, second);
  else if (diagonals)
    SemiGlobalRowPaths<4, false>(cost, D, x0, x1, p1, p2, first_row, rows, right, path_sum, best_k,
                                 best, second);
  else if (warm_up)
    SemiGlobalRowPaths<2, true>(cost, D, x0, x1, p1, p2, first_row, rows, right, path_sum, best_k,
                                best, second);
  else
    SemiGlobalRowPaths<2, false>(cost, D, x0, x1, p1, p2, first_row, rows, right, path_sum, best_k,
                                 best, second);
}

// Sub-pixel refinement's column sums (subpixel_refinement.cpp): see RefineColumnSums. Eight
// columns at a time (four in the portable build), the rows innermost so the five sums stay in
// registers.
#if PALACE_KERNEL_ISA >= 1
using VecF = float __attribute__((vector_size(32)));
#else
using VecF = float __attribute__((vector_size(16)));  // the portable width, as Vec
#endif
constexpr int kFloatLanes = static_cast<int>(sizeof(VecF) / sizeof(float));
PALACE_INLINE VecF LoadF(const float* p) {
  VecF v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
PALACE_INLINE void StoreF(float* p, VecF v) {
  std::memcpy(p, &v, sizeof v);
}

void RefineColumnSums(const float* left, const float* right, std::ptrdiff_t step, int rows,
                      int count, const RefineColumns& out) {
  int i = 0;
  for (; i + kFloatLanes <= count; i += kFloatLanes) {
    VecF se = {}, sd = {}, sed = {}, sdd = {}, see = {};
    for (int v = 0; v < rows; ++v) {
      const float* L = left + v * step + i;
      const float* R = right + v * step + i;
      const VecF r0 = LoadF(R), e = LoadF(L) - r0, d = r0 - LoadF(R - 1);
      se += e;
      sd += d;
      sed += e * d;
      sdd += d * d;
      see += e * e;
    }
    StoreF(out.e + i, se);
    StoreF(out.d + i, sd);
    StoreF(out.ed + i, sed);
    StoreF(out.dd + i, sdd);
    StoreF(out.ee + i, see);
  }
  for (; i < count; ++i) {
    float se = 0, sd = 0, sed = 0, sdd = 0, see = 0;
    for (int v = 0; v < rows; ++v) {
      const float* L = left + v * step + i;
      const float* R = right + v * step + i;
      const float e = L[0] - R[0], d = R[0] - R[-1];
      se += e;
      sd += d;
      sed += e * d;
      sdd += d * d;
      see += e * e;
    }
    out.e[i] = se;
    out.d[i] = sd;
    out.ed[i] = sed;
    out.dd[i] = sdd;
    out.ee[i] = see;
  }
}
