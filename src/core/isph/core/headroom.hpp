#pragma once
// How the arrays that are rebuilt every step with about as many entries as the last time
// (the neighbour list, the kernel pairs) grow: room for an eighth more than the last count,
// renewed only when less than half of that is left, so that a build with a few entries more
// than the last neither copies nor touches the whole array again (at 1e6 particles, renewing
// whenever the count grew raised the peak memory by 0.5 GB; docs/performance.md).
#include <cstddef>

namespace isph {

inline std::size_t headroom_for(std::size_t last) { return last + last / 8; }
inline bool headroom_short(std::size_t capacity, std::size_t last) {
  return capacity < last + last / 16;
}

}  // namespace isph
