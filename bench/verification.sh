#!/usr/bin/env bash
# The convergence tables of docs/verification.md: each verification case at three spacings,
# per source term, with its error against the exact solution (bench/verification_rates) and
# a log-log plot (tools/plot_verification.py). One table per argument, all by default:
#   bench/verification.sh [taylor_green] [poiseuille] [couette] [hydrostatic] [elliptic_drop]
#                         [solitary_flat]   (not in the default set: bench/solitary_flat.sh)
# Tables and CSVs go to $OUT (default results/verification), figures to docs/results/verification.
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${OUT:-$repo/results/verification}
figs=$repo/docs/results/verification
mkdir -p "$out" "$figs"
rates=$repo/build/bench/verification_rates
tables=("$@")
((${#tables[@]})) || tables=(taylor_green poiseuille couette hydrostatic elliptic_drop)
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}
for t in "${tables[@]}"; do
  case $t in
    taylor_green)
      "$rates" taylor_green "$repo/cases/verification/taylor_green.toml" \
        --spacings 0.04,0.02,0.01 --times "${TG_TIMES:-0.05,0.1,0.2,0.5,1.0}" --csv "$out/taylor_green.csv" |
        tee "$out/taylor_green.md"
      for t in 0.05 1.0; do
        /usr/bin/python3 "$repo/tools/plot_verification.py" "$out/taylor_green.csv" --time $t \
          --out "$figs/taylor_green_t$t.png" --title "Taylor-Green, Re = 100: velocity L2 at t = $t s"
      done
      ;;
    poiseuille)
      "$rates" poiseuille "$repo/cases/verification/poiseuille.toml" --sources mixed,density,divergence \
        --spacings 4e-5,2e-5,1e-5 --times 0.0225,0.1125,0.225 --csv "$out/poiseuille.csv" |
        tee "$out/poiseuille.md"
      /usr/bin/python3 "$repo/tools/plot_verification.py" "$out/poiseuille.csv" --time 0.1125 \
        --out "$figs/poiseuille.png" --title "Poiseuille start-up: RMS error / u_max at t = 0.1125 s"
      ;;
    couette)
      "$rates" couette "$repo/cases/verification/couette.toml" --sources mixed \
        --spacings 4e-5,2e-5,1e-5 --times 0.0225,0.1125,0.225 --csv "$out/couette.csv" |
        tee "$out/couette.md"
      /usr/bin/python3 "$repo/tools/plot_verification.py" "$out/couette.csv" --time 0.1125 \
        --out "$figs/couette.png" --title "Couette start-up: RMS error / U at t = 0.1125 s"
      ;;
    hydrostatic)
      "$rates" hydrostatic "$repo/cases/hydrostatic.toml" --spacings 0.02,0.01,0.005 \
        --times 1.0 --csv "$out/hydrostatic.csv" | tee "$out/hydrostatic.md"
      /usr/bin/python3 "$repo/tools/plot_verification.py" "$out/hydrostatic.csv" \
        --out "$figs/hydrostatic.png" --title "Still water: p L2 error against rho g (H - y), t = 1 s"
      ;;
    elliptic_drop)
      drop=$repo/cases/verification/elliptic_drop.toml
      times=0.002,0.004,0.006,0.008
      "$rates" elliptic_drop "$drop" --sources mixed --spacings 0.04,0.02,0.01 --times $times \
        --csv "$out/elliptic_drop_mixed.csv" | tee "$out/elliptic_drop_mixed.md"
      "$rates" elliptic_drop "$drop" --sources density,divergence --spacings 0.04,0.02 --times $times \
        --csv "$out/elliptic_drop.csv" | tee "$out/elliptic_drop.md"
      # The usual kernel width, h = 1.3 dx: the drop's interior is marked free surface at the end.
      "$rates" elliptic_drop "$drop" --spacings 0.04,0.02 --times $times \
        --set particles.h_over_spacing=1.3 --csv "$out/elliptic_drop_h1.3.csv" |
        tee "$out/elliptic_drop_h1.3.md"
      /usr/bin/python3 "$repo/tools/plot_verification.py" "$out/elliptic_drop.csv" \
        "$out/elliptic_drop_mixed.csv" --time 0.008 --out "$figs/elliptic_drop.png" \
        --title "Elliptic drop, h = 2 dx: semi-axis b error at t = 0.008 s"
      ;;
    solitary_flat)
      OUT=$out/solitary_flat "$repo/bench/solitary_flat.sh" | tee "$out/solitary_flat.md"
      ;;
    *) echo "unknown table $t" >&2; exit 2 ;;
  esac
done
