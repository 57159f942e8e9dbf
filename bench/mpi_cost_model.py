#!/usr/bin/env python3
"""Per-step cost model of a decomposed run (docs/scaling.md): expected time per step and parallel
efficiency at P ranks from the measured cost per particle-step and the message costs.

  t(P) = c n (1 + d) + t_halo + t_reduce,   n = N / P pebbles per rank
  halo copies per face   h = phi w A / V_p      (A face area, w = 2 R + skin, V_p = 4/3 pi R^3)
  duplicated work        d = 0.5 H / n          (H = halo copies of a rank; half their pairs are new)
  t_halo  = sum over split axes of 2 messages (alpha + 72 B h / beta), one exchange per step
  t_reduce = 2 alpha log2 P + 3.5 kB / beta     (the one blocking reduction of a step: wall loads)
  E(P) = c N / (P t(P))

Usage: bench/mpi_cost_model.py [c_ns] [alpha_us] [beta_GB_s]
"""
import math, sys

c = float(sys.argv[1]) * 1e-9 if len(sys.argv) > 1 else 75e-9       # s per particle-step (measured, in cache)
alpha = float(sys.argv[2]) * 1e-6 if len(sys.argv) > 2 else 2e-6    # message latency (InfiniBand-class)
beta = float(sys.argv[3]) * 1e9 if len(sys.argv) > 3 else 10e9      # bandwidth per direction [B/s]
phi, w = 0.62, 2.2  # packing fraction; halo width in radii (2 R + skin 0.2 R)
vp = 4.0 / 3.0 * math.pi


def grids(P, L, split):
    """Factorisations of P over the splittable axes, sub-domains at least w wide."""
    for px in range(1, P + 1):
        if P % px: continue
        for py in range(1, P // px + 1):
            if (P // px) % py: continue
            pz = P // px // py
            p = (px, py, pz)
            if all(p[a] == 1 or (split[a] and L[a] / p[a] >= w) for a in range(3)):
                yield p


def step(N, L, P, split, periodic=(False, True, False)):
    best = None
    for p in grids(P, L, split):
        # As parallel/decomposition.cpp: a periodic axis split p ways has p faces (the wrap too).
        area = sum((p[a] if periodic[a] else p[a] - 1) * L[(a + 1) % 3] * L[(a + 2) % 3] for a in range(3) if p[a] > 1)
        if best is None or area < best[0]: best = (area, p)
    if best is None: return None
    p = best[1]
    n = N / P
    d = [L[a] / p[a] for a in range(3)]
    faces = [(a, d[(a + 1) % 3] * d[(a + 2) % 3]) for a in range(3) if p[a] > 1]
    H = sum(2 * phi * w * A / vp for a, A in faces)  # an interior sub-domain: two faces per split axis
    t_compute = c * n * (1 + 0.5 * H / n)
    t_halo = sum(2 * (alpha + 72 * phi * w * A / vp / beta) for a, A in faces)
    t_reduce = 2 * alpha * math.log2(P) + 3.5e3 / beta if P > 1 else 0.0
    t = t_compute + t_halo + t_reduce
    return p, n, H, t, c * N / (P * t)


beds = [
    ("1M bed (A.1 tiled 5 x 25), x z split only", 1e6, (200, 750, 45), (True, False, True)),
    ("1M bed, periodic y split too (the default)", 1e6, (200, 750, 45), (True, True, True)),
    ("16M bed (A.1 tiled 20 x 100), x z split only", 16e6, (800, 3000, 45), (True, False, True)),
    ("16M bed, periodic y split too (the default)", 16e6, (800, 3000, 45), (True, True, True)),
]
print(f"c = {c * 1e9:.0f} ns/particle-step, alpha = {alpha * 1e6:.1f} us, beta = {beta / 1e9:.0f} GB/s")
print(f"{'bed':44} {'P':>5} {'grid':>12} {'pebbles/rank':>13} {'halo/own':>9} {'ms/step':>8} {'E':>5}")
for name, N, L, split in beds:
    for P in (2, 64, 1024):
        r = step(N, L, P, split)
        if r is None:
            print(f"{name:44} {P:>5} {'(none fits)':>12}")
            continue
        p, n, H, t, E = r
        print(f"{name:44} {P:>5} {'x'.join(map(str, p)):>12} {n:>13.0f} {H / n:>9.2f} {t * 1e3:>8.3f} {E:>5.2f}")
