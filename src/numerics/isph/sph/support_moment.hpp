#pragma once
// The support moment M_a = sum_b (m_b/rho_b) (r_b - r_a) (x) grad_a W_ab = -sum_b V_b F_ab
// r_ab (x) r_ab, a symmetric 2x2 matrix: the identity in a full 2D support. Its trace is the
// position divergence (docs/numerics.md §4), its smallest eigenvalue the filled fraction of
// the support. One of the few places that know the problem is 2D (docs/code-layout.md).
#include <cmath>

#include "isph/core/vec2.hpp"

namespace isph {

struct SupportMoment {
  double xx = 0.0, xy = 0.0, yy = 0.0;

  // Adds w r (x) r.
  void add(double w, Vec2 r) {
    xx += w * r.x * r.x;
    xy += w * r.x * r.y;
    yy += w * r.y * r.y;
  }
  double trace() const { return xx + yy; }
  double smallest_eigenvalue() const { return 0.5 * (xx + yy - std::hypot(xx - yy, 2.0 * xy)); }
};

}  // namespace isph
