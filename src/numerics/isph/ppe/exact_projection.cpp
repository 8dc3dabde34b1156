#include "isph/ppe/exact_projection.hpp"

#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "isph/ppe/wall_tangent.hpp"

namespace isph {

namespace {

// One row's entries summed by column, in a dense array over the unknowns (cleared as read).
struct RowAccumulator {
  std::vector<double> value;
  std::vector<std::uint8_t> used;
  std::vector<int> cols;

  explicit RowAccumulator(int n)
      : value(static_cast<std::size_t>(n), 0.0), used(static_cast<std::size_t>(n), 0) {}
  void add(int col, double v) {
    if (!used[static_cast<std::size_t>(col)]) {
      used[static_cast<std::size_t>(col)] = 1;
      cols.push_back(col);
    }
    value[static_cast<std::size_t>(col)] += v;
  }
};

}  // namespace

void blend_exact_projection(const PpeAssemblyInput& in, PpeSystem& sys) {
  const double share = in.laplacian_share;
  const Particles& p = in.particles;
  const KernelPairs& pairs = in.pairs;
  SparseMatrix& A = sys.matrix;
  const int n = static_cast<int>(A.rows());
  const bool hydrostatic = in.dummy_pressure == DummyPressure::hydrostatic;
  const bool tangent = !in.wall_tangent_load.empty();
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(n), 0);  // rows left as Eq. 19's
  for (int r : sys.floating_rows) keep[static_cast<std::size_t>(r)] = 1;
  for (int i = 0; i < n; ++i)
    if (p.free_surface[static_cast<std::size_t>(sys.particle_of[i])]) keep[i] = 1;

  // Sum_b m_b F_xb r_xb for every fluid particle x: the p_x part of g_x.
  std::vector<Vec2> self(p.n_fluid);
  pairs.periodicity().with_separation([&](auto&& separation) {
#pragma omp parallel for schedule(static)
    for (std::size_t x = 0; x < p.n_fluid; ++x) {
      Vec2 s;
      for (int k = pairs.begin(x); k < pairs.end(x); ++k) {
        const int b = pairs.neighbour(k);
        s += (p.mass[b] * pairs.factor(k)) * separation(p.position[x], p.position[b]);
      }
      self[x] = s;
    }
  });

  // Per pair (x, b) of a fluid particle x: g_x's weight on p_b, (m_b / rho_b^2) F_xb r_xb; the
  // unknown p_b is (a dummy's is its wall particle's; -1 when p_b is not an unknown); and, with
  // hydrostatic dummies, the known part of a dummy's p_b. Computed once per step, not once per
  // row that reaches x.
  const int fluid_pairs = p.n_fluid > 0 ? pairs.end(p.n_fluid - 1) : 0;
  std::vector<Vec2> weight(static_cast<std::size_t>(fluid_pairs));
  std::vector<int> column(static_cast<std::size_t>(fluid_pairs));
  std::vector<double> known(hydrostatic ? static_cast<std::size_t>(fluid_pairs) : 0, 0.0);
  pairs.periodicity().with_separation([&](auto&& separation) {
#pragma omp parallel for schedule(static)
    for (std::size_t x = 0; x < p.n_fluid; ++x)
      for (int k = pairs.begin(x); k < pairs.end(x); ++k) {
        const std::size_t kk = static_cast<std::size_t>(k);
        const int b = pairs.neighbour(k);
        const double rb = p.density[b];
        weight[kk] =
            (p.mass[b] / (rb * rb) * pairs.factor(k)) * separation(p.position[x], p.position[b]);
        int j = b;  // the particle whose pressure p_b is
        if (p.kind[b] == Kind::dummy) {
          j = p.owner[b];
          if (hydrostatic)
            known[kk] = dummy_pressure(in.dummy_pressure, 0.0, in.rest_density, in.gravity,
                                       p.position[j], p.position[b]);
        }
        const int col = sys.unknown_of[j];
        column[kk] = col >= 0 && !p.free_surface[j] ? col : -1;
      }
  });

