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

# ruff: noqa: I001  (railsqueal is imported before numba on purpose, below)

import argparse
import math
import statistics
import time

# railsqueal first: it sets NUMBA_CACHE_DIR (keyed by the package's sources, railsqueal/_env.py)
# before numba reads its configuration; numba's own cache next to the sources checks only the
# file of each cached function and would run stale callees of edited modules
import railsqueal  # noqa: F401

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


def _products_at(f, budget_s):
    """One row of :func:`products`: the grid scaled by ``f``."""
    from railsqueal.contact import kalker as kk
    from railsqueal.contact import kalker_fft as kf

    gr = grid_for_ellipse(A, B, 0.25e-3 * f, 1e-3 * f, margin=1.15)
    st = make_state(gr, G, NU)
    kk._set_pressure(st, F3, A, B, MU)
    r = st.rows
    jmin, jmax = kk._col_ranges(r[0], r[1], st.jlo, st.jhi, st.cilo, st.cihi)
    rng = np.random.default_rng(1)
    inside = st.p > 0
    q1 = rng.standard_normal(inside.shape) * inside
    q2 = rng.standard_normal(inside.shape) * inside
    u1, u2 = np.zeros_like(q1), np.zeros_like(q2)
    t1, t2 = np.zeros_like(st.tu1), np.zeros_like(st.tu2)
    o1, o2 = np.zeros_like(st.tu1), np.zeros_like(st.tu2)
    m = int(inside.sum())
    src = (q1, q2, r[0], r[1], st.jlo, st.jhi)
    cands = {
        "row": (kk._matvec, (st.K0, *src, r[0], r[1], st.jlo, st.jhi, u1, u2)),
        "trans": (kk._tproduct, (st.KT0, *src, jmin, jmax, st.cilo, st.cihi, t1, t2)),
        "fft": (kf.fft_tproduct, (st.Kf0, *src, jmin, jmax, st.cilo, st.cihi, st.fw, st.ff1,
                                  st.ff2, o1, o2)),
    }
    res = {}
    for k, (fn, args) in cands.items():
        fn(*args)
        t0 = time.process_time()
        n = 0
        while time.process_time() - t0 < budget_s or n < 3:
            fn(*args)
            n += 1
        res[k] = (time.process_time() - t0) / n * 1e6
    diff = max(np.abs(o1 - t1).max(), np.abs(o2 - t2).max()) / np.abs(t1).max()
    L = st.fw.shape
    rule = "FFT" if kk._fft_wins(st, m * m) else "dense"
    print(f"| {f:g} | {gr.n1} × {gr.n2} | {L[0]} × {L[1]} | {m} | {res['row']:.1f} | "
          f"{res['trans']:.1f} | {res['fft']:.1f} | {m * m / (L[0] * L[1]):.1f} | {rule} | "
          f"{diff:.1e} |")


