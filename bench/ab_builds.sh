#!/usr/bin/env bash
# Two or more builds of isph side by side on the Lee dam break: the runs alternate (A B A B
# ...), so a machine whose speed drifts (other jobs, a shared host) slows every build alike, and
# each stage's time is the fastest of the repeats. Prints a table of the stages
# (run.json "stage_seconds"), the wall-clock, the steps and the mean PPE iterations, and each
# build's wall-clock over the first's.
#
#   bench/ab_builds.sh [-r REPEATS] [-t T_END] BUILD_DIR... [-- --set key=value ...]
#   e.g. bench/ab_builds.sh -r 3 -t 1.0 /tmp/main-build build
#
# The --set overrides go to every run. One thread each (OMP_NUM_THREADS=1), no snapshots.
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
repeats=3 t_end=1.0
while getopts "r:t:" opt; do
  case $opt in
    r) repeats=$OPTARG ;;
    t) t_end=$OPTARG ;;
    *) echo "usage: $0 [-r REPEATS] [-t T_END] BUILD_DIR... [-- --set key=value ...]" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
builds=()
while [[ $# -gt 0 && $1 != -- ]]; do builds+=("$1"); shift; done
[[ ${1:-} == -- ]] && shift
[[ ${#builds[@]} -ge 1 ]] || { echo "$0: give at least one build directory" >&2; exit 2; }
for b in "${builds[@]}"; do
  [[ -x $b/isph ]] || { echo "$0: no isph in $b" >&2; exit 2; }
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for ((i = 1; i <= repeats; ++i)); do
  for k in "${!builds[@]}"; do
    OMP_NUM_THREADS=1 "${builds[$k]}/isph" run "$repo/cases/dambreak_lee2011.toml" \
      --out "$work/run" --no-snapshots --set time.end="$t_end" "$@" --overwrite >/dev/null 2>&1
    /usr/bin/python3 - "$work/run" "$k" >>"$work/runs.jsonl" <<'PY'
import csv, json, sys
run = json.load(open(sys.argv[1] + "/run.json"))
rows = list(csv.DictReader(open(sys.argv[1] + "/diagnostics.csv")))
print(json.dumps({"build": int(sys.argv[2]), "stages": run["stage_seconds"],
                  "wall": run["wall_clock_seconds"], "steps": run["steps"],
                  "iterations": sum(float(r["ppe_iterations"]) for r in rows) / len(rows)}))
PY
  done
done
/usr/bin/python3 - "$work/runs.jsonl" "$t_end" "$repeats" "${builds[@]}" <<'PY'
import json, sys
runs = [json.loads(line) for line in open(sys.argv[1])]
names = sys.argv[4:]
by = [[r for r in runs if r["build"] == k] for k in range(len(names))]
print(f"Lee dam break to t = {sys.argv[2]} s, 1 thread, fastest of {sys.argv[3]} alternating runs (s)\n")
print("| stage | " + " | ".join(names) + " |")
print("|---" * (len(names) + 1) + "|")
for stage in sorted(by[0][0]["stages"]):
    print(f"| {stage} | " + " | ".join(f"{min(r['stages'][stage] for r in b):.2f}" for b in by) + " |")
walls = [min(r["wall"] for r in b) for b in by]
print("| **wall** | " + " | ".join(f"**{w:.2f}**" for w in walls) + " |")
print("| steps | " + " | ".join(str(b[0]["steps"]) for b in by) + " |")
print("| PPE iterations (mean) | " + " | ".join(f"{b[0]['iterations']:.2f}" for b in by) + " |")
print("| wall / first build's | " + " | ".join(f"{w / walls[0]:.2f}x" for w in walls) + " |")
PY
