#include "isph/cases/names.hpp"

namespace isph {

std::string to_string(Scheme s) { return std::string(name_of(s)); }
std::string to_string(SourceTerm s) { return std::string(name_of(s)); }
std::string to_string(PpeSolver s) { return std::string(name_of(s)); }
std::string to_string(Krylov k) { return std::string(name_of(k)); }
std::string to_string(SurfaceCriterion s) { return std::string(name_of(s)); }

}  // namespace isph
