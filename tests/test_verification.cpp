// Convergence against exact solutions (docs/verification.md) on the two cheapest spacings of
// each table: the error must fall by the factor the full tables justify when dx halves. The
// full tables (three spacings, every source term) are bench/verification.sh.
#include <gtest/gtest.h>

#include <iostream>
#include <string>
#include <vector>

#include "isph/io/case_reader.hpp"
#include "isph/verification/problems.hpp"

namespace {

isph::Case verification_case(const std::string& name, const std::vector<std::string>& sets) {
  return isph::read_case(std::string(ISPH_SOURCE_DIR) + "/cases/verification/" + name + ".toml",
                         sets);
}

struct Pair {
  isph::VerificationRun coarse, fine;
};

Pair run_pair(const std::string& name, isph::Problem problem, double dx,
              std::vector<std::string> sets, double time) {
  Pair out;
  for (double spacing : {dx, dx / 2}) {
    std::vector<std::string> s = sets;
    s.push_back("particles.spacing=" + std::to_string(spacing));
    const isph::VerificationRun run =
        isph::run_verification(verification_case(name, s), problem, {time});
    (spacing == dx ? out.coarse : out.fine) = run;
    std::cout << name << " " << (sets.empty() ? "" : sets[0]) << " dx = " << spacing << ": error "
              << run.samples[0].error << " at t = " << run.samples[0].time << " (" << run.steps
              << " steps)\n";
  }
  return out;
}

// The Taylor-Green vortex converges only until the particles near its hyperbolic stagnation
// points lose their isotropic spacing (docs/verification.md): at t = 0.05 s the velocity error
// fell from L/25 to L/50 by 2.8 (density), 2.2 (divergence) and 2.2 (mixed), measured with
// bench/verification.sh; from t = 0.1 s it no longer falls. 1.5 leaves room for rounding
// differences between machines without accepting a scheme that stopped converging.
constexpr double kTaylorGreenRatio = 1.5;
constexpr double kTaylorGreenTime = 0.05;

TEST(TaylorGreen, VelocityErrorFallsWhenSpacingHalves) {
  for (const char* source : {"density", "divergence", "mixed"}) {
    const Pair r = run_pair("taylor_green", isph::Problem::taylor_green, 0.04,
                            {std::string("ppe.source_term=") + source}, kTaylorGreenTime);
    const double ratio = r.coarse.samples[0].error / r.fine.samples[0].error;
    EXPECT_GE(ratio, kTaylorGreenRatio)
        << source << ": error " << r.coarse.samples[0].error << " -> " << r.fine.samples[0].error;
  }
}

// The start-up profile converges at first order (the no-slip velocity sits on the wall
// particles, dx/2 behind the wall line: docs/verification.md): at t = 0.1 s the error fell
// from L/25 to L/50 by 1.97 (mixed). 1.8 (order 0.85) still fails a scheme that lost that.
constexpr double kPoiseuilleRatio = 1.8;
constexpr double kPoiseuilleTime = 0.1;

TEST(Poiseuille, StartUpProfileErrorFallsWhenSpacingHalves) {
  const Pair r = run_pair("poiseuille", isph::Problem::poiseuille, 4e-5, {}, kPoiseuilleTime);
  const double ratio = r.coarse.samples[0].error / r.fine.samples[0].error;
  EXPECT_GE(ratio, kPoiseuilleRatio)
      << "error " << r.coarse.samples[0].error << " -> " << r.fine.samples[0].error;
}

// The Couette start-up (the top wall slides at U, [[wall]] velocity) converges at first order
// too, for the same reason as Poiseuille: at t = 0.1 s the error fell from L/25 to L/50 by
// 1.95 (mixed). 1.8 as for Poiseuille.
constexpr double kCouetteRatio = 1.8;
constexpr double kCouetteTime = 0.1;

TEST(Couette, StartUpProfileErrorFallsWhenSpacingHalves) {
  const Pair r = run_pair("couette", isph::Problem::couette, 4e-5, {}, kCouetteTime);
  const double ratio = r.coarse.samples[0].error / r.fine.samples[0].error;
  EXPECT_GE(ratio, kCouetteRatio) << "error " << r.coarse.samples[0].error << " -> "
                                  << r.fine.samples[0].error;
}

// The elliptic drop at R/25 (h = 2 dx) to t = 0.008 s, where b/a = 4: the errors measured with
// bench/verification.sh (docs/verification.md), per source term, of the semi-axis along y,
// that along x, and the centre pressure. Each bound is 1.5 times the measured value, room for
// rounding differences between machines. With h = 1.3 dx the drop's interior is marked free
// surface by then and the same run gives 7.5 % for the semi-axis along x and 50-100 % for the
// centre pressure, so these bounds catch that.
struct DropBound {
  const char* source;
  double major, minor, centre_pressure;
};
constexpr DropBound kDropMeasured[] = {{"density", 3.725e-3, 1.572e-3, 0.1608},
                                       {"divergence", 2.139e-3, 5.050e-3, 0.1037},
                                       {"mixed", 3.044e-3, 6.135e-3, 0.08061}};
constexpr double kDropMargin = 1.5;
constexpr double kDropTime = 0.008;

TEST(EllipticDrop, SemiAxesAndCentrePressureWithinMeasuredBounds) {
  for (const DropBound& m : kDropMeasured) {
    const isph::VerificationRun run = isph::run_verification(
        verification_case("elliptic_drop", {std::string("ppe.source_term=") + m.source}),
        isph::Problem::elliptic_drop, {kDropTime});
    const isph::ErrorSample& s = run.samples[0];
    std::cout << m.source << ": b error " << s.error << ", a error " << s.minor_error
              << ", centre pressure error " << s.pressure_error << " at t = " << s.time << "\n";
    EXPECT_LT(s.error, kDropMargin * m.major) << m.source;
    EXPECT_LT(s.minor_error, kDropMargin * m.minor) << m.source;
    EXPECT_LT(s.pressure_error, kDropMargin * m.centre_pressure) << m.source;
  }
}

// The semi-axis along y converges at about first order: at t = 0.008 s its error fell from R/25
// to R/50 by 2.40 (density), 2.32 (divergence) and 2.47 (mixed). 1.8 (order 0.85), as for the
// channel flows.
constexpr double kDropRatio = 1.8;

TEST(EllipticDrop, SemiMajorAxisErrorFallsWhenSpacingHalves) {
  const Pair r = run_pair("elliptic_drop", isph::Problem::elliptic_drop, 0.04, {}, kDropTime);
  const double ratio = r.coarse.samples[0].error / r.fine.samples[0].error;
  EXPECT_GE(ratio, kDropRatio) << "error " << r.coarse.samples[0].error << " -> "
                               << r.fine.samples[0].error;
}

}  // namespace
