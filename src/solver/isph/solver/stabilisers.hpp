#pragma once
// Optional stabilisers. None is part of the paper's method; each is off unless the case
// asks for it, so the paper-faithful scheme is always one setting away.
#include <span>
#include <vector>

#include "isph/core/particles.hpp"
#include "isph/kernel/kernel.hpp"
#include "isph/neighbours/neighbour_list.hpp"

namespace isph {

// Fickian particle shifting (Xu et al. 2009; Lind et al. 2012):
//   dr_a = -A h |u_a| dt grad C_a,  grad C_a = sum_b (m_b/rho_b) grad_a W_ab,
// summed over fluid and boundary particles so that a full wall support shifts nothing. In the
// surface zone (free-surface particles and their fluid neighbours) Lind et al. (2012) keep
// only the component tangential to the surface; with the surface normal taken along grad C,
// as here, that component is zero, so the surface zone does not shift. Each shift is capped
// at `max_shift`. grad C is taken at the corrected positions, from the Verlet list (no kernel
// pairs exist there): taken from the pairs at r* instead, it made the divergence source's
// impact score worse (docs/numerics.md §8).
void shift_particles(const NeighbourList& nbr, const Kernel& kernel, Particles& p,
                     double coefficient, double dt, double max_shift, std::span<Vec2> scratch);

}  // namespace isph
