#!/usr/bin/env bash
# Builds isph and runs its whole test suite with CTest. Extra arguments go to ctest
# (e.g. `tools/test.sh -R Kernel`). Exits non-zero when the build or any test fails.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo"

"$repo/tools/build.sh"

# Tests run one process at a time; keep each single-threaded unless the caller says otherwise.
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}

log=$(mktemp)
trap 'rm -f "$log"' EXIT
status=0
ctest --test-dir build --output-on-failure "$@" 2>&1 | tee "$log" || status=$?

# Repeat CTest's closing summary ("N% tests passed, M tests failed out of K") as the last
# line, where it is easy to find after the output of failing tests.
summary=$(grep -E '^[0-9]+% tests passed' "$log" | tail -n 1 || true)
echo "test: ${summary:-ctest printed no summary (exit code $status)}"
exit "$status"
