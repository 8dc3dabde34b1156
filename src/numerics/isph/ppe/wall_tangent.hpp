#pragma once
// ppe.wall_tangent = "fluid": a wall particle's PPE row takes as its own velocity the wall's
// normal velocity and the mean tangential velocity of its fluid neighbours (docs/numerics.md
// §5). Eq. 18 at a wall particle a, -(1/rho_a) sum_b m_b (u_a - u_b) . grad_a W_ab, with the
// wall's velocity as u_a, is not zero for fluid sliding past at speed V unless the
// neighbours' sum S_a = sum_b m_b grad_a W_ab has no tangential part, which on disordered
// fluid it has: a source of about V (t . S_a) / rho_a from tangential motion alone. With
// u_a's tangential part replaced by the fluid's mean, ubar_t = sum_c w_c u_c . t / sum_c w_c
// (w_c = -(m_c/rho_c) r_ac . grad_a W_ac >= 0 over the fluid neighbours c), that part cancels:
//   div_a -= sum_c w_c (u_c - u_a) . q_a,  q_a = (t . S_a) / (rho_a sum_c w_c) t,
// and the exact projection's wall row (ppe/exact_projection.hpp) takes the same term for
// the correction g_c. Corner particles (no segment) and wall particles without fluid
// neighbours keep q_a = 0.
#include <span>

#include "isph/core/particles.hpp"
#include "isph/sph/kernel_pairs.hpp"

namespace isph {

// w_c of the pair (a, c) from its gradient factor F (grad_a W_ac = F r_ac) and r_ac.
inline double wall_tangent_weight(double mass_c, double density_c, double factor, Vec2 r) {
  return -mass_c / density_c * factor * dot(r, r);
}

// q_a for every row particle (fluid rows get 0). `load` has one entry per row particle.
void wall_tangent_loads(const KernelPairs& pairs, const Particles& p, std::span<Vec2> load);

// Adds -sum_c w_c (u_c - u_a) . q_a to the divergence of each wall row with q_a != 0.
void add_wall_tangent_divergence(const KernelPairs& pairs, const Particles& p,
                                 std::span<const Vec2> load, std::span<const Vec2> velocity,
                                 std::span<double> divergence);

}  // namespace isph
