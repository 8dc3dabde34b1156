#include "isph/ppe/assembly.hpp"

#include <algorithm>
#include <numeric>

#include "isph/ppe/exact_projection.hpp"
#include "isph/sph/operators.hpp"

namespace isph {

namespace {

// Entries [first, last) of a row by column, their values with them. Insertion sort: rows are
// short (and in rows_by_column only the diagonal is out of place).
void sort_by_column(int* col, double* val, int first, int last) {
  for (int k = first + 1; k < last; ++k) {
    const int ck = col[k];
    const double vk = val[k];
    int l = k - 1;
    for (; l >= first && col[l] > ck; --l) {
      col[l + 1] = col[l];
      val[l + 1] = val[l];
    }
    col[l + 1] = ck;
    val[l + 1] = vk;
  }
}

// Rows whose chain of off-diagonal links never reaches a strictly diagonally dominant row
// (one touching a p = 0 condition) form singular groups. The matrix is nonsingular when
// every row is chained to such a row (weakly chained diagonal dominance); pin one unknown
// of each unchained group to p = 0.
//
// `chained` comes in marking the strictly dominant rows. Sweeps over the rows in both
// orders (a row is chained when one of its columns is) reach the fixed point in a few
// passes on particle orderings (lattice, cell order): that fixed point is exactly the set of
// rows that reach a dominant row. Only when rows are left unchained (a detached group) or the
// sweeps have not settled is the reverse adjacency built for the exact search and anchoring.
int anchor_detached_groups(PpeSystem& sys, std::vector<std::uint8_t>& chained) {
  SparseMatrix& A = sys.matrix;
  const int n = static_cast<int>(A.rows());
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  auto reaches_chained = [&](int i) {
    for (int k = outer[i]; k < outer[i + 1]; ++k)
      if (chained[static_cast<std::size_t>(inner[k])]) return true;
    return false;
  };
  long unchained = 0;
  for (int i = 0; i < n; ++i) unchained += chained[static_cast<std::size_t>(i)] ? 0 : 1;
  bool settled = unchained == 0;
  for (int sweep = 0; sweep < 8 && !settled; ++sweep) {
    const long before = unchained;
    const bool backward = sweep % 2 == 0;
    for (int s = 0; s < n; ++s) {
      const int i = backward ? n - 1 - s : s;
      if (!chained[static_cast<std::size_t>(i)] && reaches_chained(i)) {
        chained[static_cast<std::size_t>(i)] = 1;
        --unchained;
      }
    }
    settled = unchained == 0 || unchained == before;
  }
  sys.floating_start.assign(1, 0);
  sys.floating_rows.clear();
  if (unchained == 0) return 0;

  // Reverse adjacency: who links to j.
  std::vector<int> rstart(static_cast<std::size_t>(n) + 1, 0);
  for (int i = 0; i < n; ++i)
    for (int k = outer[i]; k < outer[i + 1]; ++k)
      if (inner[k] != i) ++rstart[static_cast<std::size_t>(inner[k]) + 1];
  for (int j = 0; j < n; ++j) rstart[j + 1] += rstart[j];
  std::vector<int> rlist(static_cast<std::size_t>(rstart[n]));
  {
    std::vector<int> fill(rstart.begin(), rstart.end() - 1);
    for (int i = 0; i < n; ++i)
      for (int k = outer[i]; k < outer[i + 1]; ++k)
        if (inner[k] != i) rlist[fill[inner[k]]++] = i;
  }
  // Chains every row that depends on one in the queue, appending each to `reached` if given.
  std::vector<int> queue;
  auto propagate = [&](std::vector<int>* reached) {
    while (!queue.empty()) {
      const int j = queue.back();
      queue.pop_back();
      for (int k = rstart[j]; k < rstart[j + 1]; ++k)
        if (!chained[rlist[k]]) {
          chained[rlist[k]] = 1;
          queue.push_back(rlist[k]);
          if (reached) reached->push_back(rlist[k]);
        }
    }
  };
  for (int i = 0; i < n; ++i)
    if (chained[static_cast<std::size_t>(i)]) queue.push_back(i);
  propagate(nullptr);
  // Each pin chains the rows that depend on it: that group's pressure is fixed only up to a
  // constant. Its right-hand side is made compatible first (its mean over the group taken
  // off: exact where the group's rows are symmetric, as between equal masses; otherwise the
  // remainder lands on the pinned row), so the pin does not become a point source, and the
  // group is recorded so that its pressure can be gauged after the solve
  // (zero_floating_minima). A fully periodic domain without free surface is one such group.
  sys.floating_start.assign(1, 0);
  sys.floating_rows.clear();
  int anchored = 0;
  for (int i = 0; i < n; ++i) {
    if (chained[i]) continue;
    chained[i] = 1;
    queue.push_back(i);
    const std::size_t first = sys.floating_rows.size();
    sys.floating_rows.push_back(i);
    propagate(&sys.floating_rows);
    double mean = 0.0;
    for (std::size_t g = first; g < sys.floating_rows.size(); ++g)
      mean += sys.rhs[sys.floating_rows[g]];
    mean /= static_cast<double>(sys.floating_rows.size() - first);
    for (std::size_t g = first; g < sys.floating_rows.size(); ++g)
      sys.rhs[sys.floating_rows[g]] -= mean;
    // Pin unknown i: its row becomes p_i = 0.
    for (SparseMatrix::InnerIterator it(A, i); it; ++it) it.valueRef() = it.col() == i ? 1.0 : 0.0;
    sys.rhs[i] = 0.0;
    ++anchored;
    sys.floating_start.push_back(static_cast<int>(sys.floating_rows.size()));
  }
  return anchored;
}

}  // namespace

void assemble_ppe(const PpeAssemblyInput& in, PpeSystem& sys) {
  const Particles& p = in.particles;
  const KernelPairs& pairs = in.pairs;
  const std::size_t n_rows = p.n_rows();

  sys.unknown_of.assign(n_rows, -1);
  sys.particle_of.clear();
  sys.previous_row_id.swap(sys.row_id);
  sys.row_id.clear();
  int free_surface_rows = 0;
  for (std::size_t a = 0; a < n_rows; ++a)
    if (p.active[a]) {
      sys.unknown_of[a] = static_cast<int>(sys.particle_of.size());
      sys.particle_of.push_back(static_cast<int>(a));
      sys.row_id.push_back(p.id[a]);
      free_surface_rows += p.free_surface[a] ? 1 : 0;
    }
  // By identity, not index: a re-sort moves other particles onto the same indices.
  sys.renumbered = sys.row_id != sys.previous_row_id;
  sys.free_surface_rows = free_surface_rows;
  const int n = static_cast<int>(sys.particle_of.size());
  sys.rhs.resize(n);

  // Upper bound of entries per row: its neighbours plus the diagonal.
  sys.row_start.resize(static_cast<std::size_t>(n) + 1);
  sys.row_start[0] = 0;
  for (int i = 0; i < n; ++i)
    sys.row_start[i + 1] = sys.row_start[i] +
                           pairs.end(static_cast<std::size_t>(sys.particle_of[i])) -
                           pairs.begin(static_cast<std::size_t>(sys.particle_of[i])) + 1;
  // The rows are written straight into the matrix's storage at these upper-bound offsets and
  // packed afterwards (no second copy of the matrix at 1e6 particles). Headroom, so a few
  // more entries than last step do not reallocate (and fault in) the whole matrix again.
  SparseMatrix& A = sys.matrix;
  A.resize(n, n);  // keeps the storage of the entries
  const int upper = sys.row_start[n];
  if (A.data().allocatedSize() < upper) A.data().reserve(upper + upper / 8);
  A.resizeNonZeros(upper);
  std::vector<int>& row_nnz = sys.row_nnz;
  row_nnz.resize(static_cast<std::size_t>(n));
  std::vector<std::uint8_t>& chained = sys.chained;
  chained.resize(static_cast<std::size_t>(n));

  // r_ab from the positions (sph/kernel_pairs.hpp), the loop once per kind of pair vector.
  pairs.periodicity().with_separation([&](auto&& separation) {
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; ++i) {
      const int a = sys.particle_of[i];
      int* cols = A.innerIndexPtr() + sys.row_start[i];
      double* vals = A.valuePtr() + sys.row_start[i];
      if (p.free_surface[a]) {  // p_a = 0
        cols[0] = i;
        vals[0] = 1.0;
        row_nnz[static_cast<std::size_t>(i)] = 1;
        sys.rhs[i] = 0.0;
        chained[static_cast<std::size_t>(i)] = 1;
        continue;
      }
      const int first = 1;  // cols[0]: the diagonal, written last
      int m = first;
      double diag = 0.0, rhs = -in.source[static_cast<std::size_t>(a)], offsum = 0.0;
      const double rho_a = p.density[a];
      const Vec2 xa = p.position[a];  // a copy: the stores below might alias the positions
      for (int k = pairs.begin(static_cast<std::size_t>(a));
           k < pairs.end(static_cast<std::size_t>(a)); ++k) {
        const int b = pairs.neighbour(k);
        if (b == a) continue;
        const double r2 = norm2(separation(xa, p.position[b]));
        const double c =
            -laplacian_coefficient(pairs.factor(k), r2, p.mass[b], rho_a, p.density[b], in.eta2);
        int j = b;  // the particle whose pressure p_b is
        if (p.kind[b] == Kind::dummy) {
          j = p.owner[b];
          if (in.dummy_pressure == DummyPressure::hydrostatic)  // the known part of p_b
            rhs += c * dummy_pressure(in.dummy_pressure, 0.0, in.rest_density, in.gravity,
                                      p.position[j], p.position[b]);
        }
        if (j == a) continue;  // p_a - p_a: no contribution
        diag += c;
        const int col = sys.unknown_of[j];
        if (col < 0 || p.free_surface[j]) continue;  // p_j = 0
        cols[m] = col;
        vals[m] = -c;
        offsum += c;
        ++m;
      }
      // The diagonal first, then the neighbours by column with duplicates merged (several
      // dummies share an owner): hypre's layout, which its smoothers expect and the solve on
      // one rank reads in place.
      sort_by_column(cols, vals, first, m);
      int w = first;
      for (int k = first; k < m; ++k) {
        if (w > first && cols[w - 1] == cols[k]) {
          vals[w - 1] += vals[k];
        } else {
          cols[w] = cols[k];
          vals[w] = vals[k];
          ++w;
        }
      }
      cols[0] = i;
      vals[0] = diag > 0.0 ? diag : 1.0;  // an isolated particle: p_a = source-free 0
      if (diag <= 0.0) rhs = 0.0;
      row_nnz[static_cast<std::size_t>(i)] = w;
      sys.rhs[i] = rhs;
      // Strictly diagonally dominant rows (touching a p = 0 condition) seed the singularity
      // check; an isolated row (p_a = 0) is one too.
      chained[static_cast<std::size_t>(i)] = diag > 0.0 ? (diag - offsum > 1e-12 * diag) : 1;
    }
  });

