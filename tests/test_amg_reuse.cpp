// The rule by which the hypre solver keeps or rebuilds its AMG hierarchy (isph::AmgReuse),
// driven with sequences of solves as a run makes them, without hypre.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "isph/hypre/amg_reuse.hpp"

namespace {

using isph::AmgReuse;

// One solve of a run: a system of `rows` rows that takes `iterations`, its numbering changed
// since the last one when `renumbered`.
struct Solve {
  int rows = 100;
  int iterations = 5;
  bool renumbered = false;
};

// The solver's use of the rule: ask before each solve, report its iterations after. Returns
// the decision for each solve: 'n' a new hierarchy, 'k' the kept one.
std::string decisions(AmgReuse& reuse, const std::vector<Solve>& solves) {
  std::string out;
  for (const Solve& s : solves) {
    if (s.renumbered) reuse.numbering_changed();
    if (reuse.keep(s.rows)) {
      out += 'k';
      reuse.solved_on_kept(s.iterations);
    } else {
      out += 'n';
      reuse.solved_on_new(s.rows, s.iterations);
    }
  }
  return out;
}

// HypreOptions' defaults: reuse on, factor 3, a setup worth 8 iterations.
AmgReuse default_rule() { return AmgReuse(true, 3.0, 8); }

TEST(AmgReuse, KeepsOnlyAHierarchyBuiltForTheSameSize) {
  AmgReuse reuse = default_rule();
  EXPECT_FALSE(reuse.keep(100));  // none built yet
  EXPECT_EQ(decisions(reuse, {{100, 5}, {100, 5}, {101, 5}, {101, 5}, {100, 5}}), "nknkn");
}

TEST(AmgReuse, OffBuildsForEverySolve) {
  AmgReuse reuse(false, 3.0, 8);
  EXPECT_EQ(decisions(reuse, {{100, 5}, {100, 5}, {100, 5}}), "nnn");
}

TEST(AmgReuse, ANumberingChangeBuildsOnceAndReuseResumes) {
  AmgReuse reuse = default_rule();
  EXPECT_EQ(decisions(reuse, {{100, 5}, {100, 5}, {100, 5, true}, {100, 5}, {100, 5}}), "nknkk");
  // Two changes before one solve are one rebuild.
  reuse.numbering_changed();
  reuse.numbering_changed();
  EXPECT_EQ(decisions(reuse, {{100, 5}, {100, 5}}), "nk");
}

TEST(AmgReuse, RebuildsOnceTheExtraIterationsPayForASetup) {
  // Reference 5: each kept solve of 7 costs 2 more, the fourth brings the excess to 8.
  AmgReuse reuse = default_rule();
  EXPECT_EQ(decisions(reuse, {{100, 5}, {100, 7}, {100, 7}, {100, 7}, {100, 7}, {100, 7}}),
            "nkkkkn");
  // Kept solves cheaper than the reference bank nothing.
  AmgReuse cheap_first = default_rule();
  EXPECT_EQ(decisions(cheap_first,
                      {{100, 5}, {100, 3}, {100, 7}, {100, 7}, {100, 7}, {100, 7}, {100, 7}}),
            "nkkkkkn");
  // 3 + 4 + 0 + 1 beyond the reference.
  AmgReuse uneven = default_rule();
  EXPECT_EQ(decisions(uneven, {{100, 5}, {100, 8}, {100, 9}, {100, 5}, {100, 6}, {100, 5}}),
            "nkkkkn");
}

TEST(AmgReuse, RebuildsAfterOneSolveNeedingMoreThanFactorTimesTheReference) {
  AmgReuse reuse(true, 3.0, 1000);  // amortisation out of the way
  EXPECT_EQ(decisions(reuse, {{100, 5}, {100, 15}, {100, 15}, {100, 16}, {100, 5}}), "nkkkn");
}

TEST(AmgReuse, AKeptHierarchyGetsFactorTimesTheReferencePlusTwo) {
  AmgReuse reuse = default_rule();
  reuse.solved_on_new(100, 5);
  EXPECT_EQ(reuse.kept_iteration_limit(), 17);
  reuse.solved_on_new(100, 0);  // a solve that needed none counts as one
  EXPECT_EQ(reuse.kept_iteration_limit(), 5);
  AmgReuse tighter(true, 1.5, 8);
  tighter.solved_on_new(100, 5);
  EXPECT_EQ(tighter.kept_iteration_limit(), 10);  // ceil(7.5) + 2
}

// A kept hierarchy that fails within its limit is rebuilt in the same solve; the iterations
// with the new one are then the reference, and the excess starts again.
TEST(AmgReuse, AStaleHierarchyRebuiltInASolveStartsAFreshCount) {
  AmgReuse reuse = default_rule();
  EXPECT_EQ(decisions(reuse, {{100, 5}, {100, 7}, {100, 7}, {100, 7}}), "nkkk");  // excess 6
  reuse.solved_on_new(100, 6);
  EXPECT_EQ(reuse.kept_iteration_limit(), 20);
  EXPECT_EQ(decisions(reuse, {{100, 8}, {100, 8}, {100, 8}, {100, 8}}), "kkkk");  // excess 8
  EXPECT_EQ(decisions(reuse, {{100, 6}}), "n");
}

}  // namespace
