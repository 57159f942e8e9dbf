#!/usr/bin/env bash
# pebbledem against LIGGGHTS 3.8 (Debian's `liggghts`) on the same bed, the same physics and the
# same machine, one after the other.
#
#   bench/vs_liggghts.sh [--build DIR] [--steps N] [--repeats R] [--preload-Pa X] [--out DIR]
#                        [--threads T] [--trace-every K] [--config TOML] [--liggghts-skin M]
#                        [--tile NX,NY]
#
# 1. `pebbledem bench` runs the bed (the cached packing of the config, compressed once to the
#    preload stress; see docs/performance.md) for N steps with the platen moving down, on T
#    threads, R times, and writes its throughput and a trace of platen stress against travel.
# 2. This script writes the equivalent LIGGGHTS deck from OUR saved state (read_data with
#    positions, diameters, densities and velocities; the same time step, skin, gravity, walls,
#    platen position and velocity), runs it on one MPI rank (LIGGGHTS' serial speed; T > 1 runs
#    `mpirun -np T`), and reads its loop time and platen force.
# 3. It prints both throughputs (particle-steps per second), the ratio, each run's peak memory
#    (resident set, medians over the rounds) and both platen stresses at the same strain (same
#    step: the platen moves at the same speed from the same position).
#
# --tile NX,NY runs both on the bed repeated NX x NY times in x and y (`pebbledem bench --tile`:
# 64,000 pebbles at 2,4), the deck's atoms tiled the same way: how each code's rate holds up once
# the bed outgrows the caches (docs/performance.md, "Scaling with size"). 1,N tiles only along the
# periodic y axis: the same bed at rest; NX > 1 adds seams where the x walls were, which settle.
#
# The decks are written here from scratch; no LIGGGHTS file is copied. LIGGGHTS takes E per atom
# type, so the fair comparison is the constant-E bed A.1 (the config's default): type 1 pebbles,
# type 2 the steel walls. Physics of both: Hertz normal force with viscous damping from e,
# Mindlin tangential spring with history (`pair_style gran model hertz tangential history`),
# Coulomb friction, no rolling resistance, no force limiting; walls as planes (`fix wall/gran
# ... primitive`), the platen as a two-triangle mesh moved by `fix move/mesh linear`.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=bench/needs.sh
source "$here/bench/needs.sh"
bench_needs python3 python3
build=$here/build-perf
steps=20000
repeats=3
preload=3e6
threads=1
trace_every=200
out=$here/results/vs_liggghts
lig_skin=
tile=1,1
config=$here/examples/paper/A1.toml  # the study's bed A.1 (defaults, 0.05 R skin); --config '' for the defaults
while [[ $# -gt 0 ]]; do
  case $1 in
    --build) build=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --repeats) repeats=$2; shift 2 ;;
    --preload-Pa) preload=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --trace-every) trace_every=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --config) config=$2; shift 2 ;;
    --liggghts-skin) lig_skin=$2; shift 2 ;;  # LIGGGHTS' own neighbour skin [m] (default: ours)
    --tile) tile=$2; shift 2 ;;
    -h|--help) sed -n '2,/^set /{/^set /d;p}' "$0"; exit 0 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
mkdir -p "$out"
out=$(cd "$out" && pwd)

# --- LIGGGHTS: Debian's package; the binary is `liggghts` (older builds: lmp_*) ---
lig=$(command -v liggghts || compgen -c lmp_ | head -n1 || true)
if [[ -z $lig ]]; then
  bench_needs liggghts liggghts
  lig=$(command -v liggghts)
fi
bench_needs /usr/bin/time time  # GNU time: LIGGGHTS's CPU time and peak memory
"$lig" -help 2>/dev/null | head -n 3 | grep -i liggghts >&2 || true

echo "== machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; load: $(uptime | sed 's/.*load average: //')"

# --- 1. pebbledem, first run (its trace and start state feed the deck) ---
bench_args=(--threads "$threads" --repeats 1 --steps "$steps" --warmup 0 --preload-Pa "$preload"
            --trace-every "$trace_every" --sample-every 1000000000 --tile "$tile")
[[ -n $config ]] && bench_args=("$config" "${bench_args[@]}")
(cd "$here" && "$build/pebbledem" bench "${bench_args[@]}" --trace "$out/pebbledem_trace.csv" --json "$out/pebbledem.1.json") \
  | tee "$out/pebbledem.txt"

