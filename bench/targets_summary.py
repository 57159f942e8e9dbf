#!/usr/bin/env python3
"""The table of bench/targets.sh: reads what each script wrote under OUT and writes OUT/targets.csv,
OUT/targets.md, OUT/scaling.png and OUT/stress_vs_liggghts.png (each plot beside its gnuplot
script). A measurement that was not run (--quick) is listed as such, never guessed.

    python3 bench/targets_summary.py OUT
"""
import csv
import json
import os
import re
import shutil
import subprocess
import sys

out = sys.argv[1]


def load(name):
    path = os.path.join(out, name)
    return json.load(open(path)) if os.path.exists(path) else None


def text(name):
    path = os.path.join(out, name)
    return open(path).read() if os.path.exists(path) else None


rows = []  # target, threshold, measured, met ("yes", "no", "not run"), command


def add(target, threshold, command, source, measure):
    """One row: measure(source) gives (what was measured, whether the target was met); a source
    that is missing (None: the script did not run it) gives a row that says so."""
    measured, met = ("-", None) if source is None else measure(source)
    rows.append({"target": target, "threshold": threshold, "measured": measured,
                 "met": "not run" if met is None else ("yes" if met else "no"), "command": command})


def mega(x):
    return f"{x / 1e6:.2f} M"


# 1-2. Against LIGGGHTS, and the rate a core.
def against_liggghts(c):
    diff = c.get("max_rel_diff_after_10pct")
    stress = "" if diff is None else f"; platen stress within {100 * diff:.2f} % after the first 10 % of the steps"
    return (f"{c['ratio']:.2f} ({mega(c['pebbledem_particle_steps_per_s'])} against "
            f"{mega(c['liggghts_particle_steps_per_s'])}{stress})", c["ratio"] >= 3)


def rate_a_core(c):
    return (f"{mega(c['pebbledem_particle_steps_per_s'])} (runs {', '.join(mega(x) for x in c['pebbledem_runs'])})",
            c["pebbledem_particle_steps_per_s"] >= 20e6)


vs = {n: load(f"vs_liggghts_{n}/comparison.json") for n in (8000, 512000)}
for n, c in vs.items():
    command = ("bench/vs_liggghts.sh --build BUILD --steps 3000 --repeats 3" if n == 8000 else
               "bench/vs_liggghts.sh --build BUILD --tile 1,64 --steps 300 --repeats 3 --trace-every 30")
    label = "the paper's bed A.1, 8,000 pebbles" if n == 8000 else "bed A.1 tiled to 512,000 pebbles"
    add(f"3x LIGGGHTS's particle-steps/s on 1 thread, {label}", ">= 3", command, c, against_liggghts)
    add(f"20 M particle-steps/s a core, {label}", ">= 20 M", command, c, rate_a_core)


# 3. Two cores.
def two_cores(t):
    w = t["ways"]
    ranks = w["ranks"]
    return (f"{ranks['speedup_of_medians']:.3f} (ratio of medians; median of rounds {ranks['speedup_median_of_rounds']:.3f}); "
            f"2 OpenMP threads {w['openmp']['speedup_of_medians']:.3f}; two independent jobs {w['pair']['speedup_of_medians']:.3f} "
            f"(the machine's ceiling); core-to-core round trip {t['round_trip_start']} / {t['round_trip_end']}; "
            f"final states bitwise identical: {'yes' if t['bitwise_identical'] else 'NO'}",
            ranks["speedup_of_medians"] >= 1.8 and t["bitwise_identical"])


add("speed-up on 2 cores (2 thread ranks against 1 thread, 8,000 pebbles)", ">= 1.8",
    "JSON=FILE bench/two_cores.sh BUILD 5 1,1 3000", load("two_cores.json"), two_cores)


# 4. Flat cost: the tiled strip's rate over the 8,000 bed's, alternating rounds of one build.
def flat_cost(f):
    r = f["threads"]["1"]
    return (f"{r['ratio_of_medians']:.3f} ({mega(r['b_median'])} against {mega(r['a_median'])}; {f['rounds']} rounds "
            f"{min(r['ratio_by_round']):.2f}-{max(r['ratio_by_round']):.2f}; each bed's final state the same in every round: "
            f"{'yes' if r['a_checksums_agree'] and r['b_checksums_agree'] else 'NO'})", r["ratio_of_medians"] >= 0.95)


flat = {n: load(f"flat_{n}.json") for n in (64000, 512000)}
strip = {64000: ("1,8", 256), 512000: ("1,64", 128)}
for n, f in flat.items():
    rounds = f["rounds"] if f else "ROUNDS"
    add(f"cost a particle-step flat with size: {n:,} pebbles against 8,000 (rate ratio)", ">= 0.95",
        f'WARMUP=20 A_EXTRA="--steps 2000" B_EXTRA="--tile {strip[n][0]} --steps {strip[n][1]}" bench/compare_builds.sh BUILD BUILD '
        f'{rounds} -- examples/paper/A1.toml --threads 1', f, flat_cost)


# 5. Memory: the engine (pebbledem bench on the strips), whole runs.
def engine_memory(f):
    b = f["b"]
    return (f"{b['peak_rss_bytes_per_pebble']:.0f} B (the process's peak; engine arrays {b['engine_bytes_per_pebble']:.0f} B)",
            b["peak_rss_bytes_per_pebble"] <= 1024)


def run_memory(s):
    return (f"{s['peak_rss_bytes_per_pebble']:.0f} B ({s['peak_rss_bytes'] / 2**20:.1f} MB, the process's VmHWM, its code "
            f"included; {s['wall_time_s']:.0f} s)", s["peak_rss_bytes_per_pebble"] <= 1024)


