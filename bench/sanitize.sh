#!/usr/bin/env bash
# Builds isph and its tests with AddressSanitizer and UndefinedBehaviorSanitizer (GCC, Debug
# with -O1) into build-asan/ and runs the tests under them; any report fails the run.
#   bench/sanitize.sh            # the unit tests (ctest -L unit), a minute or two
#   bench/sanitize.sh -L validation -R Hydrostatic   # extra arguments go to ctest
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo"
tools/deps.sh
flags="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all -O1 -g"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DISPH_BUILD_BENCH=OFF \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
cmake --build build-asan -j"$(getconf _NPROCESSORS_ONLN)"
# Open MPI and hypre are not instrumented and keep some memory until exit: leaks are not
# checked (detect_leaks=0); every other ASan and UBSan report stops the test that hit it.
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:halt_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}
if (($# == 0)); then set -- -L unit; fi
ctest --test-dir build-asan --output-on-failure "$@"