# --- 2. the equivalent LIGGGHTS deck from our start state ---
python3 - "$out" "$trace_every" "$steps" "$here" "$lig_skin" <<'EOF'
import csv, json, os, sys
out, trace_every, steps, here = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
lig_skin = float(sys.argv[5]) if len(sys.argv) > 5 and sys.argv[5] else None
b = json.load(open(f"{out}/pebbledem.1.json"))
src = b["start_state"]
if not os.path.isabs(src): src = os.path.join(here, src)
rows = list(csv.DictReader(open(src)))
# A tiled bench ran the start state repeated nx x ny times (cli/run_support.cpp, tile_packing):
# tile k = a ny + b shifted by ((2a + 1 - nx) hx0, (2b + 1 - ny) hy0), hx0 and hy0 the untiled
# half widths; the json's half widths are the tiled ones.
nx, ny = b.get("tile", [1, 1])
hx0, hy0 = b["half_width_x_m"] / nx, b["half_width_y_m"] / ny
rows = [dict(r, x_m=repr(float(r["x_m"]) + (2 * a + 1 - nx) * hx0), y_m=repr(float(r["y_m"]) + (2 * c + 1 - ny) * hy0))
        for a in range(nx) for c in range(ny) for r in rows]
E = {float(r["E_Pa"]) for r in rows}
nu = {float(r["poisson_ratio"]) for r in rows}
if len(E) != 1 or len(nu) != 1:
    sys.exit("vs_liggghts: the bed has several moduli; LIGGGHTS needs one type per modulus (use the constant-E bed A.1)")
E, nu = E.pop(), nu.pop()
hx, hy = b["half_width_x_m"], b["half_width_y_m"]
if b["periodic_x"]:
    sys.exit("vs_liggghts: periodic x is not written by this script")
rmax = max(float(r["r_m"]) for r in rows)
top = max(float(r["z_m"]) + float(r["r_m"]) for r in rows)
zp = b["platen_start_z_m"] if b["platen_start_z_m"] > 0 else top

def wrap(y):  # our saved positions may sit outside the periodic y range until the next rebuild
    L = 2 * hy
    while y < -hy: y += L
    while y >= hy: y -= L
    return y

with open(f"{out}/bed.data", "w") as f:
    f.write(f"pebbledem start state {src} (written by bench/vs_liggghts.sh)\n\n{len(rows)} atoms\n2 atom types\n\n")
    f.write(f"{-hx - rmax:.17g} {hx + rmax:.17g} xlo xhi\n{-hy:.17g} {hy:.17g} ylo yhi\n{-2 * rmax:.17g} {zp + 4 * rmax:.17g} zlo zhi\n\n")
    f.write("Atoms\n\n")
    for k, r in enumerate(rows, 1):
        f.write(f"{k} 1 {2 * float(r['r_m']):.17g} {float(r['density_kg_m3']):.17g} {float(r['x_m']):.17g} "
                f"{wrap(float(r['y_m'])):.17g} {float(r['z_m']):.17g}\n")
    f.write("\nVelocities\n\n")
    for k, r in enumerate(rows, 1):
        f.write(f"{k} {r['vx_m_s']} {r['vy_m_s']} {r['vz_m_s']} {r['wx_rad_s']} {r['wy_rad_s']} {r['wz_rad_s']}\n")

