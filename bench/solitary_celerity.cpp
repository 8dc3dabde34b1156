// Prints c / sqrt(g d) of the fully nonlinear solitary wave of height H/d (the first argument),
// as cases/stream_function_wave.hpp computes it; bench/solitary_flat.sh divides the measured
// speeds by it.
#include <cstdio>
#include <cstdlib>

#include "isph/cases/stream_function_wave.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: solitary_celerity H/d\n");
    return 2;
  }
  const double ratio = std::atof(argv[1]);
  if (!(ratio > 0.0 && ratio <= 0.6)) {
    std::fprintf(stderr, "solitary_celerity: H/d must lie in (0, 0.6]\n");
    return 2;
  }
  std::printf("%.10f\n", isph::StreamFunctionSolitaryWave(ratio).celerity());
  return 0;
}
