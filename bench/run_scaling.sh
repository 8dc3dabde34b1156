#!/usr/bin/env bash
# Whole-run scaling of isph: the Lee (2011) dam break scaled to ~1e4, 1e5, 1e6 fluid particles
# (the column is 0.4 m x 0.8 m, so dx = sqrt(0.32 / N)), a fixed number of steps, no
# snapshots. For each size and thread count it prints the wall-clock, particle-steps per
# second, the time per particle-step, the peak memory (/usr/bin/time -v "Maximum resident set
# size") and kB per particle, the split over the stages of the step (run.json
# "stage_seconds"), the PPE iterations and the thread speed-up.
#
# Usage: bench/run_scaling.sh [-b BUILD_DIR] [-o OUT_DIR] [-n "1e4 1e5 1e6"] [-k STEPS]
#                             [-t "1 2"] [-r REPEATS] [-m] [-- extra isph run arguments]
#   e.g. bench/run_scaling.sh -n "1e4 1e5" -k 50 -- --set ppe.solver=hypre
# Environment: none needed; OMP_NUM_THREADS is set per run from -t.
# A size may carry its own step count as N:K, e.g. -n "1e4:200 1e5:50 1e6:10".
# -m: as many hypre solver ranks as threads (--set ppe.solver_ranks=T), so that T threads
# means T cores for the whole step (Debian's hypre has no OpenMP).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="${ISPH_ROOT:-$(dirname "$here")}"  # the source tree (cases/), default: this script's
build="$root/build"
out="${TMPDIR:-/tmp}/isph_scaling"
sizes="1e4 1e5 1e6"
steps=20
threads="1 2"
repeats=1
match_ranks=0
while getopts "b:o:n:k:t:r:mh" opt; do
  case "$opt" in
    b) build="$OPTARG" ;;
    o) out="$OPTARG" ;;
    n) sizes="$OPTARG" ;;
    k) steps="$OPTARG" ;;
    t) threads="$OPTARG" ;;
    r) repeats="$OPTARG" ;;
    m) match_ranks=1 ;;
    h) sed -n '2,18p' "$0"; exit 0 ;;
    *) exit 2 ;;
  esac
done
shift $((OPTIND - 1))
[[ "${1:-}" == "--" ]] && shift
extra=("$@")

isph="$build/isph"
case_file="$root/cases/dambreak_lee2011.toml"
[[ -x "$isph" ]] || { echo "run_scaling: $isph not found (build first)" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "run_scaling: /usr/bin/time not found (apt-get install time)" >&2; exit 2; }
mkdir -p "$out"

echo "# machine: $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(getconf _NPROCESSORS_ONLN) cores"
echo "# isph: $("$isph" --version 2>&1), case: $case_file, solver ranks = threads: $([[ $match_ranks == 1 ]] && echo yes || echo no), extra: ${extra[*]:-none}"

results="$out/results.jsonl"
: > "$results"
for spec in $sizes; do
  n="${spec%%:*}"
  k="$steps"
  [[ "$spec" == *:* ]] && k="${spec##*:}"
  dx="$(/usr/bin/python3 -c "import math; print(f'{math.sqrt(0.32 / float(\"$n\")):.6g}')")"
  for t in $threads; do
    for ((rep = 1; rep <= repeats; ++rep)); do
      dir="$out/N${n}_t${t}_r${rep}"
      rm -rf "$dir"
      ranks=()
      [[ "$match_ranks" == 1 ]] && ranks=(--set ppe.solver_ranks="$t")
      set +e
      OMP_NUM_THREADS="$t" /usr/bin/time -v -o "$dir.time" \
        "$isph" run "$case_file" --out "$dir" --no-snapshots \
        --set particles.spacing="$dx" --set time.max_steps="$k" "${ranks[@]}" "${extra[@]}" \
        2> "$dir.log"
      rc=$?
      set -e
      /usr/bin/python3 - "$dir" "$n" "$t" "$rep" "$rc" >> "$results" <<'EOF'
