#!/usr/bin/env bash
# Two revisions side by side, one after the other in one sitting on this machine: the dam-break
# throughput (`sphfdem bench dambreak`, dp = 0.02 / 0.0125 / 0.0085 m on 1 and 2 threads,
# medians of --repeats runs) and the work-precision of the plane Poiseuille flows (the
# `poiseuille_bingham` case: relative L2 error against wall time at 10, 20 and 40 rows), then,
# where a LAMMPS with its SPH package is found (../shared/bench/lammps/build.sh builds one into
# /tmp/lammps-sph, or set LMP), the peer's dam break right after ours. --g62 adds the first 20 s
# of the G62 flow at 0.6 m (`sphfdem bench g62_window`, about 5 minutes a revision): wall time per
# simulated second and the projection of the whole run.
#
#   usage: scripts/bench_compare.sh [--repeats N] [--quick] [--g62] [--tables-only] OLD [NEW]
#
# OLD and NEW are git revisions; NEW defaults to the working tree as it is (built with
# scripts/build.sh). A revision is built once into /tmp/sphfdem-bench-<sha>/ (Release, the
# project's default flags: no -march=native). Results: reports/benchmarks/compare/ (README.md
# with the tables and the ratios, CSVs, PNG plots with gnuplot). Run it on an otherwise idle
# machine; it takes 30-60 minutes. --tables-only redoes the tables and plots from the results
# already in reports/benchmarks/compare/ (after a figure was re-run by hand, say).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
repeats=3
quick=()
g62=0
tables_only=0
while [ $# -gt 0 ]; do
  case "$1" in
    --repeats) repeats=$2; shift 2 ;;
    --quick) quick=(--quick); shift ;;
    --g62) g62=1; shift ;;
    --tables-only) tables_only=1; shift ;;
    -h|--help) sed -n 2,14p "$0"; exit 0 ;;
    -*) echo "bench_compare.sh: unknown option $1 (allowed: --repeats N, --quick, --g62, --tables-only)" >&2; exit 2 ;;
    *) break ;;
  esac
