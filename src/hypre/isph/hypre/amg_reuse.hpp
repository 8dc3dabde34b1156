#pragma once
// When the hypre solver keeps the BoomerAMG hierarchy of an earlier system as the
// preconditioner of the next one, and when it builds a new one (HypreOptions::reuse_setup).
// Counted in iterations, not seconds, so the decisions, and with them the results, do not
// depend on the machine's load.
namespace isph {

class AmgReuse {
 public:
  // enabled: reuse at all; factor: HypreOptions::reuse_factor; setup_iterations: what one
  // setup costs, in iterations (HypreOptions::setup_iterations).
  AmgReuse(bool enabled, double factor, int setup_iterations)
      : enabled_(enabled), factor_(factor), setup_iterations_(setup_iterations) {}

  // Before a solve of `rows` rows: keep the hierarchy last built? Only for a system of the
  // same size and numbering, and only while it has not been judged stale.
  bool keep(int rows) const;
  // The iterations a kept hierarchy gets in one solve before it is judged stale and rebuilt
  // at once: factor x those a fresh one took, plus 2 (a shifted row numbering can otherwise
  // cost 5-10x the iterations).
  int kept_iteration_limit() const;

  // The rows of the next system belong to other particles than those of the last one.
  void numbering_changed() { rebuild_next_ = true; }
  // After a solve of `rows` rows whose hierarchy was built in it (at its start, or when a
  // kept one proved stale): the iterations taken with that hierarchy become the reference.
  void solved_on_new(int rows, int iterations);
  // After a solve on a kept hierarchy: rebuild for the next system once the iterations
  // beyond the reference add up to the price of a setup (amortisation), or once one solve
  // needs more than factor x the reference.
  void solved_on_kept(int iterations);

 private:
  bool enabled_;
  double factor_;
  int setup_iterations_;
  int hierarchy_rows_ = -1;  // rows of the system the hierarchy was built for; -1: none
  int reference_iterations_ = 1;
  int excess_iterations_ = 0;  // iterations beyond the reference since the last setup
  bool rebuild_next_ = false;
};

}  // namespace isph