for n, f in flat.items():
    add(f"peak memory a pebble, the engine, {n:,} pebbles", "<= 1 KiB (1,024 B)",
        f"pebbledem bench examples/paper/A1.toml --tile {strip[n][0]} --threads 1 (the runs above)", f, engine_memory)
for tiles in (1, 5):
    add(f"peak memory a pebble, a whole run to 6 MPa and back, {8000 * tiles:,} pebbles", "<= 1 KiB (1,024 B)",
        f"source bench/tile_bed.sh; tile_bed BUILD {tiles} 6 DIR; pebbledem run DIR/bed.toml --packing DIR/packing.csv "
        f"--threads 1 --quiet", load(f"run_{tiles}/out/summary.json"), run_memory)


# 6. The study and its quasi-static check.
def study_time(wall):
    seconds = float(wall)
    return f"{seconds:.0f} s ({int(seconds // 60)} min {seconds % 60:.0f} s)", seconds <= 600


def quasi_static(log):
    m = re.search(r"largest stress difference at equal strain: ([0-9.]+) %", log)
    return (f"{float(m.group(1)):.2f} %", float(m.group(1)) < 2) if m else ("no result in quasi_static.txt", False)


add("the paper's study (7 beds of 8,000 pebbles to 6 MPa and back) on 2 cores", "<= 600 s",
    "pebbledem study examples/paper/study.toml --out DIR --quiet", text("study_wall_s.txt"), study_time)
add("quasi-static: bed A.1's curve at half the platen speed (largest stress difference / peak)", "< 2 %",
    "PACKING=STUDY/A.1/packing.csv bench/quasi_static_check.sh examples/paper/A1.toml 8000 DIR", text("quasi_static.txt"),
    quasi_static)

# The table.
with open(os.path.join(out, "targets.csv.partial"), "w", newline="") as fh:
    w = csv.DictWriter(fh, fieldnames=["target", "threshold", "measured", "met", "command"])
    w.writeheader()
    w.writerows(rows)
os.replace(os.path.join(out, "targets.csv.partial"), os.path.join(out, "targets.csv"))
sitting = (text("sitting.txt") or "").strip().splitlines()
with open(os.path.join(out, "targets.md.partial"), "w") as fh:
    fh.write("# Issue 5's targets, one sitting (bench/targets.sh)\n\n")
    for line in sitting:
        fh.write(f"- {line}\n")
    fh.write("\n| target | threshold | measured | met? | command |\n|---|---|---|---|---|\n")
    for r in rows:
        fh.write(f"| {r['target']} | {r['threshold']} | {r['measured']} | {r['met']} | `{r['command']}` |\n")
    fh.write("\nThe flat cost's threshold of 0.95 is this project's reading of \"flat\" (docs/performance.md). "
             "Memory is the process's own peak resident set (VmHWM), its code and libraries included; "
             "1 KB is read as 1 KiB, 1,024 B.\n")
os.replace(os.path.join(out, "targets.md.partial"), os.path.join(out, "targets.md"))


# The plots (gnuplot, as the rest of pebbledem's figures; each script is kept beside its PNG).
def plot(name, script, data):
    with open(os.path.join(out, name + ".dat"), "w") as fh:
        fh.write(data)
    with open(os.path.join(out, name + ".png.gp"), "w") as fh:
        fh.write(script)
    if shutil.which("gnuplot"):
        subprocess.run(["gnuplot", name + ".png.gp"], cwd=out, check=True)


points = []  # pebbles, ns a particle-step: ours, LIGGGHTS
if flat[64000]:
    points.append((8000, 1e9 / flat[64000]["threads"]["1"]["a_median"], None))
for n, f in flat.items():
    if f:
        points.append((n, 1e9 / f["threads"]["1"]["b_median"], None))
for n, c in vs.items():
    if c:
        points.append((n, None, 1e9 / c["liggghts_particle_steps_per_s"]))
if points:
    data = "# pebbles ns_per_particle_step_pebbledem ns_per_particle_step_liggghts (? = not measured)\n"
    for n, ours, lig in sorted(points, key=lambda p: (p[0], p[1] is None)):
        data += f"{n} {'?' if ours is None else f'{ours:.3f}'} {'?' if lig is None else f'{lig:.3f}'}\n"
    plot("scaling", """set terminal pngcairo size 800,500
set output 'scaling.png'
set datafile missing '?'
set logscale x
set xrange [5000:800000]
set yrange [0:%.0f]
set xlabel 'pebbles (bed A.1 tiled along its periodic axis)'
set ylabel 'ns a particle-step, 1 thread'
set key top right
set grid
plot 'scaling.dat' using 1:2 with linespoints pt 7 title 'pebbledem', \\
     'scaling.dat' using 1:3 with points pt 5 ps 1.5 title 'LIGGGHTS 3.8'
""" % (1.3 * max(v for p in points for v in p[1:] if v is not None)), data)
if vs.get(8000) and vs[8000].get("stress_rows"):
    data = "# strain_percent platen_stress_MPa_pebbledem platen_stress_MPa_liggghts\n"
    for step, strain, ours, lig in vs[8000]["stress_rows"]:
        if lig <= 0: continue  # (LIGGGHTS's first thermo row, before its first force evaluation)
        data += f"{100 * strain:.6f} {ours / 1e6:.6f} {lig / 1e6:.6f}\n"
    plot("stress_vs_liggghts", """set terminal pngcairo size 800,500
set output 'stress_vs_liggghts.png'
set xlabel 'strain from the 3 MPa start state (%)'
set ylabel 'platen stress (MPa)'
set key top left
set grid
plot 'stress_vs_liggghts.dat' using 1:2 with lines lw 2 title 'pebbledem', \\
     'stress_vs_liggghts.dat' using 1:3 with points pt 6 title 'LIGGGHTS 3.8'
""", data)
