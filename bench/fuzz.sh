#!/usr/bin/env bash
# Fuzzes the case reader and builder (fuzz/fuzz_case.cpp) with libFuzzer, AddressSanitizer
# and UndefinedBehaviorSanitizer (clang, -O1) built into build-fuzz/, seeded with the shipped
# cases (as they are, at 4x their spacing so that they build within the target's memory
# budget, and with --set lines). Any crash, leak, sanitizer report, uncaught exception or
# input slower than 10 s is a finding: libFuzzer stops, saves the input in
# build-fuzz/artifacts/ and this script exits non-zero.
#   bench/fuzz.sh            # 100,000 inputs
#   bench/fuzz.sh 20000 -seed=1   # N inputs; further arguments go to libFuzzer
#   bench/fuzz.sh 1000000 -max_total_time=1800   # at most N inputs or 30 minutes
# Re-run one input: build-fuzz/fuzz/fuzz_case build-fuzz/artifacts/crash-...
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo"
runs=${1:-100000}
(($# > 0)) && shift
tools/deps.sh
command -v clang++ >/dev/null || { echo "fuzz.sh: clang++ is needed (apt-get install clang)" >&2; exit 2; }
flags="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -O1 -g"
cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug \
  -DISPH_BUILD_FUZZ=ON -DISPH_BUILD_TESTS=OFF -DISPH_BUILD_BENCH=OFF \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
cmake --build build-fuzz --target fuzz_case -j"$(getconf _NPROCESSORS_ONLN)"

seeds=build-fuzz/seeds corpus=build-fuzz/corpus artifacts=build-fuzz/artifacts
rm -rf "$seeds"
mkdir -p "$seeds" "$corpus" "$artifacts"
for f in cases/*.toml; do
  name=$(basename "$f" .toml)
  cp "$f" "$seeds/$name.toml"
  awk '/^spacing *=/ { printf "spacing = %g\n", $3 * 4; next } { print }' "$f" >"$seeds/${name}_coarse.toml"
  { echo "--set particles.spacing=0.1"; echo "--set probe.0.position=[0.5, 0.01]"; cat "$f"; } \
    >"$seeds/${name}_sets.toml"
done
# The case keys and TOML's punctuation, for the mutations.
{
  grep -hoE '^[a-z_]+ *=' cases/*.toml | sed -E 's/ *=$//' | sort -u | sed 's/.*/"&"/'
  grep -hoE '^\[\[?[a-z_.]+\]\]?' cases/*.toml | sort -u | sed 's/.*/"&"/'
  printf '"%s"\n' ' = ' '[' ']' '{' '}' ',' '.' 'inf' 'nan' '-1' '0' '1e300' '1e-300' 'true' \
    '"' "'" '"""' '#' '\\n'
} >build-fuzz/case.dict

export OMP_NUM_THREADS=1
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
start=$(date +%s)
build-fuzz/fuzz/fuzz_case -runs="$runs" -max_len=16384 -timeout=10 -rss_limit_mb=2048 \
  -dict=build-fuzz/case.dict -artifact_prefix="$artifacts/" -print_final_stats=1 "$@" \
  "$corpus" "$seeds"
echo "fuzz.sh: no finding in $(($(date +%s) - start)) s (inputs run: stat::number_of_executed_units above)"
