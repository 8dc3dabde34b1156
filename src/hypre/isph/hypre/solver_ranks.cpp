#include "isph/hypre/solver_ranks.hpp"

#include <HYPRE_utilities.h>
#include <fmt/format.h>
#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "isph/hypre/amg_krylov.hpp"
#include "isph/hypre/parcsr.hpp"

namespace isph {

namespace {

constexpr std::string_view kWorkerFlag = "--isph-solver-worker";

// Messages between the solving process (rank 0) and its workers (ranks 1..): a header, then
// for a solve the worker's rows (row offsets, columns, values), b and the warm start x; the
// worker answers with its x.
constexpr int kTagHeader = 1;
constexpr int kTagData = 2;
constexpr int kTagResult = 3;
constexpr int kSolve = 1;
constexpr int kFinish = 2;
struct Header {
  int command = 0;  // kSolve or kFinish
  int n = 0, lo = 0, hi = 0;
  long long nnz = 0;
  int numbering_changed = 0;
};

// rows [lo, hi) of n rows split evenly over size ranks
int part_start(int n, int size, int rank) {
  return static_cast<int>(static_cast<long long>(n) * rank / size);
}

// A rank's rows in the form they travel in: local row i has the entries [ptr[i], ptr[i + 1]).
struct Buffer {
  std::vector<int> ptr, col;
  std::vector<double> val, b, x;
};

// Starts `workers` workers; returns the communicator of rank 0 and the workers (inter: the
// one to disconnect at the end).
MPI_Comm spawn_workers(int workers, MPI_Comm* inter) {
  char path[4096];
  const ssize_t len = readlink("/proc/self/exe", path, sizeof path - 1);
  if (len <= 0)
    throw std::runtime_error(
        "hypre solver: cannot find this program's path to start its solver ranks");
  path[len] = '\0';
  std::string flag(kWorkerFlag);
  char* args[] = {flag.data(), nullptr};
  MPI_Info info;
  MPI_Info_create(&info);
  MPI_Info_set(info, "bind_to", "none");  // the workers share the cores with the OpenMP threads
  std::vector<int> errors(workers, MPI_SUCCESS);
  MPI_Comm_set_errhandler(MPI_COMM_SELF, MPI_ERRORS_RETURN);  // a failed start throws
  const int err = MPI_Comm_spawn(path, args, workers, info, 0, MPI_COMM_SELF, inter, errors.data());
  MPI_Info_free(&info);
  MPI_Comm_set_errhandler(MPI_COMM_SELF, MPI_ERRORS_ARE_FATAL);
  if (err != MPI_SUCCESS ||
      std::any_of(errors.begin(), errors.end(), [](int e) { return e != MPI_SUCCESS; }))
    throw std::runtime_error(fmt::format(
        "hypre solver: could not start {} solver rank(s) with MPI_Comm_spawn ({})", workers, path));
  MPI_Comm_set_errhandler(*inter, MPI_ERRORS_ARE_FATAL);
  MPI_Comm comm = MPI_COMM_NULL;
  MPI_Intercomm_merge(*inter, 0, &comm);
  MPI_Comm_set_errhandler(comm, MPI_ERRORS_ARE_FATAL);
  return comm;
}

// Rank 0: sends each worker its rows, solves its own and gathers the solution.
class RanksSolver final : public LinearSolver {
 public:
  explicit RanksSolver(const HypreOptions& o) : o_(o) {}
  ~RanksSolver() override {
    if (!part_) return;
    part_.reset();  // its hypre objects live on comm_
    Header h;
    h.command = kFinish;
    for (int k = 1; k < size_; ++k) MPI_Send(&h, sizeof h, MPI_BYTE, k, kTagHeader, comm_);
    MPI_Comm_free(&comm_);
    MPI_Comm_disconnect(&inter_);
  }
  RanksSolver(const RanksSolver&) = delete;
  RanksSolver& operator=(const RanksSolver&) = delete;

  SolveReport solve(const SparseMatrix& A, const Eigen::VectorXd& b, Eigen::VectorXd& x) override;
  std::string name() const override { return hypre_solver_name(o_); }
  void numbering_changed() override { numbering_changed_ = true; }
  void start() override {
    if (part_) return;
    comm_ = spawn_workers(o_.ranks - 1, &inter_);
    MPI_Comm_size(comm_, &size_);
    MPI_Bcast(&o_, sizeof o_, MPI_BYTE, 0, comm_);
    part_ = std::make_unique<AmgKrylov>(o_, comm_);
  }

