#!/usr/bin/env bash
# isph side by side with two peers on the Lee et al. (2011) dam break: dx = 0.01 m (3200
# fluid particles), 1 s simulated, 1 thread, no particle output. isph runs the shipped case
# (mixed source term); the peers, when their builds are given, run our input files for them
# (SPlisHSPlasH DFSPH with its example scene's settings and with its code defaults,
# DualSPHysics WCSPH with the Verlet and the Symplectic step). Prints wall-clock, CPU time
# (user + sys), steps and each run's wall-clock and CPU time relative to isph's (each the
# fastest of R passes), then the peers' versions as their logs give them.
#
# Usage: bench/peers.sh [-b BUILD_DIR] [-r REPEATS] [-s SPLISHSPLASH_DIR] [-d DUALSPHYSICS_DIR]
#                       [-i PEER_INPUTS_DIR] [-c "dfsph_ex dfsph dsph_verlet dsph"]
#   -s DIR  a SPlisHSPlasH tree with bin/SPHSimulator and data/models/UnitBox.obj
#   -d DIR  a DualSPHysics tree with bin/linux/GenCase_linux64 and DualSPHysics5.*CPU_linux64
#   -i DIR  the peer input files (DamBreak2D_1p6_*.json / *_Def.xml; default $ISPH_PEER_INPUTS,
#           else ../shared/peers beside the source tree)
# Without -s and -d only isph runs. The peers are not dependencies of isph: build them
# yourself from their public repositories, outside this tree.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="${ISPH_ROOT:-$(dirname "$here")}"
build="$root/build"
repeats=3
sph=""
dsph=""
inputs="${ISPH_PEER_INPUTS:-$(dirname "$root")/shared/peers}"
codes="dfsph_ex dfsph dsph_verlet dsph"
while getopts "b:r:s:d:i:c:h" opt; do
  case "$opt" in
    b) build="$OPTARG" ;;
    r) repeats="$OPTARG" ;;
    s) sph="$(cd "$OPTARG" && pwd)" ;;
    d) dsph="$(cd "$OPTARG" && pwd)" ;;
    i) inputs="$OPTARG" ;;
    c) codes="$OPTARG" ;;
    h) sed -n '2,17p' "$0"; exit 0 ;;
    *) exit 2 ;;
  esac
done
isph="$build/isph"
[[ -x "$isph" ]] || { echo "peers: $isph not found (build first)" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "peers: /usr/bin/time not found (apt-get install time)" >&2; exit 2; }
if [[ -n "$sph$dsph" ]]; then
  [[ -d "$inputs" ]] || { echo "peers: no peer inputs in $inputs (give -i DIR)" >&2; exit 2; }
  inputs="$(cd "$inputs" && pwd)"
fi
work="$(mktemp -d -t isph-peers.XXXXXX)"
trap 'rm -rf "$work"' EXIT
results="$work/results"
: > "$results"

# Runs a command on 1 thread; appends "label wall_s cpu_s steps" to the results. The step
# count comes from the function named by $3, given the run folder.
timed() {  # label run-folder steps-function command...
  local label=$1 dir=$2 steps_of=$3 t0 t1
  shift 3
  rm -rf "$dir"
  mkdir -p "$dir"
  t0="$(date +%s.%N)"
  if ! OMP_NUM_THREADS=1 /usr/bin/time -f "%U %S" -o "$dir/cpu" "$@" > "$dir/log" 2>&1; then
    echo "peers: $label failed:" >&2
    tail -5 "$dir/log" >&2
    return 0
  fi
  t1="$(date +%s.%N)"
  local cpu steps
  cpu="$(tail -1 "$dir/cpu" | awk '{print $1 + $2}')"
  steps="$("$steps_of" "$dir")"
  echo "$label $(echo "$t1 - $t0" | bc) $cpu $steps" >> "$results"
  echo "#   $label: $(printf %.2f "$(echo "$t1 - $t0" | bc)") s" >&2
}

isph_steps() { /usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1] + "/o/run.json"))["steps"])' "$1"; }
# SPlisHSPlasH sums and averages the step size: their ratio is the number of steps.
sph_steps() {
  /usr/bin/python3 - "$1/log" <<'PY'
import re, sys
log = open(sys.argv[1]).read()
num = lambda pat: float(re.search(pat, log).group(1))
print(round(num(r"Total number: Time step size: ([0-9.eE+-]+)") / num(r"Average number: Time step size: ([0-9.eE+-]+)")))
PY
}
# The solver's version line and that of the GenCase that wrote the case, from the solver's log.
dsph_versions() { sed -n -e 's/^\(DualSPHysics5 v.*\)/# \1/p' -e 's/^XML-App: \(GenCase .*\)/# \1/p' "$1" | head -2; }
dsph_steps() { sed -n 's/.*Steps of simulation\.*: *\([0-9,]*\).*/\1/p' "$1/log" | tr -d , | head -1; }

isph_run() {
  timed "isph-mixed" "$work/isph" isph_steps "$isph" run "$root/cases/dambreak_lee2011.toml" \
    --out "$work/isph/o" --no-snapshots --set time.end=1.0 --set ppe.source_term=mixed
}

