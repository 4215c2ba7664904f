#include "palace/sim/wind.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "palace/core/frames.hpp"

namespace palace::sim {
namespace {

TEST(DrydenScales, LowAltitudeFormsAt12m) {
  auto s = DrydenLowAltitude(12.0, TurbulenceLevel::kModerate);
  ASSERT_TRUE(s);
  const double h_ft = 12.0 / 0.3048;
  const double base = 0.177 + 0.000823 * h_ft;
  EXPECT_NEAR(s->L_u_m, 12.0 / std::pow(base, 1.2), 1e-12);
  EXPECT_NEAR(s->L_u_m, 78.4, 0.5);  // 257 ft
  EXPECT_DOUBLE_EQ(s->L_w_m, 12.0);
  EXPECT_NEAR(s->sigma_w_mps, 0.1 * 30.0 * 1852.0 / 3600.0, 1e-12);  // 1.54 m/s
  EXPECT_NEAR(s->sigma_u_mps / s->sigma_w_mps, 1.0 / std::pow(base, 0.4), 1e-12);
  EXPECT_FALSE(DrydenLowAltitude(0.0, TurbulenceLevel::kLight));
  EXPECT_FALSE(DrydenLowAltitude(std::nan(""), TurbulenceLevel::kLight));
}

TEST(DrydenScales, SpectraIntegrateToTheVariance) {
  // ∫0^∞ Φ dω = σ² for both forms (trapezoid in x = atan(Tω) to cover the tail).
  for (int form = 0; form < 2; ++form) {
    double sum = 0;
    const int n = 200000;
    const double L = 20, V = 5, T = L / V;
    for (int i = 0; i < n; ++i) {
      const double x = (i + 0.5) * (kPi / 2) / n;
      const double w = std::tan(x) / T;
      const double dw = (kPi / 2) / n / (T * std::cos(x) * std::cos(x));
      sum += (form == 0 ? DrydenPsdLongitudinal(w, 2.0, L, V) : DrydenPsdTransverse(w, 2.0, L, V)) *
             dw;
    }
    EXPECT_NEAR(sum, 4.0, 1e-3) << form;
  }
}

// Welch's one-sided PSD in (m/s)²/Hz at bins k_lo..k_hi of N-sample Hann segments, 50 % overlap.
std::vector<double> WindTestWelch(const std::vector<double>& x, int N, double fs_hz, int k_lo,
                                  int k_hi) {
  std::vector<double> w(static_cast<std::size_t>(N)), c(w.size()), s(w.size());
  double w2 = 0;
  for (int n = 0; n < N; ++n) {
    w[static_cast<std::size_t>(n)] = 0.5 - 0.5 * std::cos(2 * kPi * n / N);
    w2 += w[static_cast<std::size_t>(n)] * w[static_cast<std::size_t>(n)];
    c[static_cast<std::size_t>(n)] = std::cos(2 * kPi * n / N);
    s[static_cast<std::size_t>(n)] = std::sin(2 * kPi * n / N);
  }
  std::vector<double> psd(static_cast<std::size_t>(k_hi - k_lo + 1), 0.0);
  int segments = 0;
  std::vector<double> seg(w.size());
  for (std::size_t start = 0; start + w.size() <= x.size(); start += w.size() / 2, ++segments) {
    double mean = 0;
    for (int n = 0; n < N; ++n)
      mean += x[start + static_cast<std::size_t>(n)];
    mean /= N;
    for (int n = 0; n < N; ++n) {
      seg[static_cast<std::size_t>(n)] =
          (x[start + static_cast<std::size_t>(n)] - mean) * w[static_cast<std::size_t>(n)];
    }
    for (int k = k_lo; k <= k_hi; ++k) {
      double re = 0, im = 0;
      std::size_t idx = 0;
      for (int n = 0; n < N; ++n) {
        re += seg[static_cast<std::size_t>(n)] * c[idx];
        im -= seg[static_cast<std::size_t>(n)] * s[idx];
        idx = (idx + static_cast<std::size_t>(k)) % static_cast<std::size_t>(N);
      }
      psd[static_cast<std::size_t>(k - k_lo)] += 2.0 * (re * re + im * im) / (fs_hz * w2);
    }
  }
  for (double& p : psd)
    p /= segments;
  return psd;
}

// The generated gusts against the Dryden forms: per-axis variance within ±10 % and the Welch PSD
// averaged over 6 log-spaced bands of 0.05–2 Hz within ±20 %. RMAX hover at 12 m, moderate
// turbulence, V floored at 5 m/s, 100 Hz, 6 h of gusts (seed 7): deterministic.
TEST(WindModel, GustSpectraAndVariancesMatchDryden) {
  WindOptions options;
  options.level = TurbulenceLevel::kModerate;
  options.seed = 7;
  auto wind = WindModel::Create(options);
  ASSERT_TRUE(wind);
  const double fs_hz = 100.0, h_m = 12.0, V = 5.0;
  const int warmup = 60 * 100, n = 6 * 3600 * 100;
  std::vector<double> gust[3];
  for (auto& g : gust)
    g.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < warmup + n; ++i) {
    ASSERT_TRUE(wind->Step(h_m, 0.0).ok());
    if (i < warmup) continue;
    for (int a = 0; a < 3; ++a)
      gust[a].push_back(wind->gust_uvw_mps()[a]);
  }
  const DrydenScales s = *DrydenLowAltitude(h_m, TurbulenceLevel::kModerate);
  const double sigma[3] = {s.sigma_u_mps, s.sigma_v_mps, s.sigma_w_mps};
  const double L[3] = {s.L_u_m, s.L_v_m, s.L_w_m};
  const char* names[3] = {"u", "v", "w"};
  const int N = 8192;
  const int k_lo = static_cast<int>(std::ceil(0.05 * N / fs_hz));
  const int k_hi = static_cast<int>(std::floor(2.0 * N / fs_hz));
  for (int a = 0; a < 3; ++a) {
    double var = 0;
    for (double g : gust[a])
      var += g * g;
    var /= n;
    std::printf("[vehicle] Dryden %s: sigma %.3f m/s (model %.3f), L %.1f m\n", names[a],
                std::sqrt(var), sigma[a], L[a]);
    EXPECT_NEAR(var / (sigma[a] * sigma[a]), 1.0, 0.10) << names[a];
    const std::vector<double> psd = WindTestWelch(gust[a], N, fs_hz, k_lo, k_hi);
    const double f_edges[7] = {0.05, 0.0919, 0.169, 0.311, 0.572, 1.05, 2.0};
    for (int b = 0; b < 6; ++b) {
      double measured = 0, model = 0;
      int bins = 0;
      for (int k = k_lo; k <= k_hi; ++k) {
        const double f = k * fs_hz / N;
        if (f < f_edges[b] || f >= f_edges[b + 1]) continue;
        const double omega = 2 * kPi * f;
        const double phi = a == 0 ? DrydenPsdLongitudinal(omega, sigma[a], L[a], V)
                                  : DrydenPsdTransverse(omega, sigma[a], L[a], V);
        model += 2 * kPi * phi;  // per rad/s → per Hz
        measured += psd[static_cast<std::size_t>(k - k_lo)];
        ++bins;
      }
      ASSERT_GT(bins, 0);
      std::printf("[vehicle] Dryden %s PSD %.3f-%.3f Hz: measured/model %.3f\n", names[a],
                  f_edges[b], f_edges[b + 1], measured / model);
      EXPECT_NEAR(measured / model, 1.0, 0.20) << names[a] << " band " << b;
    }
  }
}

TEST(WindModel, NoTurbulenceIsTheSteadyWind) {
  WindOptions options;
  options.steady_inertial_mps = {3, -4, 0};
  auto wind = WindModel::Create(options);
  ASSERT_TRUE(wind);
  for (int i = 0; i < 100; ++i)
    ASSERT_TRUE(wind->Step(12.0, 1.0).ok());
  EXPECT_EQ(wind->wind_inertial_mps(), Eigen::Vector3d(3, -4, 0));
}

TEST(WindModel, W20OverrideScalesTheGusts) {
  WindOptions a, b;
  a.level = TurbulenceLevel::kModerate;
  b.level = TurbulenceLevel::kNone;
  b.w20_override_mps = 0.5 * W20Mps(TurbulenceLevel::kModerate);
  auto wa = WindModel::Create(a);
  auto wb = WindModel::Create(b);
  ASSERT_TRUE(wa && wb);
  for (int i = 0; i < 1000; ++i) {
    ASSERT_TRUE(wa->Step(12.0, 0.0).ok());
    ASSERT_TRUE(wb->Step(12.0, 0.0).ok());
  }
  EXPECT_NEAR((wb->gust_uvw_mps() - 0.5 * wa->gust_uvw_mps()).norm(), 0.0, 1e-12);
  EXPECT_FALSE(DrydenLowAltitudeW20(12.0, -1.0));
}

TEST(WindModel, RefusesBadInputs) {
  WindOptions options;
  options.steady_inertial_mps.x() = std::nan("");
  EXPECT_FALSE(WindModel::Create(options));
  options = WindOptions{};
  options.step_us = 0;
  EXPECT_FALSE(WindModel::Create(options));
  options = WindOptions{};
  options.level = TurbulenceLevel::kSevere;
  auto wind = WindModel::Create(options);
  ASSERT_TRUE(wind);
  EXPECT_FALSE(wind->Step(std::nan(""), 1.0).ok());
  EXPECT_FALSE(wind->Step(12.0, std::nan("")).ok());
  EXPECT_FALSE(wind->Step(-1.0, 1.0).ok());
  EXPECT_EQ(wind->gust_uvw_mps(), Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace palace::sim
