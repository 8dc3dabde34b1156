#pragma once
// A block of rows of the PPE matrix in hypre's ParCSR form, and hypre vectors over the same
// rows: what each MPI rank of the hypre solve holds of the system.
#include <_hypre_parcsr_mv.h>
#include <mpi.h>

#include <type_traits>
#include <vector>

#include "isph/ppe/assembly.hpp"

namespace isph {

static_assert(std::is_same_v<HYPRE_Int, int> && std::is_same_v<HYPRE_BigInt, int>,
              "hypre with 32-bit indices expected (Debian's libhypre-dev)");
static_assert(std::is_same_v<HYPRE_Real, double> && std::is_same_v<HYPRE_Complex, double>,
              "hypre in double precision expected");

// Rows [lo, hi) of an n x n system: local row i has the entries [begin[i], end[i]) of col
// (global column numbers) and val.
struct LocalRows {
  int n = 0, lo = 0, hi = 0;
  const int* begin = nullptr;
  const int* end = nullptr;
  const int* col = nullptr;
  const double* val = nullptr;
};

// The end of each row's entries in A, which may be uncompressed (rows with free slots).
void row_ends(const SparseMatrix& A, std::vector<int>& ends);

// Rows [lo, hi) of A, ends from row_ends(A): views into A, valid while A and ends are.
LocalRows row_block(const SparseMatrix& A, const std::vector<int>& ends, int lo, int hi);

// rows.lo..rows.hi in hypre's ParCSR form on comm: columns in [lo, hi) go to the diagonal
// block (the diagonal first in each row, as hypre's smoothers expect), the others to the
// off-process block. When the rows are the whole system, stored end to end with each
// diagonal first (the PPE matrix on one rank), the diagonal block borrows their arrays
// instead of copying them: they must then outlive every use of the result. Owned by the
// caller (destroy_parcsr).
hypre_ParCSRMatrix* to_parcsr(MPI_Comm comm, const LocalRows& rows);
void destroy_parcsr(hypre_ParCSRMatrix* P);

// A vector over rows [lo, hi) of n, owned by the caller (hypre_ParVectorDestroy).
hypre_ParVector* make_par_vector(MPI_Comm comm, int n, int lo, int hi);

// The values of this rank's rows of v.
double* local_values(hypre_ParVector* v);

}  // namespace isph
