#pragma once
// One MPI rank's share of the hypre solve: BiCGSTAB or GMRES preconditioned by BoomerAMG on
// this rank's rows, the hierarchy kept from system to system by the AmgReuse rule. Every rank
// of the communicator calls solve() with its rows of the same system; rank 0 takes each
// decision (converged, rebuild) and broadcasts it, so the ranks cannot disagree through
// round-off.
#include <HYPRE_parcsr_ls.h>
#include <mpi.h>

#include <Eigen/Core>
#include <chrono>

#include "isph/hypre/amg_reuse.hpp"
#include "isph/hypre/hypre_solver.hpp"
#include "isph/hypre/parcsr.hpp"
#include "isph/ppe/linear_solver.hpp"

namespace isph {

class AmgKrylov {
 public:
  using Clock = std::chrono::steady_clock;

  // comm: MPI_COMM_SELF for a solve in this process alone, else the ranks' communicator.
  AmgKrylov(const HypreOptions& options, MPI_Comm comm);
  ~AmgKrylov();
  AmgKrylov(const AmgKrylov&) = delete;
  AmgKrylov& operator=(const AmgKrylov&) = delete;

  // The solve on this rank's rows (b, x local; x the warm start in, the solution out). A and
  // b_full are the whole system when this is the only rank, null otherwise. The setup time
  // reported counts from t0 (on rank 0, the hand-over to the other ranks is part of it).
  SolveReport solve(const LocalRows& rows, const double* b, double* x, const SparseMatrix* A,
                    const Eigen::VectorXd* b_full, Clock::time_point t0);

  // The rows of the next system belong to other particles: its hierarchy is built anew.
  void numbering_changed() { reuse_.numbering_changed(); }

 private:
  struct Pass {
    int iterations = 0;
    double setup_seconds = 0.0;
    bool broke_down = false;
  };

  bool agree(bool value) const;
  double agree(double value) const;
  double residual(const SparseMatrix* A, const Eigen::VectorXd* b, const double* x, int m,
                  double b_norm);
  void load(const LocalRows& rows, const double* b, const double* x);
  void build_amg(int n);
  Pass run_krylov(bool amg_set_up, int max_iterations, double* setup_seconds);
  void destroy_amg();
  void destroy_system();

  HypreOptions o_;
  MPI_Comm comm_;
  int size_ = 1;
  hypre_ParCSRMatrix* A_ = nullptr;
  hypre_ParVector* b_ = nullptr;
  hypre_ParVector* x_ = nullptr;
  hypre_ParVector* r_ = nullptr;
  int rows_ = -1, lo_ = -1, hi_ = -1;
  HYPRE_Solver amg_ = nullptr;
  AmgReuse reuse_;
};

}  // namespace isph
