#pragma once
// Assembly of the pressure Poisson equation (Eq. 14 with the Laplacian of Eq. 19).
#include <Eigen/Sparse>
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "isph/core/params.hpp"
#include "isph/core/particles.hpp"
#include "isph/sph/kernel_pairs.hpp"

namespace isph {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

// Right-hand side of Eq. 14 for one particle:
// theta (rho0 - rho*)/(rho0 dt^2) + (1 - theta) (div u*)/dt. theta = 1 gives the
// density-invariant source (Eq. 10), theta = 0 the divergence-free one (Eq. 13).
inline double ppe_source(double theta, double rest_density, double density_star,
                         double divergence_star, double dt) {
  return theta * (rest_density - density_star) / (rest_density * dt * dt) +
         (1.0 - theta) * divergence_star / dt;
}

// The source of a wall row that fluid is converging on (ppe.wall_contact = "approach"): the
// whole kinematic condition, so that the corrected flow stops at the wall whatever theta is,
// and of the density part only a compression, since a wall particle's deficit of rho* is the
// part of its support that is dry, not an expansion the flow can undo.
inline double wall_contact_source(double theta, double rest_density, double density_star,
                                  double divergence_star, double dt) {
  const double excess = std::max(density_star, rest_density) - rest_density;
  return -theta * excess / (rest_density * dt * dt) + divergence_star / dt;
}

// What a wall row adds to ppe_source when ppe.wall_compression_weight exceeds the source term's
// density weight theta: the compression of its support, rho* > rho0, at the difference of the
// two weights (a deficit of a wall particle's rho* is mostly its dry support, not counted).
inline double wall_compression_source(double wall_weight, double theta, double rest_density,
                                      double density_star, double dt) {
  const double extra = wall_weight - theta;
  if (extra <= 0.0 || density_star <= rest_density) return 0.0;
  return -extra * (density_star - rest_density) / (rest_density * dt * dt);
}

struct PpeSystem {
  // Rows: -(Eq. 19 operator), positive diagonal. Each row holds its diagonal first, then its
  // other entries by column (hypre's layout; see rows_by_column for Eigen's).
  SparseMatrix matrix;
  Eigen::VectorXd rhs;
  // One row per active fluid and wall particle, in particle order, so the numbering changes
  // only when particles are re-sorted or leave the flow (and a preconditioner built for an
  // earlier step stays usable). Free-surface rows are identity rows, p = 0.
  std::vector<int> unknown_of;   // particle (fluid or wall) -> row, -1 for inactive
  std::vector<int> particle_of;  // row -> particle
  std::vector<int> row_id;       // row -> particle id (Particles::id)
  bool renumbered = true;        // row_id differs from the previous assembly's
  int free_surface_rows = 0;     // identity rows (p = 0)
  int anchored = 0;              // unknowns pinned to p = 0 to make detached groups solvable
  // The rows of each anchored group (group g: floating_rows[floating_start[g] ..
  // floating_start[g + 1])), whose pressure is defined up to a constant.
  std::vector<int> floating_start;
  std::vector<int> floating_rows;
  // Row scratch kept between steps (no per-step allocation once sized).
  std::vector<int> previous_row_id;
  std::vector<int> row_start;
  std::vector<int> row_nnz;
  std::vector<std::uint8_t> chained;  // singularity check: row reaches a p = 0 condition
};

struct PpeAssemblyInput {
  const Particles& particles;
  const KernelPairs& pairs;        // at the positions of `particles`
  std::span<const double> source;  // per row particle, Eq. 14
  double rest_density;
  double eta2;
  DummyPressure dummy_pressure;
  Vec2 gravity;
  // Eq. 19's share of the operator; below 1 the rest is the exact projection's rows
  // (ppe/exact_projection.hpp).
  double laplacian_share = 1.0;
  // Per row particle, the wall rows' tangential load (ppe/wall_tangent.hpp) when
  // ppe.wall_tangent = "fluid"; empty otherwise.
  std::span<const Vec2> wall_tangent_load = {};
};

// One equation per fluid and wall particle that is not on the free surface:
//   sum_b c_ab (p_a - p_b) = -source_a,  c_ab = -m_b 8/(rho_a+rho_b)^2 r.gradW/(r^2+eta^2) >= 0.
// A dummy neighbour takes its owner's pressure (homogeneous Neumann), optionally plus the
// hydrostatic difference rho0 g.(r_dummy - r_wall) (higher below the wall particle); free-surface
// neighbours have p = 0. A free-surface particle's row is p_a = 0. Groups of unknowns with no path
// to a p = 0 condition (the matrix would be singular) are anchored by pinning one unknown of the
// group to p = 0, after taking the group's mean off its right-hand side (a compatible system).
void assemble_ppe(const PpeAssemblyInput& in, PpeSystem& sys);

// Shifts the solution of each anchored group so that its smallest pressure is zero: the gauge
// of a group with no p = 0 condition (a closed blob, or a periodic domain with no free
// surface). Non-negative, so clamp_negative_pressure leaves it alone, and the symmetric
// gradient of Eq. 17 sees no negative pressure (whose pairwise attraction clusters particles:
// the tensile instability, docs/verification.md).
void zero_floating_minima(const PpeSystem& sys, Eigen::VectorXd& x);
// Shifts a start vector of each anchored group so that its pinned unknown is 0, as the
// solution has it (a warm start that differs by a constant converges slowly).
void zero_floating_pins(const PpeSystem& sys, Eigen::VectorXd& x);

// A copy of A with every row's entries by column, as Eigen's factorisations expect (the PPE
// rows hold the diagonal first).
void rows_by_column(const SparseMatrix& A, SparseMatrix& sorted);

// Pressure of a dummy particle given its owner's pressure.
inline double dummy_pressure(DummyPressure mode, double owner_pressure, double rest_density,
                             Vec2 gravity, Vec2 owner_position, Vec2 dummy_position) {
  if (mode == DummyPressure::hydrostatic)
    return owner_pressure + rest_density * dot(gravity, dummy_position - owner_position);
  return owner_pressure;
}

}  // namespace isph