with open(f"{out}/platen.stl", "w") as f:
    c = [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
    f.write("solid platen\n")
    for tri in ((0, 1, 2), (0, 2, 3)):
        f.write("facet normal 0 0 -1\nouter loop\n")
        for i in tri: f.write(f"vertex {c[i][0]:.17g} {c[i][1]:.17g} {zp:.17g}\n")
        f.write("endloop\nendfacet\n")
    f.write("endsolid platen\n")

e, mu, mu_w = b["restitution"], b["friction"], b["wall_friction"]
Ew, nuw = b["wall_E_Pa"], b["wall_poisson_ratio"]
deck = f"""# LIGGGHTS 3.8 deck equivalent to `pebbledem bench` (written by bench/vs_liggghts.sh)
atom_style granular
atom_modify map array
boundary f p f
newton off
communicate single vel yes
units si
hard_particles yes
read_data bed.data
neighbor {lig_skin if lig_skin else b['skin_m']:.17g} bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype {E:.17g} {Ew:.17g}
fix m2 all property/global poissonsRatio peratomtype {nu:.17g} {nuw:.17g}
fix m3 all property/global coefficientRestitution peratomtypepair 2 {e} {e} {e} {e}
fix m4 all property/global coefficientFriction peratomtypepair 2 {mu} {mu_w} {mu_w} {mu_w}
pair_style gran model hertz tangential history
pair_coeff * *
timestep {b['timestep_s']:.17g}
fix gravi all gravity {b['gravity_m_s2']} vector 0.0 0.0 -1.0
fix xlo all wall/gran model hertz tangential history primitive type 2 xplane {-hx:.17g}
fix xhi all wall/gran model hertz tangential history primitive type 2 xplane {hx:.17g}
fix bottom all wall/gran model hertz tangential history primitive type 2 zplane 0.0
fix platen all mesh/surface/stress file platen.stl type 2
fix platenwall all wall/gran model hertz tangential history mesh n_meshes 1 meshes platen
fix movep all move/mesh mesh platen linear 0.0 0.0 {-b['platen_velocity_m_s']:.17g}
fix integr all nve/sphere
thermo_style custom step atoms ke f_platen[3]
thermo {trace_every}
thermo_modify lost error norm no
run {steps}
"""
open(f"{out}/in.bed", "w").write(deck)
json.dump({"platen_z_m": zp, "area_m2": 4 * hx * hy, "E_Pa": E}, open(f"{out}/deck.json", "w"))
EOF

# --- 3. LIGGGHTS runs, alternating with ours (a change of machine load hits both) ---
run_liggghts() {  # $1: tag, $2: deck
  if [[ $threads -gt 1 ]]; then
    (cd "$out" && /usr/bin/time -f "%U %S %M" -o "time.$1" mpirun --allow-run-as-root --oversubscribe -np "$threads" "$lig" \
       -in "$2" -log "log.liggghts.$1" -echo none > "screen.liggghts.$1")
  else
    (cd "$out" && /usr/bin/time -f "%U %S %M" -o "time.$1" "$lig" -in "$2" -log "log.liggghts.$1" -echo none > "screen.liggghts.$1")
  fi
}
sed "s/^run $steps\$/run 0/" "$out/in.bed" > "$out/in.setup"
run_liggghts setup in.setup  # CPU time of reading, meshing and the first neighbour build, subtracted below
for r in $(seq 1 "$repeats"); do
  echo "== round $r of $repeats; load: $(uptime | sed 's/.*load average: //')" >&2
  run_liggghts "$r" in.bed
  if [[ $r -gt 1 ]]; then
    (cd "$here" && "$build/pebbledem" bench "${bench_args[@]}" -q --json "$out/pebbledem.$r.json" > /dev/null)
  fi
done
echo "== load at the end: $(uptime | sed 's/.*load average: //')"

# --- 4. compare ---
python3 - "$out" "$repeats" <<'EOF'
import csv, json, re, statistics, sys
out, repeats = sys.argv[1], int(sys.argv[2])
b = json.load(open(f"{out}/pebbledem.1.json"))
ours_runs = [json.load(open(f"{out}/pebbledem.{r}.json"))["runs"][0] for r in range(1, repeats + 1)]
d = json.load(open(f"{out}/deck.json"))
def cpu(tag):
    u, s_ = open(f"{out}/time.{tag}").read().split()[:2]
    return float(u) + float(s_)
setup_cpu = cpu("setup")
rates, cpu_rates, thermo = [], [], []
for r in range(1, repeats + 1):
    text = open(f"{out}/log.liggghts.{r}").read()
    m = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", text)
    t, procs, steps, atoms = float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4))
    rates.append(steps * atoms / t)
    cpu_rates.append(steps * atoms / max(1e-9, cpu(r) - setup_cpu))
    if r == 1:
        block = text[re.search(r"Step\s+Atoms\s+KinEng", text).start():m.start()]
        for line in block.splitlines()[1:]:
            f = line.split()
            if len(f) == 4 and f[0].isdigit(): thermo.append((int(f[0]), abs(float(f[3]))))