done
if [ $# -lt 1 ] || [ $# -gt 2 ]; then
  echo "usage: scripts/bench_compare.sh [--repeats N] [--quick] [--g62] [--tables-only] OLD [NEW]" >&2
  exit 2
fi
old_rev=$(git rev-parse --verify --quiet "$1^{commit}") || { echo "bench_compare.sh: '$1' is not a revision of this repository" >&2; exit 2; }
new_rev=
if [ $# -eq 2 ]; then
  new_rev=$(git rev-parse --verify --quiet "$2^{commit}") || { echo "bench_compare.sh: '$2' is not a revision of this repository" >&2; exit 2; }
fi
bash scripts/install-deps.sh >/dev/null  # gnuplot and python3 among them

# A revision's source and binary: exported (git archive, no worktree bookkeeping) and built once.
build_rev() {
  local rev=$1 dir=/tmp/sphfdem-bench-${1:0:12}
  if [ ! -x "$dir/build/bin/sphfdem" ]; then
    rm -rf "$dir" && mkdir -p "$dir/src"
    git archive "$rev" | tar -x -C "$dir/src"
    cmake -S "$dir/src" -B "$dir/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
    cmake --build "$dir/build" -j"$(nproc)" --target sphfdem >/dev/null
  fi
  echo "$dir"
}
new_name=${new_rev:0:12}
if [ "$tables_only" -eq 0 ]; then
old_dir=$(build_rev "$old_rev")
old_bin=$old_dir/build/bin/sphfdem
old_root=$old_dir/src
if [ -n "$new_rev" ]; then
  new_dir=$(build_rev "$new_rev")
  new_bin=$new_dir/build/bin/sphfdem
  new_root=$new_dir/src
else
  bash scripts/build.sh >/dev/null
  new_bin=$root/build/bin/sphfdem
  new_root=$root
  new_name="working tree ($(git rev-parse --short HEAD)$(git diff --quiet HEAD -- solver || echo ', modified'))"
fi
fi

out=$root/reports/benchmarks/compare
export OMP_WAIT_POLICY=PASSIVE
if [ "$tables_only" -eq 0 ]; then
rm -rf "$out" && mkdir -p "$out"
date -u +%FT%TZ > "$out/started"
echo "$new_name" > "$out/new_name"
"$new_bin" --version | sed -n 's/^flags: *//p' > "$out/flags"
# 1. The dam break, old then new.
"$old_bin" bench dambreak --repeats "$repeats" "${quick[@]}" --root "$old_root" --reports "$out/old" >/dev/null
"$new_bin" bench dambreak --repeats "$repeats" "${quick[@]}" --root "$new_root" --reports "$out/new" >/dev/null
# 2. The Poiseuille flows' work-precision, old then new (2 threads).
if [ ${#quick[@]} -eq 0 ]; then
  "$old_bin" verify poiseuille_bingham --threads 2 --root "$old_root" --reports "$out/old/verify" >/dev/null || true
  "$new_bin" verify poiseuille_bingham --threads 2 --root "$new_root" --reports "$out/new/verify" >/dev/null || true
  rm -rf "$out"/old/verify/*/runs "$out"/new/verify/*/runs  # the runs' outputs: megabytes, not figures
fi
# 3. The G62 window, old then new.
if [ "$g62" -eq 1 ]; then
  "$old_bin" bench g62_window "${quick[@]}" --root "$old_root" --reports "$out/old" >/dev/null || true
  "$new_bin" bench g62_window "${quick[@]}" --root "$new_root" --reports "$out/new" >/dev/null || true
fi
# 4. The peer, right after ours.
lmp=${LMP:-${LMP_DIR:-/tmp/lammps-sph}/lmp}
peer=$root/../shared/bench/lammps/run.sh
if [ -x "$lmp" ] && [ -f "$peer" ]; then
  if [ ${#quick[@]} -eq 0 ]; then LMP=$lmp bash "$peer" > "$out/lammps.txt" 2>&1 || true
  else LMP=$lmp bash "$peer" 0.02:200 > "$out/lammps.txt" 2>&1 || true; fi
fi
date -u +%FT%TZ > "$out/finished"
fi
started=$(cat "$out/started")
finished=$(cat "$out/finished")
new_name=$(cat "$out/new_name")

# The tables: one CSV per figure, and README.md.
python3 - "$out" "$old_rev" "$new_name" "$started" "$finished" "$(nproc)" "$(cat "$out/flags")" <<'EOF'
import csv, os, re, sys
out, old_rev, new_name, started, finished, cores, flags = sys.argv[1:8]
def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))
od, nd = rows(f"{out}/old/benchmarks/dambreak/throughput.csv"), rows(f"{out}/new/benchmarks/dambreak/throughput.csv")
peer = {}
if os.path.exists(f"{out}/lammps.txt"):
    for line in open(f"{out}/lammps.txt"):
        m = re.match(r"dp=(\S+) ranks=(\d) fluid=(\d+) .*fluid_particle_steps_per_s=(\d+)", line)
        if m: peer[(round(float(m[1]), 5), int(m[2]))] = float(m[4])
with open(f"{out}/dambreak.csv", "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["dp [m]", "fluid_particles", "old_1", "new_1", "old_2", "new_2", "lammps_1", "lammps_2"])
    for o, n in zip(od, nd):
        dp = round(float(n["dp [m]"]), 5)
        w.writerow([dp, n["fluid_particles"], o["rate_1_thread"], n["rate_1_thread"], o["rate_2_threads"], n["rate_2_threads"],
                    peer.get((dp, 1), ""), peer.get((dp, 2), "")])
lines = [f"# Side by side: {old_rev[:12]} (old) against {new_name} (new)", "",
         f"Measured one after the other on this machine, {started} to {finished}; {cores} cores; build flags `{flags}`",
         "(no -march=native); `scripts/bench_compare.sh`. Fluid particle-steps per second, medians of the runs;",
         "LAMMPS (its SPH package, lighter physics: see ../shared/bench/lammps/README.md) right after ours.", "",
         "| dp [m] | fluid | old 1 thread | new 1 thread | new/old | old 2 threads | new 2 threads | new/old | new 2/1 | new/LAMMPS 1 | new/LAMMPS 2 |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
for o, n in zip(od, nd):
    dp = round(float(n["dp [m]"]), 5)
    o1, n1, o2, n2 = (float(o["rate_1_thread"]), float(n["rate_1_thread"]), float(o["rate_2_threads"]), float(n["rate_2_threads"]))
    l1, l2 = peer.get((dp, 1)), peer.get((dp, 2))
    lines.append(f"| {dp} | {n['fluid_particles']} | {o1/1e6:.3f} M | {n1/1e6:.3f} M | {n1/o1:.2f} | {o2/1e6:.3f} M | {n2/1e6:.3f} M | {n2/o2:.2f} | {n2/n1:.2f} | "
                 + (f"{n1/l1:.2f}" if l1 else "-") + " | " + (f"{n2/l2:.2f}" if l2 else "-") + " |")
wp_old, wp_new = f"{out}/old/verify/poiseuille_bingham/work_precision.csv", f"{out}/new/verify/poiseuille_bingham/work_precision.csv"
if os.path.exists(wp_old) and os.path.exists(wp_new):
    wo, wn = rows(wp_old), rows(wp_new)
    with open(f"{out}/work_precision.csv", "w", newline="") as f:
        w = csv.writer(f)
        keys = list(wo[0].keys())
        w.writerow(["rows"] + [f"old {k}" for k in keys] + [f"new {k}" for k in keys])
        for r, a, b in zip((10, 20, 40), wo, wn):
            w.writerow([r] + [a[k] for k in keys] + [b[k] for k in keys])
    lines += ["", "Work-precision of the plane Poiseuille flows (`poiseuille_bingham`, 2 threads): relative L2 error of the",
              "steady profile and wall time per resolution.", "",
              "| flow | rows | old wall [s] | new wall [s] | new/old time | old error | new error |", "|---|---|---|---|---|---|---|"]
    for flow, label in (("newtonian", "Newtonian"), ("bingham", "Bingham (paper)"), ("plug", "Bingham plug, implicit")):
        for r, a, b in zip((10, 20, 40), wo, wn):
            ta, tb = float(a[f"{flow}_wall [s]"]), float(b[f"{flow}_wall [s]"])
            lines.append(f"| {label} | {r} | {ta:.2f} | {tb:.2f} | {tb/ta:.2f} | {float(a[f'{flow}_error']):.3e} | {float(b[f'{flow}_error']):.3e} |")
import json
g_old, g_new = f"{out}/old/benchmarks/g62_window/result.json", f"{out}/new/benchmarks/g62_window/result.json"
if os.path.exists(g_old) and os.path.exists(g_new):
    a, b = json.load(open(g_old)), json.load(open(g_new))
    lines += ["", f"The G62 flow at dp = 0.6 m, its first {b['window_s']:g} s ({b['threads']} threads; `sphfdem bench g62_window`):", "",
              "| | old | new | new/old |", "|---|---|---|---|"]
    for key, label, fmt in (("wall_per_simulated_second", "wall s per simulated s", "{:.2f}"),
                            ("cost_per_particle_step_s", "s per particle-step", "{:.3e}"),
                            ("projected_wall_h", "whole run projected [h]", "{:.1f}")):
        lines.append(f"| {label} | " + fmt.format(a[key]) + " | " + fmt.format(b[key]) + f" | {b[key]/a[key]:.2f} |")
open(f"{out}/README.md", "w").write("\n".join(lines) + "\n")
EOF

# The plots.
cd "$out"
gnuplot <<'EOF'
set terminal pngcairo size 900,600
set datafile separator ","
set output "dambreak.png"
set title "dam break: fluid particle-steps per second, old against new (and LAMMPS)"
set xlabel "fluid particles"; set ylabel "particle-steps / s"; set logscale x; set key left top; set grid
plot "dambreak.csv" using 2:3 skip 1 with linespoints pt 6 title "old, 1 thread", \
     "" using 2:4 skip 1 with linespoints pt 7 title "new, 1 thread", \
     "" using 2:5 skip 1 with linespoints pt 4 title "old, 2 threads", \
     "" using 2:6 skip 1 with linespoints pt 5 title "new, 2 threads", \
     "" using 2:($7 > 0 ? $7 : 1/0) skip 1 with linespoints dt 2 pt 1 title "LAMMPS, 1 rank", \
     "" using 2:($8 > 0 ? $8 : 1/0) skip 1 with linespoints dt 2 pt 2 title "LAMMPS, 2 ranks"
EOF
if [ -f work_precision.csv ]; then
  gnuplot <<'EOF'
set terminal pngcairo size 900,600
set datafile separator ","
set output "work_precision.png"
set title "Poiseuille flows: relative L2 error against wall time (10, 20, 40 rows), old against new"
set xlabel "wall time [s]"; set ylabel "relative L2 error"; set logscale xy; set key right top; set grid
plot "work_precision.csv" using 2:3 skip 1 with linespoints pt 6 title "Newtonian, old", \
     "" using 8:9 skip 1 with linespoints pt 7 title "Newtonian, new", \
     "" using 4:5 skip 1 with linespoints pt 4 title "Bingham, old", \
     "" using 10:11 skip 1 with linespoints pt 5 title "Bingham, new", \
     "" using 6:7 skip 1 with linespoints pt 8 title "plug (implicit), old", \
     "" using 12:13 skip 1 with linespoints pt 9 title "plug (implicit), new"
EOF
fi
cat README.md
