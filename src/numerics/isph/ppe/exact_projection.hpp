#pragma once

#include "isph/ppe/assembly.hpp"

namespace isph {

// Blends into the PPE rows assemble_ppe wrote (Eq. 19) the rows of the exact projection: the
// divergence (Eq. 18, as velocity_divergence computes it) of the correction that Eq. 17's
// gradient makes,
//   -D_a(g) = (1/rho_a) sum_c m_c F_ac (g_a - g_c) . r_ac,
//   g_x = sum_b m_b (p_x/rho_x^2 + p_b/rho_b^2) F_xb r_xb   (fluid x; 0 on walls and dummies),
// a stencil over the neighbours' neighbours. Each unknown row becomes
//   s * (Eq. 19 row) + (1 - s) * (exact row), s = in.laplacian_share, the right-hand sides alike;
// free-surface rows (p = 0) and the rows of anchored groups keep Eq. 19's. The exact rows alone
// leave an odd-even (checkerboard) pressure mode undamped; Eq. 19's share damps it
// (docs/numerics.md §5). Rows keep the diagonal first, the other entries by column.
void blend_exact_projection(const PpeAssemblyInput& in, PpeSystem& sys);

}  // namespace isph
