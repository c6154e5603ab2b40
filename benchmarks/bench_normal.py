"""Normal contact on the grid: the FFT conjugate gradient (contact/normal_cg.py) against the
dense active set (contact/kalker_normal.py) and Hertz, over a grid series (issue 15, item 3).

    python benchmarks/bench_normal.py [--max-per-radius 192] [--dense-up-to 24]

Hertzian gap of a sphere (R = 0.3 m, contact radius a = 4 mm), the grid 2.6 a square with n
elements per radius; CPU time per solve from a cold start (one thread), iterations, the force
error against Hertz and, where the dense solve runs, the largest pressure difference. Ends with
the fitted exponent p of CPU ∝ N^p (N: elements in contact).
"""

from __future__ import annotations

import argparse
import math
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from railsqueal.contact.grid import ContactGrid  # noqa: E402
from railsqueal.contact.kalker_normal import solve_normal  # noqa: E402
from railsqueal.contact.normal_cg import solve_normal_cg, solve_normal_cg_load  # noqa: E402

G, NU, R, A = 80e9, 0.28, 0.3, 4e-3


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-per-radius", type=int, default=192)
    ap.add_argument("--dense-up-to", type=int, default=24)
    args = ap.parse_args(argv)
    delta = A * A / R
    F_ref = 4 / 3 * G / (1 - NU) * math.sqrt(R) * delta**1.5
    rows = []
    n = 6
    print("per radius | grid | in contact | CG approach: s, its | CG load: s, its | "
          "force error vs Hertz | dense s | max|p_cg - p_dense|/p_max")
    while n <= args.max_per_radius:
        m = int(n * 1.3) * 2
        grid = ContactGrid(m, m, A / n, A / n)
        x1, x2 = np.meshgrid(grid.x1, grid.x2, indexing="ij")
        h = (x1**2 + x2**2) / (2 * R)
        t0 = time.process_time()
        p, it = solve_normal_cg(grid, h, delta, G, NU)
        t_cg = time.process_time() - t0
        F = p.sum() * grid.element_area
        t0 = time.process_time()
        _, _, it_l = solve_normal_cg_load(grid, h, F_ref, G, NU)
        t_l = time.process_time() - t0
        t_d, diff = float("nan"), float("nan")
        if n <= args.dense_up_to:
            t0 = time.process_time()
            pd = solve_normal(grid, h, delta, G, NU)
            t_d = time.process_time() - t0
            diff = float(np.abs(p - pd).max() / pd.max())
        nin = int((p > 0).sum())
        rows.append((nin, t_cg))
        print(f"{n} | {m} x {m} | {nin} | {t_cg:.3f}, {it} | {t_l:.3f}, {it_l} | "
              f"{F / F_ref - 1:+.2e} | {t_d:.3f} | {diff:.1e}", flush=True)
        n *= 2
    N, T = np.array(rows).T
    big = N >= 1000
    if big.sum() >= 2:
        slope = np.polyfit(np.log(N[big]), np.log(T[big]), 1)[0]
        print(f"CPU ∝ N^{slope:.2f} (approach form, N ≥ 1000 elements in contact)")


if __name__ == "__main__":
    main()
