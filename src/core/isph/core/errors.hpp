#pragma once
// The errors of every layer, in one place, so that a layer that reports one needs no header of
// the layer that throws it. The CLI maps them to exit codes: InputError, and a GeometryError
// (which prepare_case turns into one), to 2; a SimulationError to 3.
#include <stdexcept>
#include <string>

namespace isph {

// Bad input: the message names the file, the line (when known) and the key.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A geometry the builder or a measurement cannot make (reported as bad input).
struct GeometryError : std::runtime_error {
  GeometryError(std::string key, const std::string& what)
      : std::runtime_error(what), key(std::move(key)) {}
  std::string key;  // the case-file key at fault, e.g. "fluid_block[0]"
};

// A run that cannot go on (solver failure, NaN, particles lost). The state before the
// failing step is kept, so callers can still write it.
struct SimulationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A checkpoint file that cannot be read (missing, cut, damaged, another format).
struct CheckpointError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace isph
