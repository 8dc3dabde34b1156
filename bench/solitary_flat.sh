#!/usr/bin/env bash
# The solitary-wave table of docs/verification.md: cases/verification/solitary_flat.toml
# (H/d = 0.2, d = 0.4 m) run from the fully nonlinear and the first-order start at each
# spacing, and the crest height / H at each gauge and the speed / c (c of the fully nonlinear
# solution) from bench/solitary_flat.py.
#   bench/solitary_flat.sh [SPACING ...]       (default 0.025 0.0125)
# SCALE=0.25 runs the case scaled by Froude similarity (lengths x SCALE, times and the step
# cap x sqrt(SCALE), spacings x SCALE: the same d/dx and the same flow, viscosity aside).
# Runs go to $OUT (default results/solitary_flat); THEORIES="fully_nonlinear first_order" by
# default; SETS="key=value ..." adds overrides to every run (and TAG=name to the run folders'
# names).
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${OUT:-$repo/results/solitary_flat}
s=${SCALE:-1}
spacings=("$@")
((${#spacings[@]})) || spacings=(0.025 0.0125)
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}
mkdir -p "$out"
L() { /usr/bin/python3 -c "print(repr($1 * $s))"; }
c_unit=$("$repo/build/bench/solitary_celerity" 0.2)
c=$(/usr/bin/python3 -c "print($c_unit * (9.81 * 0.4 * $s) ** 0.5)")
scale_args=()
if [[ $s != 1 ]]; then
  scale_args=(--set "initial.solitary_wave.height=$(L 0.08)" --set "initial.solitary_wave.depth=$(L 0.4)"
    --set "initial.solitary_wave.crest_x=$(L 3.0)" --set "fluid_block.0.max=[$(L 22.0), $(L 0.4)]"
    --set "wall.0.points=[[0.0, $(L 1.2)], [0.0, 0.0], [$(L 22.0), 0.0], [$(L 22.0), $(L 1.2)]]"
    --set "time.end=$(/usr/bin/python3 -c "print(4.8 * $s ** 0.5)")"
    --set "time.dt_max=$(/usr/bin/python3 -c "print(2e-3 * $s ** 0.5)")")
  for i in 0 1 2 3 4; do scale_args+=(--set "wave_gauge.$i.x=$(L $((4 + 2 * i)).0)"); done
fi
for kv in ${SETS:-}; do scale_args+=(--set "$kv"); done
for dx in "${spacings[@]}"; do
  for theory in ${THEORIES:-fully_nonlinear first_order}; do
    run=$out/s${s}_dx${dx}_$theory${TAG:+_$TAG}
    "$repo/build/isph" run "$repo/cases/verification/solitary_flat.toml" --out "$run" --overwrite \
      --set "particles.spacing=$(L "$dx")" --set "initial.solitary_wave.theory=$theory" \
      "${scale_args[@]}" >"$run.log" 2>&1 || echo "$run: exit $?"
    /usr/bin/python3 "$repo/bench/solitary_flat.py" "$run" "$(L 0.08)" "$c" --x-scale "$s" |
      tee "$run.md"
  done
done
