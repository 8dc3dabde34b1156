#pragma once
// Optional stabilisers. None is part of the paper's method; each is off unless the case
// asks for it, so the paper-faithful scheme is always one setting away.
#include <cstdint>
#include <span>

#include "isph/core/particles.hpp"
#include "isph/sph/operators.hpp"

namespace isph {

// Fickian particle shifting (Xu et al. 2009; Lind et al. 2012):
//   dr_a = -A h |u_a| dt grad C_a,  grad C_a = sum_b (m_b/rho_b) grad_a W_ab,
// summed over fluid and boundary particles so that a full wall support shifts nothing. In the
// surface zone (free-surface particles and their fluid neighbours) Lind et al. (2012) keep
// only the component tangential to the surface; with the surface normal taken along grad C,
// as here, that component is zero, so the surface zone does not shift. Each shift is capped
// at `max_shift`.
//
// grad C is taken at the pairs' positions (r*, where the step's density and free surface
// are), so that the shift needs no kernel evaluations of its own; `surface_zone` marks the
// fluid particles with a free-surface fluid particle in their support (or on it themselves).
void concentration_gradient(const KernelPairs& pairs, SphFields f, const Particles& p,
                            std::span<Vec2> grad, std::span<std::uint8_t> surface_zone);
// Moves every active fluid particle by its shift, |u_a| at its current velocity.
void shift_particles(Particles& p, std::span<const Vec2> grad,
                     std::span<const std::uint8_t> surface_zone, double coefficient, double h,
                     double dt, double max_shift);

}  // namespace isph
