// The fully nonlinear solitary wave (cases/stream_function_wave.hpp) checked by what it must
// satisfy rather than by stored outputs: the surface conditions between the collocation
// points, still water in the trough, convergence in the number of modes and the wavelength,
// the small-amplitude limit, and the exact relation between speed and tail decay.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "isph/cases/solitary_wave.hpp"
#include "isph/cases/stream_function_wave.hpp"

namespace {

using isph::StreamFunctionSolitaryWave;

// psi = -Q and Bernoulli hold on the interpolated surface at points between the collocation
// points (they are imposed only at x_m = m L / 2N), and the trough is still water.
TEST(SolitaryWaveExact, SurfaceConditionsHoldBetweenCollocationPoints) {
  const StreamFunctionSolitaryWave w(0.2);
  const double half = 0.5 * w.wavelength();
  double kin = 0.0, dyn = 0.0;
  for (int i = 0; i < 997; ++i) {
    const double x = (i + 0.41) / 997.0 * half;
    kin = std::max(kin, std::abs(w.kinematic_residual(x)));
    dyn = std::max(dyn, std::abs(w.dynamic_residual(x)));
  }
  EXPECT_LT(kin, 1e-9);
  EXPECT_LT(dyn, 1e-9);
  EXPECT_LT(w.trough_velocity(), 1e-8);
  EXPECT_NEAR(w.elevation(0.0), 0.2, 1e-12);
  EXPECT_NEAR(w.elevation(half), 0.0, 1e-12);
  // Zero pressure on the surface, hydrostatic pressure in the trough.
  for (double x : {0.0, 0.7, 2.3, 5.0})
    EXPECT_NEAR(w.pressure(x, 1.0 + w.elevation(x)), 0.0, 1e-9) << x;
  for (double y : {0.0, 0.4, 0.9}) EXPECT_NEAR(w.pressure(0.999 * half, y), 1.0 - y, 1e-8) << y;
  // Far from the crest (beyond half a wavelength) the fluid is at rest.
  EXPECT_EQ(w.velocity(half + 1.0, 0.5).x, 0.0);
}

// More modes and a longer wave change the speed by less than 1e-8.
TEST(SolitaryWaveExact, ConvergedInModesAndWavelength) {
  const StreamFunctionSolitaryWave base(0.2);
  const StreamFunctionSolitaryWave finer(0.2, 100, 30.0);
  EXPECT_NEAR(base.celerity(), finer.celerity(), 1e-8);
  for (double x : {0.0, 1.0, 3.0}) EXPECT_NEAR(base.elevation(x), finer.elevation(x), 1e-8) << x;
}

// Small amplitude: c^2 / (g d) - (1 + H/d) is of second order in H/d (doubling H multiplies it
// by 4 within 5 %, and it is below (H/d)^2), and the profile differs from the first-order
// H sech^2(sqrt(3H / 4d^3) x) by O(H/d) of H (doubling H doubles it within 15 %).
TEST(SolitaryWaveExact, SmallAmplitudeLimitIsTheFirstOrderWave) {
  auto speed_error = [](double e) {
    const StreamFunctionSolitaryWave w(e);
    return w.celerity() * w.celerity() - (1.0 + e);
  };
  auto shape_error = [](double e) {
    const StreamFunctionSolitaryWave w(e);
    const double k = std::sqrt(0.75 * e);
    double worst = 0.0;
    for (int i = 0; i <= 400; ++i) {
      const double x = i * 0.01 / k, s = 1.0 / std::cosh(k * x);
      worst = std::max(worst, std::abs(w.elevation(x) / e - s * s));
    }
    return worst;
  };
  const double s1 = speed_error(0.01), s2 = speed_error(0.02);
  EXPECT_LT(std::abs(s1), 0.01 * 0.01);
  EXPECT_NEAR(s2 / s1, 4.0, 0.2);
  const double p1 = shape_error(0.01), p2 = shape_error(0.02);
  EXPECT_LT(p1, 0.05);
  EXPECT_NEAR(p2 / p1, 2.0, 0.3);
}

// Far from the crest the wave is a linear disturbance of the uniform stream; in the frame of
// the wave, a steady decaying mode e^{-kappa x} cos(kappa y) satisfies c^2 phi_xx + g phi_y = 0
// on y = d only if c^2 / (g d) = tan(kappa d) / (kappa d). The decay rate read off the
// computed tail must give back the computed speed within 5e-4 (the first-order speed,
// c^2 = g (d + H), is 2e-3 off at H/d = 0.2), at H/d = 0.2 and 0.4. The tail is read where it
// is small (eta < 1e-3 H, so nonlinear terms are small) and far from half the wavelength,
// where the periodic wave's next crest adds its own tail (measured: 1.3e-5 and 1.6e-4).
TEST(SolitaryWaveExact, TailDecayMatchesTheSpeed) {
  for (double e : {0.2, 0.4}) {
    const StreamFunctionSolitaryWave w(e);
    const double x1 = e < 0.3 ? 12.0 : 8.0, x2 = x1 + (e < 0.3 ? 6.0 : 4.0);
    const double kappa = std::log(w.elevation(x1) / w.elevation(x2)) / (x2 - x1);
    const double f2 = w.celerity() * w.celerity();
    EXPECT_NEAR(std::tan(kappa) / kappa, f2, 5e-4 * f2) << "H/d = " << e;
  }
}

// The case's wave: scaled from g = d = 1, crest where the case puts it, the fluid far ahead
// at rest, and the still-water surface far away.
TEST(SolitaryWaveExact, CaseWaveIsScaledFromTheUnitWave) {
  isph::SolitaryWaveSpec spec;
  spec.height = 0.08;
  spec.depth = 0.4;
  spec.crest_x = 3.0;
  spec.still_water_level = 0.4;
  const double g = 9.81;
  const isph::SolitaryWave wave(spec, g);
  const StreamFunctionSolitaryWave unit(0.2);
  EXPECT_NEAR(wave.celerity(), unit.celerity() * std::sqrt(g * 0.4), 1e-12);
  EXPECT_NEAR(wave.surface(3.0), 0.48, 1e-12);
  EXPECT_NEAR(wave.elevation(3.0 + 0.4 * 1.5), 0.4 * unit.elevation(1.5), 1e-12);
  EXPECT_NEAR(wave.velocity({3.0 + 0.4, 0.2}).x, std::sqrt(g * 0.4) * unit.velocity(1.0, 0.5).x,
              1e-12);
  EXPECT_NEAR(*wave.pressure({3.0, 0.0}, 1000.0), 1000.0 * g * 0.4 * unit.pressure(0.0, 0.0), 1e-9);
  EXPECT_NEAR(wave.elevation(40.0), 0.0, 1e-15);
  spec.theory = isph::SolitaryTheory::first_order;
  EXPECT_FALSE(isph::SolitaryWave(spec, g).pressure({3.0, 0.0}, 1000.0).has_value());
}

}  // namespace
