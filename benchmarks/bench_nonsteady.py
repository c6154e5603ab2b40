"""Benchmark of the per-step non-steady tangential solve (issue 15): reference vs fast path.

Case (issue 15's table): inner-wheel patch of the paper's Simulation I, a = 5.76 mm (rolling),
b = 4.33 mm, F3 = 52 kN, μ = 0.4, ξ1 = 0.0037, ξ2 = 0.0046, φ = 0.021 1/m, steel G = 82 GPa
(E = 210 GPa, ν = 0.28), paper grid 0.25 mm × 1 mm over 1.15 a × 1.15 b, shift V·dt = 0.111 mm
(V = 22.18 m/s, dt = 5 µs), tol 1e-5 (the default of NonSteadyKalker). Regimes:

* ``const``   constant inputs, near full slip;
* ``partial`` constant inputs, creepages × 0.3 (partial slip);
* ``osc``     F3 ± 5 % at 1.6 kHz (a, b ∝ F3^(1/3)), creepages ± 5 % at 4.8 kHz;
* ``osc03``   the same oscillation around the creepages × 0.3.

Each run: 1000 spin-up steps from an unloaded start (not timed), then ``--steps`` (2000) warm
steps timed with ``time.process_time`` (CPU time; the 2-core machine is shared) inside one
numba loop. Reports ms/step, sweeps/step, the forces of the last step and, with ``--compare``,
the largest traction difference fast vs reference over the timed steps.

Run: ``.venv/bin/python benchmarks/bench_nonsteady.py [--regime R] [--impl ref|fast|both]
[--repeat N]``; ``--repeat`` interleaves reference and fast runs and prints medians.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numba
import numpy as np

from railsqueal.contact.grid import grid_for_ellipse
from railsqueal.contact.kalker import (
    OUT_F1,
    OUT_F2,
    OUT_ITER,
    OUT_SLIPFRAC,
    make_state,
    nonsteady_step,
    nonsteady_step_reference,
)

E, NU = 210e9, 0.28
G = E / (2 * (1 + NU))
A, B = 5.76e-3, 4.33e-3
F3, MU = 52e3, 0.4
XI1, XI2, PHI = 0.0037, 0.0046, 0.021
DT = 5e-6
DIST = 22.18 * DT
TOL = 1e-5
REGIMES = {  # creepage factor, amplitude of F3, amplitude of the creepages
    "const": (1.0, 0.0, 0.0),
    "partial": (0.3, 0.0, 0.0),
    "osc": (1.0, 0.05, 0.05),
    "osc03": (0.3, 0.05, 0.05),
}


@numba.njit(cache=False)
def run_steps(st, fast, k0, n, fac, amp_f, amp_xi, tol, maxit, rec, q1rec, q2rec):
    """Steps k0 … k0+n−1; F3 ± amp_f at 1.6 kHz, creepages ± amp_xi at 4.8 kHz."""
    sweeps = 0
    for k in range(k0, k0 + n):
        t = k * DT
        f = F3 * (1.0 + amp_f * math.sin(2 * math.pi * 1600.0 * t))
        scale = (f / F3) ** (1.0 / 3.0)
        c = fac * (1.0 + amp_xi * math.sin(2 * math.pi * 4800.0 * t))
        if fast:
            code = nonsteady_step(st, f, A * scale, B * scale, XI1 * c, XI2 * c, PHI * c, MU,
                                  DIST, tol, maxit)
        else:
            code = nonsteady_step_reference(st, f, A * scale, B * scale, XI1 * c, XI2 * c,
                                            PHI * c, MU, DIST, tol, maxit)
        if code < 0:
            return -1
        sweeps += int(st.out[OUT_ITER])
        m = k - k0
        if m < rec.shape[0]:
            rec[m, 0] = st.out[OUT_F1]
            rec[m, 1] = st.out[OUT_F2]
            rec[m, 2] = st.out[OUT_SLIPFRAC]
            rec[m, 3] = st.tpar[1] if fast else 0.0
        if m < q1rec.shape[0]:
            q1rec[m] = st.q1
            q2rec[m] = st.q2
    return sweeps


def grid():
    return grid_for_ellipse(A, B, 0.25e-3, 1e-3, margin=1.15)


def one_run(regime, fast, steps=2000, spin=1000, nq=0):
    fac, af, ax = REGIMES[regime]
    gr = grid()
    st = make_state(gr, G, NU)
    rec = np.zeros((steps, 4))
    q1 = np.zeros((nq, gr.n1, gr.n2))
    q2 = np.zeros((nq, gr.n1, gr.n2))
    z = np.zeros((0, gr.n1, gr.n2))
    if run_steps(st, fast, 0, spin, fac, af, ax, TOL, 5000, rec, z, z) < 0:
        raise RuntimeError("spin-up failed")
    t0 = time.process_time()
    sw = run_steps(st, fast, spin, steps, fac, af, ax, TOL, 5000, rec, q1, q2)
    t = time.process_time() - t0
    if sw < 0:
        raise RuntimeError("solver failed")
    return dict(ms=t / steps * 1e3, sweeps=sw / steps, F=rec[-1, :2].copy(),
                slip=rec[:, 2].mean(), part=rec[:, 3].mean(), n=int(st.out[4]), q1=q1, q2=q2,
                pmax=float(st.p.max()), rec=rec)


def products(repeat=300):
    """One influence product u = K q on the paper grid's contact: the reference's dense
    restricted product (row layout), the fast path's transposed one, rocket-fft in numba."""
    from railsqueal.contact import kalker as kk
    from railsqueal.contact import kalker_fft as kf

    gr = grid()
    st = make_state(gr, G, NU)
    for _ in range(20):
        nonsteady_step(st, F3, A, B, XI1, XI2, PHI, MU, DIST, TOL, 5000)
    r = st.rows
    jmin, jmax = kk._col_ranges(r[0], r[1], st.jlo, st.jhi, st.cilo, st.cihi)
    q1, q2 = st.q1.copy(), st.q2.copy()
    u1, u2 = np.zeros_like(q1), np.zeros_like(q2)
    t1, t2 = np.zeros_like(st.tu1), np.zeros_like(st.tu2)
    cands = {
        "dense restricted, row layout (reference)": lambda: kk._matvec(
            st.K0, q1, q2, r[0], r[1], st.jlo, st.jhi, r[0], r[1], st.jlo, st.jhi, u1, u2),
        "dense restricted, transposed (fast path)": lambda: kk._tproduct(
            st.KT0, q1, q2, r[0], r[1], st.jlo, st.jhi, jmin, jmax, st.cilo, st.cihi, t1, t2),
    }
    if kf.fft_matvec_numba is not None:
        Kf = kf.kernel_fft(st.K0)
        work = np.zeros((2 * gr.n1, 2 * gr.n2))
        f1 = np.zeros((2 * gr.n1, gr.n2 + 1), complex)
        f2 = f1.copy()
        o1, o2 = np.zeros_like(q1), np.zeros_like(q2)
        cands["rocket-fft in numba (allocating)"] = lambda: kf.fft_matvec_numba(
            Kf, q1, q2, work, o1, o2)
        cands["rocket-fft low-level, preallocated"] = lambda: kf.fft_matvec_numba_noalloc(
            Kf, q1, q2, work, f1, f2, o1, o2)
    res = {k: [] for k in cands}
    for f in cands.values():
        f()
    for _ in range(5):  # interleaved
        for k, f in cands.items():
            t0 = time.process_time()
            for _ in range(repeat):
                f()
            res[k].append((time.process_time() - t0) / repeat * 1e6)
    print(f"\n# one product u = K q, {int(st.out[4])} elements in contact (median of 5 × {repeat})")
    for k, v in res.items():
        print(f"| {k} | {statistics.median(v):.0f} µs |")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--regime", default="all", choices=["all", *REGIMES])
    ap.add_argument("--impl", default="both", choices=["ref", "fast", "both"])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--compare", action="store_true",
                    help="record all tractions and report max |q_fast − q_ref| / (μ p_max)")
    ap.add_argument("--products", action="store_true", help="time one influence product")
    args = ap.parse_args()
    if args.products:
        products()
        return
    regimes = list(REGIMES) if args.regime == "all" else [args.regime]
    impls = {"ref": [False], "fast": [True], "both": [False, True]}[args.impl]
    # compile (not timed)
    for fast in impls:
        one_run("const", fast, steps=2, spin=2)
    gr = grid()
    print(f"# grid {gr.n1} x {gr.n2} ({gr.dx * 1e3} x {gr.dy * 1e3} mm), numba "
          f"{numba.__version__}, numpy {np.__version__}, {args.steps} warm steps, CPU time")
    print("| regime | impl | ms/step (median) | min–max | sweeps/step (+ partial) | slip frac. "
          "| F1, F2 (N) last step |")
    print("|---|---|---|---|---|---|---|")
    for regime in regimes:
        res = {f: [] for f in impls}
        for _ in range(args.repeat):
            for fast in impls:  # interleaved
                res[fast].append(one_run(regime, fast, args.steps,
                                         nq=args.steps if args.compare else 0))
        for fast in impls:
            ms = [r["ms"] for r in res[fast]]
            r = res[fast][-1]
            print(f"| {regime} | {'fast' if fast else 'reference'} | "
                  f"{statistics.median(ms):.3f} | {min(ms):.3f}–{max(ms):.3f} | "
                  f"{r['sweeps']:.2f} (+{r['part']:.2f}) | {r['slip']:.3f} | "
                  f"{r['F'][0]:.2f}, {r['F'][1]:.2f} |")
        if args.compare and len(impls) == 2:
            rr, rf = res[False][-1], res[True][-1]
            dq = max(np.abs(rr["q1"] - rf["q1"]).max(), np.abs(rr["q2"] - rf["q2"]).max())
            dF = np.abs(rr["rec"][:, :2] - rf["rec"][:, :2]).max()
            print(f"|   | max diff over the {args.steps} steps | traction "
                  f"{dq / (MU * rr['pmax']):.2e} μp_max | forces {dF / (MU * F3):.2e} μF3 |")


if __name__ == "__main__":
    main()
