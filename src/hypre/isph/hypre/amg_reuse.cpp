#include "isph/hypre/amg_reuse.hpp"

#include <algorithm>
#include <cmath>

namespace isph {

bool AmgReuse::keep(int rows) const {
  return enabled_ && hierarchy_rows_ == rows && !rebuild_next_;
}

int AmgReuse::kept_iteration_limit() const {
  return static_cast<int>(std::ceil(factor_ * reference_iterations_)) + 2;
}

void AmgReuse::solved_on_new(int rows, int iterations) {
  hierarchy_rows_ = rows;
  reference_iterations_ = std::max(1, iterations);
  excess_iterations_ = 0;
  rebuild_next_ = false;
}

void AmgReuse::solved_on_kept(int iterations) {
  excess_iterations_ += std::max(0, iterations - reference_iterations_);
  rebuild_next_ =
      excess_iterations_ >= setup_iterations_ || iterations > factor_ * reference_iterations_;
}

}  // namespace isph
