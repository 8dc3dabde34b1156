#!/usr/bin/env bash
# Instructions per step of the Lee dam break through its first impact, counted by callgrind:
# a measure of the step's cost that other jobs on the machine do not disturb (wall-clock on a
# shared machine spreads by 2x). Runs the case to T0 with a checkpoint there, then resumes it
# under callgrind to T1 and prints the instructions per step, in total and in hypre.
#
#   bench/step_instructions.sh [-b BUILD] [-0 T0] [-1 T1] [-- --set key=value ...]
#
# The --set overrides apply to the run to T0 (a resumed run takes its case unchanged).
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="$repo/build" t0=0.5 t1=0.53
while getopts "b:0:1:" opt; do
  case $opt in
    b) build=$OPTARG ;;
    0) t0=$OPTARG ;;
    1) t1=$OPTARG ;;
    *) echo "usage: $0 [-b BUILD] [-0 T0] [-1 T1] [-- --set key=value ...]" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
command -v valgrind >/dev/null || { echo "$0: needs valgrind (apt-get install valgrind)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1
"$build/isph" run "$repo/cases/dambreak_lee2011.toml" --out "$work/run" --no-snapshots \
  --set time.end="$t0" --set time.checkpoint_interval="$t0" "$@" > "$work/log" 2>&1
steps0=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['steps'])" "$work/run/run.json")
valgrind --tool=callgrind --callgrind-out-file="$work/cg.out" \
  "$build/isph" run --resume "$work/run" --set time.end="$t1" > "$work/log" 2>&1
steps1=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['steps'])" "$work/run/run.json")
total=$(grep -m1 '^summary:' "$work/cg.out" | awk '{print $2}')
hypre=$(callgrind_annotate "$work/cg.out" 2>/dev/null | grep -i 'libHYPRE' | awk '{gsub(",","",$1); s+=$1} END {printf "%.0f", s}')
/usr/bin/python3 - "$total" "$hypre" "$((steps1 - steps0))" "$t0" "$t1" "$*" <<'PY'
import sys
total, hypre, steps = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
print(f"Lee dam break t = {sys.argv[4]}-{sys.argv[5]} s {sys.argv[6]}: {steps} steps, "
      f"{total / steps / 1e6:.1f} M instructions per step, of which hypre {hypre / steps / 1e6:.1f} M "
      f"({100 * hypre / total:.0f} %)")
PY
