#!/usr/bin/env bash
# isph on a busy machine: the hydrostatic tank (200 steps) and the Lee (2011) dam break
# (0.2 s simulated), each run with one thread and with the default thread count, first on
# the machine as it is ("idle") and then beside J competing single-thread jobs (`yes`,
# started at this script's niceness). Prints the fastest of R runs per cell (wall-clock of
# the whole process) and the ratios to the 1-thread run under the same load.
#
# Usage: bench/busy_machine.sh [-b BUILD_DIR] [-r REPEATS] [-j JOBS] [-c "hydrostatic lee"]
#                              [-- extra isph run arguments]
#   -j JOBS  competing jobs (default: the number of cores)
# Environment: the "default threads" runs get the caller's environment without
# OMP_NUM_THREADS (so e.g. OMP_WAIT_POLICY=passive bench/busy_machine.sh measures that);
# the 1-thread runs get OMP_NUM_THREADS=1.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="${ISPH_ROOT:-$(dirname "$here")}"
build="$root/build"
repeats=3
jobs="$(getconf _NPROCESSORS_ONLN)"
cases="hydrostatic lee"
while getopts "b:r:j:c:h" opt; do
  case "$opt" in
    b) build="$OPTARG" ;;
    r) repeats="$OPTARG" ;;
    j) jobs="$OPTARG" ;;
    c) cases="$OPTARG" ;;
    h) sed -n '2,13p' "$0"; exit 0 ;;
    *) exit 2 ;;
  esac
done
shift $((OPTIND - 1))
[[ "${1:-}" == "--" ]] && shift
extra=("$@")
isph="$build/isph"
[[ -x "$isph" ]] || { echo "busy_machine: $isph not found (build first)" >&2; exit 2; }
work="$(mktemp -d -t isph-busy.XXXXXX)"
hogs=()
cleanup() {
  for p in "${hogs[@]}"; do kill "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT

case_args() {  # name -> isph run arguments
  case "$1" in
    hydrostatic) echo "$root/cases/hydrostatic.toml --set time.max_steps=200" ;;
    lee) echo "$root/cases/dambreak_lee2011.toml --set time.end=0.2" ;;
    *) echo "busy_machine: unknown case $1 (hydrostatic, lee)" >&2; exit 2 ;;
  esac
}

# One run; prints its wall-clock seconds and the thread count it reported in run.json.
one_run() {  # case threads(1|default)
  local dir="$work/run" t0 t1
  rm -rf "$dir"
  t0="$(date +%s.%N)"
  if [[ "$2" == 1 ]]; then
    OMP_NUM_THREADS=1 "$isph" run $(case_args "$1") --out "$dir" --no-snapshots "${extra[@]}" 2> "$work/log"
  else
    env -u OMP_NUM_THREADS "$isph" run $(case_args "$1") --out "$dir" --no-snapshots "${extra[@]}" 2> "$work/log"
  fi || { echo "busy_machine: isph failed:" >&2; tail -3 "$work/log" >&2; exit 3; }
  t1="$(date +%s.%N)"
  /usr/bin/python3 -c 'import json, sys; print(float(sys.argv[2]) - float(sys.argv[1]), json.load(open(sys.argv[3]))["threads"])' \
    "$t0" "$t1" "$dir/run.json"
}

results="$work/results"
: > "$results"
measure() {  # load-label
  for c in $cases; do
    for t in 1 default; do
      for ((r = 1; r <= repeats; ++r)); do
        read -r s th < <(one_run "$c" "$t")
        echo "$1 $c $t $s $th" >> "$results"
        echo "#   $1 $c threads=$t (ran $th): $(printf %.2f "$s") s" >&2
      done
    done
  done
}

echo "# machine: $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(getconf _NPROCESSORS_ONLN) cores; $("$isph" --version 2>&1)"
echo "# load average before: $(cut -d' ' -f1-3 /proc/loadavg); OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-unset} GOMP_SPINCOUNT=${GOMP_SPINCOUNT:-unset}; extra: ${extra[*]:-none}"
measure idle
for ((j = 0; j < jobs; ++j)); do
  yes > /dev/null &
  hogs+=($!)
done
measure busy
for p in "${hogs[@]}"; do kill "$p" 2>/dev/null || true; done
hogs=()
echo "# load average after: $(cut -d' ' -f1-3 /proc/loadavg)"

/usr/bin/python3 - "$results" "$jobs" <<'PY'
import sys
rows = [l.split() for l in open(sys.argv[1]) if l.strip()]
best, ran = {}, {}
for load, case, t, s, th in rows:
    key = (load, case, t)
    best[key] = min(best.get(key, float("inf")), float(s))
    ran.setdefault(key, set()).add(th)
print()
print(f"| case | idle, 1 thread | idle, default | ratio | busy ({sys.argv[2]} jobs), 1 thread | busy, default | ratio |")
print("|---|---|---|---|---|---|---|")
for case in dict.fromkeys(r[1] for r in rows):
    cells = []
    for load in ("idle", "busy"):
        one, dflt = best.get((load, case, "1")), best.get((load, case, "default"))
        th = ",".join(sorted(ran.get((load, case, "default"), [])))
        cells += [f"{one:.2f} s", f"{dflt:.2f} s ({th} thr.)", f"**{dflt / one:.2f}x**"]
    print(f"| {case} | " + " | ".join(cells) + " |")
print()
print("(fastest of the repeats, whole-process wall-clock; ratio = default threads / 1 thread under the same load)")
PY
