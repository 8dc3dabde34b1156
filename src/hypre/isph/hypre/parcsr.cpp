#include "isph/hypre/parcsr.hpp"

#include <algorithm>

namespace isph {

void row_ends(const SparseMatrix& A, std::vector<int>& ends) {
  const int n = static_cast<int>(A.rows());
  const int* outer = A.outerIndexPtr();
  const int* row_nnz = A.innerNonZeroPtr();  // null when compressed
  ends.resize(n);
  for (int i = 0; i < n; ++i) ends[i] = row_nnz ? outer[i] + row_nnz[i] : outer[i + 1];
}

LocalRows row_block(const SparseMatrix& A, const std::vector<int>& ends, int lo, int hi) {
  LocalRows rows;
  rows.n = static_cast<int>(A.rows());
  rows.lo = lo;
  rows.hi = hi;
  rows.begin = A.outerIndexPtr() + lo;
  rows.end = ends.data() + lo;
  rows.col = A.innerIndexPtr();
  rows.val = A.valuePtr();
  return rows;
}

namespace {

// All n rows on this rank, stored end to end (compressed), each with its diagonal first: the
// layout of hypre's diagonal block already.
bool whole_in_hypre_layout(const LocalRows& R) {
  if (R.lo != 0 || R.hi != R.n) return false;
  for (int i = 0; i < R.n; ++i)
    if (R.end[i] != R.begin[i + 1] || R.end[i] == R.begin[i] || R.col[R.begin[i]] != i)
      return false;
  return true;
}

// The counts and the communication pattern hypre derives from filled blocks.
hypre_ParCSRMatrix* completed(hypre_ParCSRMatrix* P) {
  hypre_CSRMatrixSetRownnz(hypre_ParCSRMatrixDiag(P));
  hypre_CSRMatrixSetRownnz(hypre_ParCSRMatrixOffd(P));
  hypre_ParCSRMatrixSetNumNonzeros(P);
  hypre_ParCSRMatrixSetDNumNonzeros(P);
  hypre_MatvecCommPkgCreate(P);
  return P;
}

}  // namespace

// The off-process columns are numbered by their place in the sorted list of such columns.
hypre_ParCSRMatrix* to_parcsr(MPI_Comm comm, const LocalRows& R) {
  const int m = R.hi - R.lo;
  if (whole_in_hypre_layout(R)) {  // borrow the caller's arrays: no copy of the matrix
    HYPRE_BigInt starts[2] = {0, R.n};
    const int nnz = R.begin[m];
    hypre_ParCSRMatrix* P = hypre_ParCSRMatrixCreate(comm, R.n, R.n, starts, starts, 0, 0, 0);
    hypre_ParCSRMatrixInitialize(P);  // an empty diagonal block is allocated: replace it
    hypre_CSRMatrix* diag = hypre_ParCSRMatrixDiag(P);
    hypre_TFree(hypre_CSRMatrixI(diag), hypre_CSRMatrixMemoryLocation(diag));
    hypre_TFree(hypre_CSRMatrixJ(diag), hypre_CSRMatrixMemoryLocation(diag));
    hypre_TFree(hypre_CSRMatrixData(diag), hypre_CSRMatrixMemoryLocation(diag));
    // hypre reads these arrays and never writes them; destroy_parcsr gives them back.
    hypre_CSRMatrixI(diag) = const_cast<int*>(R.begin);
    hypre_CSRMatrixJ(diag) = const_cast<int*>(R.col);
    hypre_CSRMatrixData(diag) = const_cast<double*>(R.val);
    hypre_CSRMatrixNumNonzeros(diag) = nnz;
    hypre_CSRMatrixOwnsData(diag) = 0;
    return completed(P);
  }
  // Row offsets of both blocks (a sequential pass that also collects the off-process
  // columns), then the rows in parallel. The diagonal block holds each row's diagonal, an
  // explicit zero where the row has none (never the case for the PPE).
  std::vector<int> di(m + 1, 0), oi(m + 1, 0);
  std::vector<int> offd_cols;
  for (int i = 0; i < m; ++i) {
    int nd = 0;
    bool has_diagonal = false;
    for (int k = R.begin[i]; k < R.end[i]; ++k) {
      const int j = R.col[k];
      if (j >= R.lo && j < R.hi) {
        ++nd;
        has_diagonal |= j == R.lo + i;
      } else {
        offd_cols.push_back(j);
      }
    }
    di[i + 1] = di[i] + nd + (has_diagonal ? 0 : 1);
    oi[i + 1] = oi[i] + (R.end[i] - R.begin[i] - nd);
  }
  std::sort(offd_cols.begin(), offd_cols.end());
  offd_cols.erase(std::unique(offd_cols.begin(), offd_cols.end()), offd_cols.end());
  const int n_offd = static_cast<int>(offd_cols.size());

  HYPRE_BigInt starts[2] = {R.lo, R.hi};
  hypre_ParCSRMatrix* P =
      hypre_ParCSRMatrixCreate(comm, R.n, R.n, starts, starts, n_offd, di[m], oi[m]);
  hypre_ParCSRMatrixInitialize(P);  // allocates col_map_offd too
  std::copy(offd_cols.begin(), offd_cols.end(), hypre_ParCSRMatrixColMapOffd(P));
  hypre_CSRMatrix* diag = hypre_ParCSRMatrixDiag(P);
  hypre_CSRMatrix* offd = hypre_ParCSRMatrixOffd(P);
  std::copy(di.begin(), di.end(), hypre_CSRMatrixI(diag));
  std::copy(oi.begin(), oi.end(), hypre_CSRMatrixI(offd));
  int* dj = hypre_CSRMatrixJ(diag);
  double* dv = hypre_CSRMatrixData(diag);
  int* oj = hypre_CSRMatrixJ(offd);
  double* ov = hypre_CSRMatrixData(offd);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < m; ++i) {
    int w = di[i] + 1;
    int o = oi[i];
    dj[di[i]] = i;
    dv[di[i]] = 0.0;
    for (int k = R.begin[i]; k < R.end[i]; ++k) {
      const int j = R.col[k];
      if (j == R.lo + i) {
        dv[di[i]] = R.val[k];
      } else if (j >= R.lo && j < R.hi) {
        dj[w] = j - R.lo;
        dv[w] = R.val[k];
        ++w;
      } else {
        oj[o] = static_cast<int>(std::lower_bound(offd_cols.begin(), offd_cols.end(), j) -
                                 offd_cols.begin());
        ov[o] = R.val[k];
        ++o;
      }
    }
  }
  return completed(P);
}

void destroy_parcsr(hypre_ParCSRMatrix* P) {
  if (!P) return;
  hypre_CSRMatrix* diag = hypre_ParCSRMatrixDiag(P);
  if (diag && !hypre_CSRMatrixOwnsData(diag)) {  // borrowed: hypre would free I regardless
    hypre_CSRMatrixI(diag) = nullptr;
    hypre_CSRMatrixJ(diag) = nullptr;
    hypre_CSRMatrixData(diag) = nullptr;
  }
  hypre_ParCSRMatrixDestroy(P);
}

hypre_ParVector* make_par_vector(MPI_Comm comm, int n, int lo, int hi) {
  HYPRE_BigInt starts[2] = {lo, hi};
  hypre_ParVector* v = hypre_ParVectorCreate(comm, n, starts);
  hypre_ParVectorInitialize(v);
  return v;
}

double* local_values(hypre_ParVector* v) { return hypre_VectorData(hypre_ParVectorLocalVector(v)); }

}  // namespace isph