import csv, json, re, sys
d, n, t, rep, rc = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
rss_kb, cpu_s, elapsed_s = 0, 0.0, 0.0
for line in open(d + ".time"):
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", line)
    if m: rss_kb = int(m.group(1))
    m = re.search(r"(User|System) time \(seconds\): ([0-9.]+)", line)
    if m: cpu_s += float(m.group(2))
    m = re.search(r"Elapsed \(wall clock\) time.*: (?:(\d+):)?(\d+):([0-9.]+)", line)
    if m: elapsed_s = 3600 * float(m.group(1) or 0) + 60 * float(m.group(2)) + float(m.group(3))
try:
    run = json.load(open(d + "/run.json"))
except OSError:
    print(json.dumps({"size": n, "threads": t, "repeat": rep, "rc": rc, "error": open(d + ".log").read()[-400:]}))
    sys.exit(0)
rows = list(csv.DictReader(open(d + "/diagnostics.csv")))
iters = [int(r["ppe_iterations"]) for r in rows]
unknowns = [int(r["ppe_unknowns"]) for r in rows]
setup = sum(float(r.get("ppe_setup_s", 0) or 0) for r in rows)
solve = sum(float(r.get("ppe_solve_s", 0) or 0) for r in rows)
p = run["particles"]
print(json.dumps({
    "size": n, "threads": t, "repeat": rep, "rc": rc, "status": run["status"],
    "fluid": p["fluid"], "total": p["fluid"] + p["wall"] + p["dummy"], "steps": run["steps"],
    "wall_s": run["wall_clock_seconds"], "stages": run["stage_seconds"],
    "solver": run["linear_solver"], "rss_kb": rss_kb, "cpu_s": cpu_s, "elapsed_s": elapsed_s,
    "iters_mean": sum(iters) / max(1, len(iters)), "iters_max": max(iters, default=0),
    "unknowns_mean": sum(unknowns) / max(1, len(unknowns)),
    "ppe_setup_s": setup, "ppe_solve_s": solve,
    "escaped": int(rows[-1]["escaped"]) if rows else 0,
    "max_speed": max((float(r["max_speed"]) for r in rows), default=0.0)}))
EOF
      tail -1 "$results" | /usr/bin/python3 -c '
import json, sys
r = json.loads(sys.stdin.read())
head = "#   N=%s threads=%s repeat=%s: " % (r["size"], r["threads"], r["repeat"])
if "stages" in r:
    s = sum(v for k, v in r["stages"].items() if k != "output")
    print(head + "%s, %.1f s stepping, peak RSS %.0f MB" % (r["status"], s, r["rss_kb"] / 1024))
else:
    print(head + "FAILED " + r.get("error", ""))' >&2
    done
  done
done

/usr/bin/python3 - "$results" <<'EOF'
import json, sys
runs = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
ok = [r for r in runs if "stages" in r]
for r in runs:
    if "stages" not in r or r["status"] != "completed":
        print(f"# N={r['size']} threads={r['threads']}: run failed (rc {r['rc']}): {r.get('error', r.get('status'))}")
    elif r.get("escaped", 0) > 0:  # a flow that blew up costs what a healthy step does not
        print(f"# N={r['size']} threads={r['threads']}: WARNING {r['escaped']} particles escaped, largest "
              f"speed {r['max_speed']:.3g} m/s: not the cost of a healthy step")
stage_names = ["neighbours", "density_and_free_surface", "assembly", "solve", "predict_and_correct", "diagnostics"]
def step_seconds(r):
    return sum(r["stages"][s] for s in stage_names)
# The best of the repeats (least disturbed by other jobs on the machine).
best = {}
for r in ok:
    key = (r["size"], r["threads"])
    if key not in best or step_seconds(r) < step_seconds(best[key]):
        best[key] = r