lig, lig_cpu = statistics.median(rates), statistics.median(cpu_rates)
ours_rates = [x["particle_steps_per_s_median"] for x in ours_runs]
ours_cpu_rates = [x["particle_steps_per_cpu_s_median"] for x in ours_runs]
ours, ours_cpu = statistics.median(ours_rates), statistics.median(ours_cpu_rates)
threads = ours_runs[0]["threads"]
print(f"\n== throughput, {b['pebbles']} pebbles, {b['steps']} steps, {threads} thread(s)/rank(s), median of {repeats} alternating runs")
print(f"pebbledem  {ours / 1e6:8.3f} M particle-steps/s wall ({ours_cpu / 1e6:.3f} per CPU-s)   runs: {' '.join(f'{x / 1e6:.3f}' for x in ours_rates)}")
print(f"LIGGGHTS   {lig / 1e6:8.3f} M particle-steps/s wall ({lig_cpu / 1e6:.3f} per CPU-s, setup CPU {setup_cpu:.2f} s subtracted)   runs: {' '.join(f'{x / 1e6:.3f}' for x in rates)}")
print(f"ratio pebbledem / LIGGGHTS: {ours / lig:.2f} (wall), {ours_cpu / lig_cpu:.2f} (CPU)")
# Peak memory of one run each: LIGGGHTS's from GNU time (%M, KiB; with MPI that of mpirun's
# largest child), ours from `pebbledem bench` (its own VmHWM; the median over the rounds of both).
lig_rss = statistics.median(float(open(f"{out}/time.{r}").read().split()[2]) * 1024 for r in range(1, repeats + 1))
ours_rss = statistics.median(json.load(open(f"{out}/pebbledem.{r}.json"))["peak_rss_bytes"] for r in range(1, repeats + 1))
n = b["pebbles"]
print(f"peak memory: pebbledem {ours_rss / 2**20:.1f} MB ({ours_rss / n:.0f} B a pebble), "
      f"LIGGGHTS {lig_rss / 2**20:.1f} MB ({lig_rss / n:.0f} B a pebble{', per rank' if threads > 1 else ''})")

trace = {int(r["step"]): (float(r["travel_m"]), float(r["platen_stress_Pa"])) for r in csv.DictReader(open(f"{out}/pebbledem_trace.csv"))}
H = d["platen_z_m"]
area = d["area_m2"]
print(f"\n== platen stress at the same strain (travel / H, H = {H * 1e3:.4f} mm at the start; strain from the start state)")
print(f"{'step':>8} {'strain %':>9} {'pebbledem MPa':>14} {'LIGGGHTS MPa':>13} {'diff %':>8}")
diffs, rows = [], []
for step, force in thermo:
    if step not in trace: continue
    travel, s_ours = trace[step]
    s_lig = force / area
    rows.append((step, travel / H, s_ours, s_lig))
n_print = 12
for k, (step, strain, a, l) in enumerate(rows):
    rel = 100 * (a - l) / l if l > 0 else float("nan")
    if step >= b["steps"] // 10 and l > 0: diffs.append(abs(a - l) / l)
    if k % max(1, len(rows) // n_print) == 0 or k == len(rows) - 1:
        print(f"{step:>8} {100 * strain:>9.4f} {a / 1e6:>14.5f} {l / 1e6:>13.5f} {rel:>8.2f}")
if diffs:
    mean_ours = statistics.mean(r[2] for r in rows if r[0] >= b["steps"] // 10)
    mean_lig = statistics.mean(r[3] for r in rows if r[0] >= b["steps"] // 10)
    print(f"after the first 10 % of the steps: max |diff| {100 * max(diffs):.2f} %, median {100 * statistics.median(diffs):.2f} %, "
          f"mean stress {mean_ours / 1e6:.4f} vs {mean_lig / 1e6:.4f} MPa ({100 * (mean_ours - mean_lig) / mean_lig:+.2f} %)")
json.dump({"pebbledem_particle_steps_per_s": ours, "liggghts_particle_steps_per_s": lig, "liggghts_runs": rates,
           "pebbledem_runs": ours_rates, "pebbledem_per_cpu_s": ours_cpu, "liggghts_per_cpu_s": lig_cpu,
           "ratio": ours / lig, "ratio_cpu": ours_cpu / lig_cpu, "threads": threads,
           "pebbledem_peak_rss_bytes": ours_rss, "liggghts_peak_rss_bytes": lig_rss, "stress_rows": rows,
           "max_rel_diff_after_10pct": max(diffs) if diffs else None}, open(f"{out}/comparison.json", "w"), indent=1)
EOF
