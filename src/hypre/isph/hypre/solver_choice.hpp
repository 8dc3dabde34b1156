#pragma once
// The PPE linear solver a case asks for (ppe.solver), from all there are: Eigen's and hypre's.
#include <memory>

#include "isph/core/params.hpp"
#include "isph/ppe/linear_solver.hpp"

namespace isph {

// ppe.solver: "eigen" (BiCGSTAB with ppe.preconditioner), "hypre" (BoomerAMG + ppe.krylov) or
// "auto" (eigen below ppe.auto_crossover unknowns, hypre from there on).
std::unique_ptr<LinearSolver> make_linear_solver(const PpeParams& params);

}  // namespace isph
