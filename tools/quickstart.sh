#!/usr/bin/env bash
# Quick start: builds isph if needed, runs the Lee et al. (2011) dam break of Gui, Dong & Shao
# (2014) with each PPE source term (density, divergence, mixed), then plots them together.
#
#   tools/quickstart.sh [--out DIR] [--set key=value ...]
#
# Results go to DIR/<source_term>/ (default DIR: results/lee), plots to DIR/plots/. Every
# --set is passed to all three runs, e.g. `--set particles.spacing=0.02 --set time.end=0.5`
# for a coarse run of under half a minute. Exit code: 0 when all three runs completed, 3 when a
# run failed (the others, and the failed one up to its last good state, are still plotted),
# 2 for bad input, 1 for anything else.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
case_file="$repo/cases/dambreak_lee2011.toml"
column_width=0.4  # m, the initial water column of the case (for the Martin & Moyce plot)
terms=(density divergence mixed)

usage() {
  sed -n '2,12s/^# \{0,1\}//p' "${BASH_SOURCE[0]}"
}

out="results/lee"
sets=()
while (($# > 0)); do
  case "$1" in
    --out) [[ $# -ge 2 ]] || { usage >&2; exit 2; }; out=$2; shift 2 ;;
    --out=*) out=${1#--out=}; shift ;;
    --set) [[ $# -ge 2 ]] || { usage >&2; exit 2; }; sets+=(--set "$2"); shift 2 ;;
    --set=*) sets+=(--set "${1#--set=}"); shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "quickstart: unknown argument '$1'" >&2; usage >&2; exit 2 ;;
  esac
done

"$repo/tools/build.sh" >/dev/null
isph="$repo/build/isph"

# Check the case once with the overrides, so a typo in --set is reported once, not three times.
if ! "$isph" check "$case_file" "${sets[@]}" >/dev/null; then
  exit 2
fi

mkdir -p "$out"
out=$(cd "$out" && pwd)

# Two processes at a time, one thread each: the machines this targets have 2 cores, and for
# a case this small (a few thousand particles) separate processes scale almost perfectly,
# while OpenMP threads inside one run gain much less (short loops, serial solver parts).
max_jobs=2
if (($(getconf _NPROCESSORS_ONLN) < max_jobs)); then max_jobs=$(getconf _NPROCESSORS_ONLN); fi
export OMP_NUM_THREADS=1

declare -A term_of=() started=() code=()
start_run() {
  local term=$1
  mkdir -p "$out/$term"
  echo "quickstart: running $term -> $out/$term (log: $out/$term/isph.log)"
  "$isph" run "$case_file" --out "$out/$term" --overwrite --set "ppe.source_term=$term" "${sets[@]}" \
    >"$out/$term/isph.log" 2>&1 &
  term_of[$!]=$term
  started[$term]=$SECONDS
}
# Stop our own runs, and only those, on Ctrl-C.
trap 'for pid in "${!term_of[@]}"; do kill "$pid" 2>/dev/null || true; done; exit 130' INT TERM

t0=$SECONDS
pending=("${terms[@]}")
running=0
while ((${#pending[@]} > 0 || running > 0)); do
  while ((${#pending[@]} > 0 && running < max_jobs)); do
    start_run "${pending[0]}"
    pending=("${pending[@]:1}")
    running=$((running + 1))
  done
  pid=""
  rc=0
  wait -n -p pid || rc=$?
  [[ -n "$pid" ]] || break  # no child left (cannot happen while running > 0)
  term=${term_of[$pid]}
  unset "term_of[$pid]"
  running=$((running - 1))
  code[$term]=$rc
  echo "quickstart: $term finished with exit code $rc after $((SECONDS - started[$term])) s"
done
trap - INT TERM
echo "quickstart: all runs done in $((SECONDS - t0)) s"

# Plot every run that wrote diagnostics, including a failed one up to its last good state.
plottable=()
failed=()
for term in "${terms[@]}"; do
  if [[ ${code[$term]} -ne 0 ]]; then
    failed+=("$term")
    reason=$(grep -m1 -E 'simulation failed|bad input|error' "$out/$term/isph.log" || true)
    echo "quickstart: $term FAILED (exit code ${code[$term]}): ${reason:-see $out/$term/isph.log}" >&2
  fi
  if [[ -s "$out/$term/diagnostics.csv" ]]; then
    plottable+=("$out/$term")
  fi
done
if ((${#plottable[@]} > 0)); then
  /usr/bin/python3 "$repo/tools/plot_run.py" "${plottable[@]}" --out "$out/plots" \
    --column-width "$column_width" || echo "quickstart: plotting failed" >&2
fi

if ((${#failed[@]} > 0)); then
  echo "quickstart: failed runs: ${failed[*]} (each kept up to its last good state);" \
    "results in $out/<source_term>/, plots in $out/plots/" >&2
  for term in "${failed[@]}"; do
    if [[ ${code[$term]} -ne 3 ]]; then exit "${code[$term]}"; fi
  done
  exit 3
fi
echo "quickstart: results in $out/<source_term>/, plots in $out/plots/"
