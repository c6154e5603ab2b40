# ruff: noqa: B023, B007  (timing lambdas are called inside the loop that defines them)
"""Benchmark of Kalker's exact non-steady tangential solver (contact/kalker.py).

Case: inner-wheel contact of the paper's Simulation I (Table 4): F3 = 52 kN, ξ1 = 0.0037,
ξ2 = 0.0046, φ = 0.021 1/m, μ = 0.4 (nearly full slip), and the same with the creepages × 0.3
(partial slip). Semi-axes: a documented stand-in from Hertz (contact/hertz.py) with wheel rolling
radius 0.46 m, rail crown radius 0.3 m, wheel lateral radius ∞, rail straight; steel
E = 210 GPa, ν = 0.28. Paper grid 0.25 mm × 1 mm; V = 22.18 m/s, dt = 5e-6 s.

Measured in one run: the warm-started non-steady step (numba loop, constant and oscillating
inputs), a cold steady solve, a dense numpy reference of the same non-steady step, the
influence product h = B q' (dense restricted vs scipy.fft vs rocket-fft inside numba), and the
growth of the cost with the rolling element size 0.5 / 0.25 / 0.125 mm.

``nonsteady_step`` is the fast path since issue 15; its comparison with the original solver
(``nonsteady_step_reference``) in the issue's three regimes is ``benchmarks/bench_nonsteady.py``.

Run: ``.venv/bin/python benchmarks/bench_contact.py`` (writes nothing; paste into
docs/benchmarks/contact.md).
"""

from __future__ import annotations

# ruff: noqa: I001  (railsqueal is imported before numba on purpose, below)

import math
import os
import platform
import time

# railsqueal first: it sets NUMBA_CACHE_DIR (keyed by the package's sources, railsqueal/_env.py)
# before numba reads its configuration; numba's own cache next to the sources checks only the
# file of each cached function and would run stale callees of edited modules
import railsqueal  # noqa: F401

import numba
import numpy as np

from railsqueal.contact.grid import grid_for_ellipse
from railsqueal.contact.hertz import hertz_contact
from railsqueal.contact.influence import dense_matrix
from railsqueal.contact.kalker import (
    OUT_F1,
    OUT_F2,
    OUT_ITER,
    _matvec,
    make_state,
    nonsteady_step,
    solve_steady,
)
from railsqueal.contact.kalker_fft import fft_matvec, fft_product, kernel_fft

E, NU = 210e9, 0.28
G = E / (2 * (1 + NU))
F3, MU = 52e3, 0.4
XI1, XI2, PHI = 0.0037, 0.0046, 0.021
V, DT = 22.18, 5e-6
DIST = V * DT
TOL = 1e-5  # GS stop: no traction change > TOL·max|q| (forces to ~1e-5 relative)
A_CURV = 0.5 / 0.46  # rolling direction: wheel radius 0.46 m, rail straight
B_CURV = 0.5 / 0.3  # lateral: rail crown 0.3 m, wheel lateral radius ∞


@numba.njit(cache=False)  # no cache: numba does not track the callee in kalker.py
def run_steps(st, n, F3, a, b, xi1, xi2, phi, mu, dist, amp_f, amp_xi, tol, maxit, rec):
    """n non-steady steps; F3 oscillates ±amp_f at 1.6 kHz, creepages ±amp_xi at 4.8 kHz."""
    sweeps = 0
    for k in range(n):
        t = k * 5e-6
        f = F3 * (1.0 + amp_f * math.sin(2 * math.pi * 1600.0 * t))
        scale = (f / F3) ** (1.0 / 3.0)
        c = 1.0 + amp_xi * math.sin(2 * math.pi * 4800.0 * t)
        code = nonsteady_step(st, f, a * scale, b * scale, xi1 * c, xi2 * c, phi, mu, dist,
                              tol, maxit)
        if code < 0:
            return -1
        sweeps += int(st.out[OUT_ITER])
        rec[k, 0] = st.out[OUT_F1]
        rec[k, 1] = st.out[OUT_F2]
    return sweeps