print()
print("Cost per particle-step (wall s: the whole process; us/particle-step: step time / (fluid x steps);")
print("kB/particle: peak RSS / all particles, fluid, wall and dummy):")
print()
print("| fluid particles | all particles | threads | steps | wall s | step s | us / particle-step | peak RSS MB | kB / particle | core share |")
print("|---|---|---|---|---|---|---|---|---|---|")
for (n, t), r in sorted(best.items(), key=lambda kv: (float(kv[0][0]), kv[0][1])):
    s = step_seconds(r)
    print(f"| {r['fluid']} | {r['total']} | {t} | {r['steps']} | {r['elapsed_s']:.1f} | {s:.2f} | "
          f"{1e6 * s / (r['fluid'] * r['steps']):.2f} | {r['rss_kb'] / 1024:.0f} | {r['rss_kb'] / r['total']:.2f} | "
          f"{r['cpu_s'] / max(1e-9, r['elapsed_s']) / t:.2f} |")
print()
print("| N (fluid) | particles | threads | steps | step s | particle-steps/s | us/particle-step | PPE unknowns | PPE iters (mean/max) | peak RSS MB | B/particle | core share | solver |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for (n, t), r in sorted(best.items(), key=lambda kv: (float(kv[0][0]), kv[0][1])):
    s = step_seconds(r)
    ps = r["fluid"] * r["steps"] / s if s > 0 else 0
    print(f"| {r['fluid']} | {r['total']} | {t} | {r['steps']} | {s:.2f} | {ps:.3g} | {1e6 / ps if ps else 0:.2f} | "
          f"{r['unknowns_mean']:.0f} | {r['iters_mean']:.1f} / {r['iters_max']} | {r['rss_kb'] / 1024:.0f} | "
          f"{r['rss_kb'] * 1024 / r['total']:.0f} | {r['cpu_s'] / max(1e-9, r['elapsed_s']) / t:.2f} | {r['solver']} |")
print()
print("(core share: process CPU time / (wall time x threads); well below 1 means other jobs took the cores.)")
print()
print("Stage split (% of step time; PPE solve = setup + iterations):")
print()
print("| N (fluid) | threads | " + " | ".join(stage_names) + " | PPE setup s | PPE iterate s |")
print("|---|---|" + "---|" * (len(stage_names) + 2))
for (n, t), r in sorted(best.items(), key=lambda kv: (float(kv[0][0]), kv[0][1])):
    s = step_seconds(r)
    print(f"| {r['fluid']} | {t} | " + " | ".join(f"{100 * r['stages'][k] / s:.1f}" for k in stage_names)
          + f" | {r['ppe_setup_s']:.2f} | {r['ppe_solve_s']:.2f} |")
sizes = sorted({n for n, _ in best}, key=float)
threads = sorted({t for _, t in best})
if len(threads) > 1:
    print()
    print("Thread speed-up (step time at 1 thread / at T threads; per stage):")
    print()
    print("| N (fluid) | T | total | " + " | ".join(stage_names) + " |")
    print("|---|---|---|" + "---|" * len(stage_names))
    for n in sizes:
        if (n, threads[0]) not in best: continue
        r1 = best[(n, threads[0])]
        for t in threads[1:]:
            if (n, t) not in best: continue
            rt = best[(n, t)]
            cells = [f"{r1['stages'][k] / rt['stages'][k]:.2f}" if rt['stages'][k] > 0 else "-" for k in stage_names]
            print(f"| {r1['fluid']} | {t} | {step_seconds(r1) / step_seconds(rt):.2f} | " + " | ".join(cells) + " |")
t1 = [best[(n, threads[0])] for n in sizes if (n, threads[0]) in best]
if len(t1) > 1:
    def cost(r): return step_seconds(r) / (r["fluid"] * r["steps"])
    print()
    print(f"Cost per particle-step relative to N = {t1[0]['fluid']} ({threads[0]} thread(s)): "
          + ", ".join(f"N = {r['fluid']}: {cost(r) / cost(t1[0]):.2f}x" for r in t1))
EOF
echo
echo "# raw results: $results"