  // Pack the rows (each moves left or stays: in place, in row order).
  int* outer = A.outerIndexPtr();
  int* inner = A.innerIndexPtr();
  double* value = A.valuePtr();
  int w = 0;
  for (int i = 0; i < n; ++i) {
    const int from = sys.row_start[i];
    const int m = row_nnz[static_cast<std::size_t>(i)];
    outer[i] = w;
    if (from != w) {
      std::copy(inner + from, inner + from + m, inner + w);
      std::copy(value + from, value + from + m, value + w);
    }
    w += m;
  }
  outer[n] = w;
  A.resizeNonZeros(w);
  sys.anchored = anchor_detached_groups(sys, chained);
  if (in.laplacian_share < 1.0) blend_exact_projection(in, sys);
}

void rows_by_column(const SparseMatrix& A, SparseMatrix& sorted) {
  sorted = A;
  const int n = static_cast<int>(sorted.rows());
  const int* outer = sorted.outerIndexPtr();
  const int* row_nnz = sorted.innerNonZeroPtr();  // null when compressed
  int* col = sorted.innerIndexPtr();
  double* val = sorted.valuePtr();
  for (int i = 0; i < n; ++i) {
    const int lo = outer[i], hi = row_nnz ? lo + row_nnz[i] : outer[i + 1];
    sort_by_column(col, val, lo, hi);
  }
}

void zero_floating_pins(const PpeSystem& sys, Eigen::VectorXd& x) {
  for (std::size_t g = 0; g + 1 < sys.floating_start.size(); ++g) {
    const int first = sys.floating_start[g], last = sys.floating_start[g + 1];
    const double pin = x[sys.floating_rows[static_cast<std::size_t>(first)]];
    for (int k = first; k < last; ++k) x[sys.floating_rows[static_cast<std::size_t>(k)]] -= pin;
  }
}

void zero_floating_minima(const PpeSystem& sys, Eigen::VectorXd& x) {
  for (std::size_t g = 0; g + 1 < sys.floating_start.size(); ++g) {
    const int first = sys.floating_start[g], last = sys.floating_start[g + 1];
    double lowest = x[sys.floating_rows[static_cast<std::size_t>(first)]];
    for (int k = first; k < last; ++k)
      lowest = std::min(lowest, x[sys.floating_rows[static_cast<std::size_t>(k)]]);
    for (int k = first; k < last; ++k) x[sys.floating_rows[static_cast<std::size_t>(k)]] -= lowest;
  }
}

}  // namespace isph