def dense_reference_step(A, B, g, w1, w2, q1p, q2p, tol=1e-6, maxit=5000):
    """Straightforward dense numpy version of the same non-steady step (block Gauss–Seidel).

    A, B: dense (2m, 2m) matrices over the m contact elements ([x-comps; y-comps] ordering).
    """
    m = g.size
    h = B @ np.concatenate([q1p, q2p])
    q = np.concatenate([q1p, q2p]).copy()
    qn = np.hypot(q[:m], q[m:])
    over = qn > g
    q[:m][over] *= g[over] / qn[over]
    q[m:][over] *= g[over] / qn[over]
    diag1 = A[0, 0]
    diag2 = A[m, m]
    for it in range(1, maxit + 1):
        dmax = 0.0
        for i in range(m):
            u1 = A[i] @ q
            u2 = A[m + i] @ q
            r1 = w1[i] - h[i] + u1 - diag1 * q[i]
            r2 = w2[i] - h[m + i] + u2 - diag2 * q[m + i]
            t1, t2 = -r1 / diag1, -r2 / diag2
            if t1 * t1 + t2 * t2 > g[i] ** 2:
                # slip: σ from Σ r_k²/(σ + a_k g)² = 1 by bisection-free Newton
                sig = max(0.0, math.hypot(r1, r2) - g[i] * max(diag1, diag2))
                for _ in range(50):
                    e1, e2 = 1 / (sig + diag1 * g[i]), 1 / (sig + diag2 * g[i])
                    f = r1 * r1 * e1 * e1 + r2 * r2 * e2 * e2 - 1
                    df = -2 * (r1 * r1 * e1**3 + r2 * r2 * e2**3)
                    sig -= f / df
                    if abs(f / df) < 1e-14 * sig:
                        break
                t1, t2 = -g[i] * r1 / (sig + diag1 * g[i]), -g[i] * r2 / (sig + diag2 * g[i])
            dmax = max(dmax, abs(t1 - q[i]), abs(t2 - q[m + i]))
            q[i], q[m + i] = t1, t2
        if dmax <= tol * max(np.abs(q).max(), 1e-6 * g.max()):
            break
    return q, it


def timeit(fn, repeat=5):
    """Best CPU time (process_time: the 2-core VM is shared, wall time is inflated)."""
    best = math.inf
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        best = min(best, time.process_time() - t0)
    return best


def main():
    hz = hertz_contact(A_CURV, B_CURV, F3, E=E, nu=NU)
    a, b = hz.a, hz.b
    print(f"# machine: {platform.processor() or platform.machine()}, numba {numba.__version__},"
          f" numpy {np.__version__}, threads=1, load average {os.getloadavg()[0]:.1f}")
    print(f"stand-in Hertz: a = {a * 1e3:.3f} mm (rolling), b = {b * 1e3:.3f} mm, "
          f"p0 = {hz.p0 / 1e6:.0f} MPa; G = {G / 1e9:.1f} GPa, nu = {NU}")
    dxs = [float(v) * 1e-3 for v in os.environ.get("BENCH_DX_MM", "0.5,0.25,0.125").split(",")]
    for dx in dxs:
        grid = grid_for_ellipse(a, b, dx, 1e-3, margin=1.15)
        for fac in (1.0, 0.3):
            args = (F3, a, b, XI1 * fac, XI2 * fac, PHI * fac, MU)
            st = make_state(grid, G, NU)
            rec = np.zeros((4000, 2))
            run_steps(st, 5, *args, DIST, 0.0, 0.0, 1e-6, 5000, rec)  # compile
            st = make_state(grid, G, NU)
            n_spin = 1000 if dx > 0.2e-3 else 500
            t0 = time.process_time()
            run_steps(st, n_spin, *args, DIST, 0.0, 0.0, TOL, 5000, rec)  # spin-up
            t_spin = time.process_time() - t0
            n = 1000 if dx > 0.2e-3 else 300
            w0, t0 = time.perf_counter(), time.process_time()
            sw = run_steps(st, n, *args, DIST, 0.0, 0.0, TOL, 5000, rec)
            t_const = (time.process_time() - t0) / n
            w_const = (time.perf_counter() - w0) / n
            F_ns = rec[n - 1].copy()
            st_const = type(st)(*[x.copy() for x in st])  # converged, constant inputs
            w0, t0 = time.perf_counter(), time.process_time()
            sw2 = run_steps(st, n, *args, DIST, 0.05, 0.05, TOL, 5000, rec)
            t_osc = (time.process_time() - t0) / n
            w_osc = (time.perf_counter() - w0) / n
            nin = int(st.out[4])
            # cold steady solve (compiled already by the first grid)
            solve_steady(grid, F3=F3, a=a, b=b, xi1=XI1 * fac, xi2=XI2 * fac, phi=PHI * fac,
                         mu=MU, G=G, nu=NU)
            t0 = time.process_time()
            s = solve_steady(grid, F3=F3, a=a, b=b, xi1=XI1 * fac, xi2=XI2 * fac,
                             phi=PHI * fac, mu=MU, G=G, nu=NU, tol=TOL)
            t_steady = time.process_time() - t0
            print(f"\ndx = {dx * 1e3:.3f} mm, grid {grid.n1}x{grid.n2}, {nin} elements in "
                  f"contact ({2 * nin} unknowns), creepage factor {fac}")
            print(f"  non-steady warm step, constant inputs : {t_const * 1e3:8.3f} ms CPU "
                  f"({w_const * 1e3:.3f} ms wall, {sw / n:.2f} sweeps/step)")
            print(f"  non-steady warm step, F3±5% & xi±5%   : {t_osc * 1e3:8.3f} ms CPU "
                  f"({w_osc * 1e3:.3f} ms wall, {sw2 / n:.2f} sweeps/step)")
            print(f"  spin-up from unloaded ({n_spin} steps)     : {t_spin:8.3f} s CPU")
            print(f"  cold steady solve                      : {t_steady * 1e3:8.3f} ms CPU "
                  f"({s.iterations} sweeps)  F = ({s.F1:.0f}, {s.F2:.0f}) N, "
                  f"slip fraction {s.slip_fraction:.3f}")
            print(f"  non-steady (steady inputs) F = ({F_ns[0]:.0f}, {F_ns[1]:.0f}) N")
            if abs(dx - 0.25e-3) < 1e-9:
                _dense_comparison(grid, st_const, a, b, fac)
    _product_comparison(a, b)