# Our scene with the wall mesh named absolutely (the scenes name it relative to a layout).
sph_run() {  # label scene-file
  local scene="$work/$(basename "$2")"
  [[ -x "$sph/bin/SPHSimulator" && -f "$sph/data/models/UnitBox.obj" ]] ||
    { echo "peers: no bin/SPHSimulator or data/models/UnitBox.obj in $sph" >&2; return 0; }
  sed "s|\"[^\"]*UnitBox.obj\"|\"$sph/data/models/UnitBox.obj\"|" "$inputs/$2" > "$scene"
  timed "$1" "$work/$1" sph_steps "$sph/bin/SPHSimulator" --no-gui --stopAt 1.0 \
    --output-dir "$work/$1/o" "$scene"
  sed -n 's/.*\(SPlisHSPlasH version: .*\)/# \1/p' "$work/$1/log" | head -1 >> "$work/versions"
}

# GenCase once per definition (not timed), then the CPU solver.
dsph_run() {  # label definition-file
  local gencase="$dsph/bin/linux/GenCase_linux64" solver case="$work/$1_case"
  solver="$(ls "$dsph"/bin/linux/DualSPHysics5.*CPU_linux64 2> /dev/null | head -1)"
  [[ -x "$gencase" && -x "$solver" ]] ||
    { echo "peers: no bin/linux/GenCase_linux64 or DualSPHysics5.*CPU_linux64 in $dsph" >&2; return 0; }
  if [[ ! -f "$case/DamBreak2D_1p6.bi4" ]]; then
    mkdir -p "$case"
    cp "$inputs/$2" "$case/DamBreak2D_1p6_Def.xml"
    (cd "$case" && "$gencase" DamBreak2D_1p6_Def DamBreak2D_1p6 -save:all) > "$case/log" 2>&1 ||
      { echo "peers: GenCase failed on $2:" >&2; tail -5 "$case/log" >&2; return 0; }
  fi
  timed "$1" "$work/$1" dsph_steps "$solver" -name "$case/DamBreak2D_1p6" -dirout "$work/$1/o" \
    -ompthreads:1 -svres:1
  dsph_versions "$work/$1/log" >> "$work/versions"
}

echo "# machine: $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(getconf _NPROCESSORS_ONLN) cores; $("$isph" --version 2>&1)" \
  "($(git -C "$root" rev-parse --short HEAD 2> /dev/null || echo "no git")); 1 thread each"
echo "# load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
for ((r = 1; r <= repeats; ++r)); do
  isph_run
  for c in $codes; do
    case "$c" in
      dfsph_ex) [[ -n "$sph" ]] && sph_run "SPlisHSPlasH-DFSPH-example" DamBreak2D_1p6_DFSPH_Akinci_example.json ;;
      dfsph) [[ -n "$sph" ]] && sph_run "SPlisHSPlasH-DFSPH-defaults" DamBreak2D_1p6_DFSPH_Akinci.json ;;
      iisph_ex) [[ -n "$sph" ]] && sph_run "SPlisHSPlasH-IISPH-example" DamBreak2D_1p6_IISPH_Akinci_example.json ;;
      iisph) [[ -n "$sph" ]] && sph_run "SPlisHSPlasH-IISPH-defaults" DamBreak2D_1p6_IISPH_Akinci.json ;;
      dsph_verlet) [[ -n "$dsph" ]] && dsph_run "DualSPHysics-Verlet" DamBreak2D_1p6_Verlet_Def.xml ;;
      dsph) [[ -n "$dsph" ]] && dsph_run "DualSPHysics-Symplectic" DamBreak2D_1p6_Def.xml ;;
      *) echo "peers: unknown run $c (dfsph_ex dfsph iisph_ex iisph dsph_verlet dsph)" >&2; exit 2 ;;
    esac || true
  done
done
echo "# load average after: $(cut -d' ' -f1-3 /proc/loadavg)"

/usr/bin/python3 - "$results" <<'PY'
import sys
best = {}  # label -> [fastest wall, fastest CPU, steps of the fastest wall]
for line in open(sys.argv[1]):
    label, wall, cpu, steps = line.split()
    wall, cpu = float(wall), float(cpu)
    b = best.setdefault(label, [wall, cpu, steps])
    if wall < b[0]:
        b[0], b[2] = wall, steps
    b[1] = min(b[1], cpu)
ratio = lambda x, ref: f"{x / ref:.2f}x" if ref else "-"
print()
print("| code | wall s | CPU s | steps | wall / isph's | CPU / isph's |")
print("|---|---|---|---|---|---|")
ref = best.get("isph-mixed", [0, 0])
for label, (wall, cpu, steps) in best.items():
    print(f"| {label} | {wall:.1f} | {cpu:.1f} | {steps} | {ratio(wall, ref[0])} | {ratio(cpu, ref[1])} |")
print()
print("(wall and CPU each the fastest of the passes; the whole process, DualSPHysics' GenCase not")
print(" included. On a shared machine the CPU ratio is the one to read.)")
PY
[[ -s "$work/versions" ]] && { echo; sort -u "$work/versions"; }
if [[ -z "$sph$dsph" ]]; then
  echo
  echo "isph only. For the peers give their builds: bench/peers.sh -s SPLISHSPLASH_DIR -d DUALSPHYSICS_DIR"
  echo "[-i PEER_INPUTS_DIR]. Timings recorded earlier: docs/performance.md, \"Side by side\"."
fi