def products(factors=(2.0, 1.0, 0.5, 0.25, 0.125), budget_s=0.3):
    """One influence product u = K q on the contact, for the paper grid scaled by each factor
    (dx = 0.25 mm × f rolling, dy = 1 mm × f lateral): the reference's dense restricted product
    (row layout), the fast path's transposed one and the FFT product (rocket-fft in numba, the
    size rule's alternative), the rule's choice and the products' difference (the calibration
    of kalker.FFT_PAIRS_PER_POINT and FFT_PAIRS_OFFSET)."""
    print("\n| grid factor | grid | transform | in contact | dense row layout µs | "
          "dense transposed µs | FFT µs | pairs / transform point | rule takes | "
          "max rel. diff |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for f in factors:
        _products_at(f, budget_s)


def _series_run(st, regime, k0, n):
    """n steps of ``regime`` from step k0 on ``st`` (fast path, its solver as set); returns
    (CPU ms/step, iterations/step: sweeps or influence products, Newton iterations/step,
    CG iterations per Newton iteration)."""
    from railsqueal.contact import kalker as kk

    fac, af, ax = REGIMES[regime]
    z = np.zeros((0, st.p.shape[0], st.p.shape[1]))
    rec = np.zeros((1, 4))
    newton = cg = 0.0
    t = 0.0
    sweeps = 0
    for k in range(k0, k0 + n):
        t0 = time.process_time()
        sw = run_steps(st, True, k, 1, fac, af, ax, TOL, 100000, rec, z, z)
        t += time.process_time() - t0
        if sw < 0:
            raise RuntimeError("solver failed")
        sweeps += sw
        newton += st.cgpar[kk.CG_LAST_NEWTON]
        cg += st.cgpar[kk.CG_LAST_CG]
    return t / n * 1e3, sweeps / n, newton / n, cg / max(newton, 1.0)


def grid_series(factors=(1.0, 0.7, 0.5, 0.35, 0.25, 0.125), regimes=("const", "osc",
                "osc03"), spin=300, steps=150, gs_max_elements=6000):
    """Cost per step against the number of elements in contact N: the paper grid scaled by
    each factor (dx = 0.25 mm × f rolling, dy = 1 mm × f lateral), the Gauss–Seidel sweeps
    (CG_NEVER; up to ``gs_max_elements``) and the Newton–CG iteration (CG_ALWAYS) of the fast
    path, both with the FFT size rule, from the same state after ``spin`` steps (Newton–CG),
    ``steps`` timed steps (CPU time); the fitted exponent p of cost ∝ N^p over N ≥ 300."""
    from railsqueal.contact import kalker as kk

    print("\n| grid factor | grid | N in contact | regime | Gauss–Seidel ms/step | sweeps/step | "
          "Newton–CG ms/step | products/step | Newton its/step | CG its/Newton |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    fits = {}
    for f in factors:
        gr = grid_for_ellipse(A, B, 0.25e-3 * f, 1e-3 * f, margin=1.15)
        for regime in regimes:
            st = make_state(gr, G, NU)
            st.cgpar[kk.CG_MODE] = kk.CG_ALWAYS
            fac, af, ax = REGIMES[regime]
            z = np.zeros((0, gr.n1, gr.n2))
            if run_steps(st, True, 0, spin, fac, af, ax, TOL, 100000, np.zeros((1, 4)), z,
                         z) < 0:
                raise RuntimeError(f"spin-up failed on grid factor {f}")
            m = int(st.out[4])
            gs = None
            if m <= gs_max_elements:
                st_gs = type(st)(*[x.copy() for x in st])
                st_gs.cgpar[kk.CG_MODE] = kk.CG_NEVER
                gs = _series_run(st_gs, regime, spin, steps)
            cg = _series_run(st, regime, spin, steps)
            fits.setdefault(("gs", regime), []).append((m, gs[0] if gs else None))
            fits.setdefault(("cg", regime), []).append((m, cg[0]))
            gs_txt = f"{gs[0]:.2f} | {gs[1]:.2f}" if gs else "— | —"
            print(f"| {f:g} | {gr.n1} × {gr.n2} | {m} | {regime} | {gs_txt} | {cg[0]:.2f} | "
                  f"{cg[1]:.1f} | {cg[2]:.2f} | {cg[3]:.1f} |", flush=True)
    print("\nfitted exponent p of ms/step ∝ N^p (least squares in log-log, N ≥ 300):")
    for (solver, regime), pts in fits.items():
        pts = [(n, t) for n, t in pts if t is not None and n >= 300]
        if len(pts) >= 2:
            x = np.log([n for n, _ in pts])
            y = np.log([t for _, t in pts])
            p = np.polyfit(x, y, 1)[0]
            name = "Gauss–Seidel" if solver == "gs" else "Newton–CG"
            print(f"  {name:12s} {regime:6s} p = {p:.2f} (N = {pts[0][0]} … {pts[-1][0]})")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--regime", default="all", choices=["all", *REGIMES])
    ap.add_argument("--impl", default="both", choices=["ref", "fast", "both"])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--compare", action="store_true",
                    help="record all tractions and report max |q_fast − q_ref| / (μ p_max)")
    ap.add_argument("--products", action="store_true",
                    help="time one influence product over the grid series")
    ap.add_argument("--grid-series", action="store_true",
                    help="cost per step of Gauss–Seidel and Newton–CG over the grid series")
    args = ap.parse_args()
    if args.products:
        products()
        return
    if args.grid_series:
        grid_series()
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