def _dense_comparison(grid, st, a, b, fac):
    """Dense numpy reference of one warm non-steady step from the same previous state."""
    st2 = type(st)(*[x.copy() for x in st])
    t_nb = timeit(lambda: (_restore(st2, st), nonsteady_step(
        st2, F3, a, b, XI1 * fac, XI2 * fac, PHI * fac, MU, DIST, TOL, 5000)), repeat=20)
    mask = st2.p > 0  # the new contact (pressure of this step)
    A = dense_matrix(st2.K0, mask)
    B = dense_matrix(st2.Ks, mask)
    x1, x2 = np.meshgrid(grid.x1, grid.x2, indexing="ij")
    w1 = ((XI1 * fac - PHI * fac * x2) * DIST)[mask]
    w2 = ((XI2 * fac + PHI * fac * x1) * DIST)[mask]
    # previous traction (whole previous contact is inside the new one here: constant F3)
    assert np.all(st.q1[~mask] == 0) and np.all(st.q2[~mask] == 0)
    q1p, q2p = st.q1[mask].copy(), st.q2[mask].copy()
    g = MU * st2.p[mask]
    t0 = time.process_time()
    q, it = dense_reference_step(A, B, g, w1, w2, q1p, q2p, tol=TOL)
    t_dense = time.process_time() - t0
    dA = grid.element_area
    m = g.size
    print(f"  dense numpy reference step             : {t_dense * 1e3:8.1f} ms CPU ({it} sweeps),"
          f" numba step {t_nb * 1e3:.3f} ms CPU ({int(st2.out[OUT_ITER])} sweeps) -> "
          f"speed-up x{t_dense / t_nb:.0f}")
    print(f"    F1 dense {q[:m].sum() * dA:.3f} N vs numba {st2.out[OUT_F1]:.3f} N; "
          f"F2 {q[m:].sum() * dA:.3f} vs {st2.out[OUT_F2]:.3f}")


def _restore(dst, src):
    for d, s in zip(dst, src, strict=False):
        d[...] = s


def _product_comparison(a, b):
    print("\n# h = B q' (previous displacement at shifted points), one evaluation")
    for dx in (0.5e-3, 0.25e-3, 0.125e-3):
        grid = grid_for_ellipse(a, b, dx, 1e-3, margin=1.15)
        st = make_state(grid, G, NU)
        nonsteady_step(st, F3, a, b, XI1, XI2, PHI, MU, DIST, 1e-6, 5000)
        q1, q2 = st.q1.copy(), st.q2.copy()
        r = st.rows
        t_dense = timeit(lambda: _matvec(st.Ks, q1, q2, r[0], r[1], st.jlo, st.jhi, r[0], r[1],
                                         st.jlo, st.jhi, st.h1, st.h2), repeat=200)
        Kf = kernel_fft(st.Ks)
        t_sp = timeit(lambda: fft_matvec(Kf, q1, q2), repeat=200)
        u1, _ = fft_matvec(Kf, q1, q2)
        mask = st.p > 0
        err = np.abs(u1[mask] - st.h1[mask]).max() / np.abs(st.h1[mask]).max()
        line = (f"dx={dx * 1e3:.3f} mm ({int(mask.sum())} el.): dense restricted (numba) "
                f"{t_dense * 1e6:7.1f} us | scipy.fft {t_sp * 1e6:7.1f} us (rel. diff {err:.1e})")
        import rocket_fft

        o1, o2 = np.zeros_like(q1), np.zeros_like(q2)
        args = (st.Kfs, q1, q2, r[0], r[1], st.jlo, st.jhi, r[0], r[1], st.jlo, st.jhi, st.fw,
                st.ff1, st.ff2, o1, o2)
        fft_product(*args)
        t_rf = timeit(lambda: fft_product(*args), repeat=200)
        line += f" | rocket-fft {rocket_fft.__version__} in numba {t_rf * 1e6:7.1f} us"
        print(line)


if __name__ == "__main__":
    main()