 private:
  void send_rows(const SparseMatrix& A, const Eigen::VectorXd& b, const Eigen::VectorXd& x);

  HypreOptions o_;
  MPI_Comm comm_ = MPI_COMM_NULL;
  MPI_Comm inter_ = MPI_COMM_NULL;  // to the workers
  int size_ = 1;
  std::unique_ptr<AmgKrylov> part_;  // this rank's share, from start()
  std::vector<int> ends_;            // row ends of the caller's matrix (it may be uncompressed)
  // Each worker's rows on their way to it, kept from step to step: fresh buffers cost page
  // faults that, at 1e6 rows, took longer than the transfer.
  std::vector<Buffer> outbox_;
  bool numbering_changed_ = false;
};

SolveReport RanksSolver::solve(const SparseMatrix& A, const Eigen::VectorXd& b,
                               Eigen::VectorXd& x) {
  start();
  const int n = static_cast<int>(A.rows());
  if (auto zero = zero_rhs(b, x)) return *zero;
  if (x.size() != n) x = Eigen::VectorXd::Zero(n);
  const auto t0 = AmgKrylov::Clock::now();
  row_ends(A, ends_);
  send_rows(A, b, x);
  if (numbering_changed_) part_->numbering_changed();
  numbering_changed_ = false;
  const LocalRows rows = row_block(A, ends_, 0, part_start(n, size_, 1));
  SolveReport r = part_->solve(rows, b.data(), x.data(), nullptr, &b, t0);
  for (int k = 1; k < size_; ++k) {
    const int lo = part_start(n, size_, k), hi = part_start(n, size_, k + 1);
    MPI_Recv(x.data() + lo, hi - lo, MPI_DOUBLE, k, kTagResult, comm_, MPI_STATUS_IGNORE);
  }
  return r;
}

// The workers' rows, all packed (so that nothing can fail half-way through the sends) and
// sent before this rank loads its own.
void RanksSolver::send_rows(const SparseMatrix& A, const Eigen::VectorXd& b,
                            const Eigen::VectorXd& x) {
  const int n = static_cast<int>(A.rows());
  const int* outer = A.outerIndexPtr();
  outbox_.resize(size_);
  for (int k = 1; k < size_; ++k) {
    const int lo = part_start(n, size_, k), hi = part_start(n, size_, k + 1);
    Buffer& out = outbox_[k];
    out.ptr.assign(hi - lo + 1, 0);
    for (int i = lo; i < hi; ++i) out.ptr[i - lo + 1] = out.ptr[i - lo] + (ends_[i] - outer[i]);
    out.col.resize(out.ptr.back());
    out.val.resize(out.ptr.back());
#pragma omp parallel for schedule(static)
    for (int i = lo; i < hi; ++i) {
      std::copy(A.innerIndexPtr() + outer[i], A.innerIndexPtr() + ends_[i],
                out.col.data() + out.ptr[i - lo]);
      std::copy(A.valuePtr() + outer[i], A.valuePtr() + ends_[i], out.val.data() + out.ptr[i - lo]);
    }
  }
  for (int k = 1; k < size_; ++k) {
    const Buffer& out = outbox_[k];
    Header h;
    h.command = kSolve;
    h.n = n;
    h.lo = part_start(n, size_, k);
    h.hi = part_start(n, size_, k + 1);
    h.nnz = out.ptr.back();
    h.numbering_changed = numbering_changed_ ? 1 : 0;
    const int m = h.hi - h.lo;
    MPI_Send(&h, sizeof h, MPI_BYTE, k, kTagHeader, comm_);
    MPI_Send(out.ptr.data(), m + 1, MPI_INT, k, kTagData, comm_);
    MPI_Send(out.col.data(), out.ptr.back(), MPI_INT, k, kTagData, comm_);
    MPI_Send(out.val.data(), out.ptr.back(), MPI_DOUBLE, k, kTagData, comm_);
    MPI_Send(b.data() + h.lo, m, MPI_DOUBLE, k, kTagData, comm_);
    MPI_Send(x.data() + h.lo, m, MPI_DOUBLE, k, kTagData, comm_);
  }
}

// A worker's loop: solve the parts rank 0 sends until it says finish. Waits for the next
// system with a sleeping poll (naps growing from 10 us to 0.5 ms), so an idle worker leaves
// its core to the OpenMP threads of the other stages: a blocking receive would spin on it.
void serve(const HypreOptions& o, MPI_Comm comm) {
  AmgKrylov part(o, comm);
  Buffer in;
  for (;;) {
    int ready = 0;
    MPI_Status status;
    for (std::chrono::microseconds nap(10);;
         nap = std::min(2 * nap, std::chrono::microseconds(500))) {
      MPI_Iprobe(0, kTagHeader, comm, &ready, &status);
      if (ready) break;
      std::this_thread::sleep_for(nap);
    }
    Header h;
    MPI_Recv(&h, sizeof h, MPI_BYTE, 0, kTagHeader, comm, MPI_STATUS_IGNORE);
    if (h.command != kSolve) return;
    const int m = h.hi - h.lo;
    const int nnz = static_cast<int>(h.nnz);
    in.ptr.resize(m + 1);
    in.col.resize(h.nnz);
    in.val.resize(h.nnz);
    in.b.resize(m);
    in.x.resize(m);
    MPI_Recv(in.ptr.data(), m + 1, MPI_INT, 0, kTagData, comm, MPI_STATUS_IGNORE);
    MPI_Recv(in.col.data(), nnz, MPI_INT, 0, kTagData, comm, MPI_STATUS_IGNORE);
    MPI_Recv(in.val.data(), nnz, MPI_DOUBLE, 0, kTagData, comm, MPI_STATUS_IGNORE);
    MPI_Recv(in.b.data(), m, MPI_DOUBLE, 0, kTagData, comm, MPI_STATUS_IGNORE);
    MPI_Recv(in.x.data(), m, MPI_DOUBLE, 0, kTagData, comm, MPI_STATUS_IGNORE);
    if (h.numbering_changed) part.numbering_changed();
    LocalRows rows;
    rows.n = h.n;
    rows.lo = h.lo;
    rows.hi = h.hi;
    rows.begin = in.ptr.data();
    rows.end = in.ptr.data() + 1;
    rows.col = in.col.data();
    rows.val = in.val.data();
    part.solve(rows, in.b.data(), in.x.data(), nullptr, nullptr, AmgKrylov::Clock::now());
    MPI_Send(in.x.data(), m, MPI_DOUBLE, 0, kTagResult, comm);
  }
}

// The exit codes are isph's (README, exit codes): 2 for a process not started by a solver, 3
// for a failure (MPI would not start, or a rank failed); never 1.
int run_solver_worker() {
  int provided = 0;
  if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) return 3;
  MPI_Comm parent = MPI_COMM_NULL;
  MPI_Comm_get_parent(&parent);
  if (parent == MPI_COMM_NULL) {
    fmt::print(stderr, "{}: not started by an isph solver\n", kWorkerFlag);
    MPI_Finalize();
    return 2;
  }
  HYPRE_Init();
  MPI_Comm comm = MPI_COMM_NULL;
  MPI_Intercomm_merge(parent, 1, &comm);
  HypreOptions o;
  MPI_Bcast(&o, sizeof o, MPI_BYTE, 0, comm);
  try {
    serve(o, comm);
  } catch (const std::exception& e) {
    // The other ranks wait in the solve: MPI ends the whole run, which then at least says why.
    fmt::print(stderr, "isph: solver rank failed: {}\n", e.what());
    MPI_Abort(comm, 3);
  }
  MPI_Comm_free(&comm);
  MPI_Comm_disconnect(&parent);
  HYPRE_Finalize();
  MPI_Finalize();
  return 0;
}

}  // namespace

std::optional<int> maybe_run_solver_worker(int argc, char** argv) {
  if (argc < 2 || std::string_view(argv[1]) != kWorkerFlag) return std::nullopt;
  std::signal(SIGINT, SIG_IGN);
  return run_solver_worker();
}

std::unique_ptr<LinearSolver> make_hypre_solver_on_ranks(const HypreOptions& options) {
  return std::make_unique<RanksSolver>(options);
}

}  // namespace isph