  // The rows, in contiguous blocks of one per thread, each row computed alone (so the result
  // does not depend on the thread count); the blocks are then joined in order.
  std::vector<int> row_nnz(static_cast<std::size_t>(n), 0);
  std::vector<std::vector<int>> block_inner;
  std::vector<std::vector<double>> block_value;
  pairs.periodicity().with_separation([&](auto&& separation) {
#pragma omp parallel
    {
#pragma omp single
      {
        block_inner.resize(static_cast<std::size_t>(omp_get_num_threads()));
        block_value.resize(block_inner.size());
      }
      RowAccumulator acc(n);
      double rhs = 0.0;
      // Adds the row's weight w on g_x: w . g_x, linear in the pressures around x.
      auto add_g = [&](std::size_t x, Vec2 w) {
        const double rx = p.density[x];
        const int own = sys.unknown_of[x];
        if (own >= 0 && !p.free_surface[x]) acc.add(own, dot(w, self[x]) / (rx * rx));
        for (int k = pairs.begin(x); k < pairs.end(x); ++k) {
          const std::size_t kk = static_cast<std::size_t>(k);
          const double v = dot(w, weight[kk]);
          if (hydrostatic) rhs -= v * known[kk];  // the known part of p_b (0 but for dummies)
          if (column[kk] >= 0) acc.add(column[kk], v);
        }
      };
      const std::size_t block = static_cast<std::size_t>(omp_get_thread_num());
      std::vector<int>& inner = block_inner[block];
      std::vector<double>& value = block_value[block];
#pragma omp for schedule(static)
      for (int i = 0; i < n; ++i) {
        const int first = A.outerIndexPtr()[i], last = A.outerIndexPtr()[i + 1];
        const std::size_t a = static_cast<std::size_t>(sys.particle_of[i]);
        acc.cols.clear();
        acc.add(i, 0.0);  // the diagonal first
        for (int k = first; k < last; ++k)
          acc.add(A.innerIndexPtr()[k], keep[i] ? A.valuePtr()[k] : share * A.valuePtr()[k]);
        if (!keep[i]) {
          rhs = -(1.0 - share) * in.source[a];
          const double ra = p.density[a];
          // g_a's weight: self[a] / rho_a in exact arithmetic. Dividing inside the sum keeps the
          // rounding the measurements were taken with; with the division outside, one particle
          // of the density run of SchemaOnlyDamBreak ends 0.0007 m behind a wall line at 1 s.
          if (p.kind[a] == Kind::fluid) {
            Vec2 wa;
            for (int k = pairs.begin(a); k < pairs.end(a); ++k) {
              const int c = pairs.neighbour(k);
              wa += (p.mass[c] * pairs.factor(k) / ra) * separation(p.position[a], p.position[c]);
            }
            add_g(a, (1.0 - share) * wa);
          }
          // A wall row under ppe.wall_tangent = "fluid" takes the fluid's mean tangential
          // correction as its own (ppe/wall_tangent.hpp): w_c q_a more on each g_c.
          const Vec2 q = tangent ? in.wall_tangent_load[a] : Vec2{};
          for (int k = pairs.begin(a); k < pairs.end(a); ++k) {
            const std::size_t c = static_cast<std::size_t>(pairs.neighbour(k));
            if (c == a || p.kind[c] != Kind::fluid || !p.active[c]) continue;
            const Vec2 r = separation(p.position[a], p.position[c]);
            add_g(c, (-(1.0 - share) * p.mass[c] * pairs.factor(k) / ra) * r);
            if (q.x != 0.0 || q.y != 0.0)
              add_g(c, ((1.0 - share) *
                        wall_tangent_weight(p.mass[c], p.density[c], pairs.factor(k), r)) *
                           q);
          }
          sys.rhs[i] = share * sys.rhs[i] + rhs;
        }
        std::sort(acc.cols.begin() + 1, acc.cols.end());
        for (int col : acc.cols) {
          inner.push_back(col);
          value.push_back(acc.value[static_cast<std::size_t>(col)]);
          acc.value[static_cast<std::size_t>(col)] = 0.0;
          acc.used[static_cast<std::size_t>(col)] = 0;
        }
        row_nnz[static_cast<std::size_t>(i)] = static_cast<int>(acc.cols.size());
      }
    }
  });
  std::vector<int> outer(static_cast<std::size_t>(n) + 1, 0);
  for (int i = 0; i < n; ++i)
    outer[static_cast<std::size_t>(i) + 1] =
        outer[static_cast<std::size_t>(i)] + row_nnz[static_cast<std::size_t>(i)];
  A.resizeNonZeros(static_cast<Eigen::Index>(outer.back()));
  std::copy(outer.begin(), outer.end(), A.outerIndexPtr());
  int* inner = A.innerIndexPtr();
  double* value = A.valuePtr();
  for (std::size_t b = 0; b < block_inner.size(); ++b) {  // static blocks: in row order
    inner = std::copy(block_inner[b].begin(), block_inner[b].end(), inner);
    value = std::copy(block_value[b].begin(), block_value[b].end(), value);
  }
}

}  // namespace isph
