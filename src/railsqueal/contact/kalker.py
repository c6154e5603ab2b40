"""Kalker's exact tangential contact theory on a half-space: steady, shift and non-steady.

Discretised boundary-element form of Kalker's variational theory (Kalker 1990, *Three-dimensional
elastic bodies in rolling contact*, Ch. 2 and 5; the CONTACT program used by the paper, Section
4.2, Eqs. 29–31), with piecewise-constant tractions on the fixed rectangular grid of
:mod:`railsqueal.contact.grid` and the closed-form influence coefficients of
:mod:`railsqueal.contact.influence`.

Signs (DESIGN.md §4): x1 rolling, x2 lateral, x3 into the wheel; traction ``q`` is that of the
rail on the wheel; the displacement difference u = u_wheel − u_rail = A q (A positive definite);
the material of both bodies flows with velocity −V·x1 through the contact, so the leading edge is
at x1 = +a. Creepages ξ_i = (v_wheel − v_rail)·x_i / V and spin φ (1/m) give the rigid slip

    w1 = ξ1 − φ x2,   w2 = ξ2 + φ x1.

Slip *distance* of element I over a step in which the particles move by Δ = V·dt
(Kalker 1990, §5.2; Vollebregt, CONTACT user guide, "transient rolling"):

    S_I = Δ·w_I + u_I(t) − u'(x_I + Δ, t − dt)

where u'(x_I + Δ) = Σ_J A(x_I + Δ − x_J) q'_J is the previous step's displacement of the *same
particle*, evaluated with influence coefficients at shifted observation points (exact for any Δ,
no rounding to the grid). Friction (Coulomb, bound g = μ p):

    |q_I| ≤ g_I;  S_I = 0 where |q_I| < g_I (adhesion);  q_I = −g_I S_I/|S_I| where S_I ≠ 0.

Problems:
* **shift** (Cattaneo): Δ = 0, the rigid slip is a prescribed rigid shift (δ1 − θ x2, δ2 + θ x1)
  and u' = A q' at the same points.
* **non-steady rolling**: the equation above with Δ = V dt; F3, a, b, creepages may change.
* **steady rolling**: u(t) = u(t − dt) and Δ = dx, so S_I/dx = w_I − (u(x_I + dx) − u(x_I))/dx,
  the upwind difference of Kalker's steady slip s = w − ∂u/∂x1 (the unknown appears twice).

Solver: nonlinear block Gauss–Seidel over the elements (Kalker's "KOMBI/TANG" local problem;
Vollebregt 2014, "ConvexGS"/"SteadyGS" in CONTACT): per element the 2×2 local problem with the
exact bound is solved in closed form (adhesion) or by a monotone Newton iteration for the slip
magnitude; sweeps go from the leading to the trailing edge. The transient/shift problem is the
minimisation of a strictly convex complementary energy over a product of discs, so the sweeps
converge from any start; warm starts from the previous step make them cheap.

The per-step non-steady solve :func:`nonsteady_step` is the *fast path* of the same iteration
(same element solve and order): products and scatters in a transposed layout that vectorises, an
incremental shifted product, no update for changes below 0.3 × the stopping bound, partial
sweeps over the elements still changing most, a quadratic-in-time warm start, and a stopping
test that is also relative to the step's traction increment, so that small oscillations are not
lost in the dead band of an absolute test (docs/theory/contact_kalker.md, "Fast non-steady
step", item 6). The original implementation stays
callable as :func:`nonsteady_step_reference`, the reference of tests/contact/test_kalker_fast.py.
Its full influence products are made by FFT above a size rule (:mod:`kalker_fft`), and on
patches large against their grid's transform (CG_MIN_ELEMENTS, CG_PAIR_RATIO) the sweeps give
way to an active-set Newton iteration with FFT-preconditioned conjugate gradients on the same
discrete problem
(:mod:`kalker_cg`), whose cost grows like N^1.1–1.2 instead of N^1.6–1.9
(docs/theory/contact_kalker.md, "FFT influence products", "Newton–CG iteration").

Everything that runs per step is ``@numba.njit(cache=True)`` and works on preallocated arrays held
by :class:`KalkerState` (a namedtuple of arrays, passable into user numba loops).
"""

from __future__ import annotations

import math
from collections import namedtuple

import numba
import numpy as np

from railsqueal.contact.grid import ContactGrid, fill_hertz_pressure
from railsqueal.contact.influence import fill_tangential_kernel
from railsqueal.contact.kalker_cg import CG_SLOTS, newton_cg
from railsqueal.contact.kalker_fft import fft_shape, inverse_symbol
from railsqueal.contact.kalker_fft import fft_tproduct as _fft_tproduct
from railsqueal.contact.kalker_fft import kernel_fft_into as _kernel_fft
from railsqueal.contact.kalker_local import local_solve as _local
from railsqueal.contact.types import ADHESION, OUTSIDE, SLIP, TangentialSolution

#: over-relaxation factor of the non-steady / shift sweeps (benchmarks/bench_contact.py)
SOR_OMEGA = 1.0
#: fast path: element changes below FAST_SKIP × the stopping bound are not applied
FAST_SKIP = 0.3
#: fast path warm start: order of the polynomial extrapolation in time (0, 1 or 2)
FAST_EXTRAP = 2
#: fast path partial sweeps: active threshold (× the last full sweep's largest change), stop
#: level (× tol·max|q|) and the largest number of partial sweeps between two full sweeps
FAST_ACT = 0.5
FAST_PART_TOL = 0.5
FAST_NPART = 3
#: fast path stopping test relative to the step: a sweep also has to change no traction by more
#: than FAST_TOL_INC × the largest traction increment of the step, |q − q'| (so that a small
#: oscillation is resolved to this fraction of itself instead of being lost inside tol·max|q|;
#: docs/theory/contact_kalker.md, "Stopping test relative to the step"), but never below
#: FAST_TOL_FLOOR·tol·max|q|, the level of a stationary state's drift (with the warm start's
#: extrapolation threshold _EXT_OVER_FLOOR above it, stationary states settle at one sweep per
#: step; floor and threshold equal left a partial-slip state in a limit cycle at 2.6 sweeps,
#: both at 1e-11·max|q| doubled an equilibrium run's sweeps; docs/theory/contact_kalker.md)
FAST_TOL_INC = 1e-2
FAST_TOL_FLOOR = 1e-4
#: ... and never below this × max|q| whatever the tolerance (rounding: at tol = 1e-12 the floor
#: FAST_TOL_FLOOR·tol would ask for changes below the round-off of the sums, never reached)
_FLOOR_ROUNDING = 1e-13
# indices into KalkerState.fastpar
FP_SKIP, FP_ACT, FP_PART_TOL, FP_NPART, FP_EXTRAP, FP_OMEGA, FP_ADAPT, FP_TOL_INC, \
    FP_TOL_FLOOR = range(9)
#: fast path: changes below FAST_ADAPT × the previous full sweep's largest change are not
#: applied either (0: off)
FAST_ADAPT = 0.0
#: fast path: over-relaxation of the elements in adhesion (slip elements: ω = 1)
FAST_OMEGA = 1.0
#: fast path: the warm start extrapolates in time only where the last increment exceeds this ×
#: the stopping floor (FAST_TOL_FLOOR·tol·max|q|): the extrapolation amplifies the previous
#: steps' remaining errors (up to 7× for the quadratic rule), which a stationary state's drift
#: is made of
_EXT_OVER_FLOOR = 10.0
#: steps between full recomputations of u = A q when the warm start reuses it
_REFRESH = 64
#: fast path: a full influence product (u = A q, h = K_Δ q') is made by FFT (zero-padded real
#: transforms of L1 × L2 ≥ (2n1 − 1) × (2n2 − 1) points, rocket-fft's DUCC0 inside numba) when
#: the dense product's element pairs (sources × observation points) exceed
#: FFT_PAIRS_OFFSET + FFT_PAIRS_PER_POINT × L1·L2, and by the dense restricted product
#: otherwise: the measured costs are ≈ 0.75 ns per pair against ≈ 15 µs + 13 ns per transform
#: point (benchmarks/bench_nonsteady.py --products; docs/benchmarks.md). A deterministic rule:
#: the same inputs take the same path.
FFT_PAIRS_PER_POINT = 17.0
FFT_PAIRS_OFFSET = 2.0e4
# indices into KalkerState.fftpar
FFT_MODE, FFT_SHIFT, FFT_RATIO, FFT_OFFSET, FFT_COUNT = range(5)
#: KalkerState.fftpar[FFT_MODE]: choose by size (default), always dense, always FFT
FFT_AUTO, FFT_NEVER, FFT_ALWAYS = -1.0, 0.0, 1.0
#: fast path: the transient step is solved by the active-set Newton–CG iteration on FFT
#: products (railsqueal.contact.kalker_cg) instead of the Gauss–Seidel sweeps when at least
#: CG_MIN_ELEMENTS elements are in contact and one dense product over them costs more than
#: CG_PAIR_RATIO FFT products on the grid: m² > CG_PAIR_RATIO·(FFT_PAIRS_OFFSET +
#: FFT_PAIRS_PER_POINT·L1·L2) — a Newton–CG step takes ≈ 3–5 × the products of a Gauss–Seidel
#: step's sweeps, and an FFT product costs with the whole grid, a sweep with the contact. The
#: grid series (margin 1.15) has its crossover between 304 elements (ratio 1.6: the sweeps
#: faster in two of three regimes) and 642 (ratio 4.2: Newton–CG faster in all); the seeded
#: time loop's 0.125 mm grid with margin 2.5 (ratios 0.9 and 2.0) ran 4.7 ms per step with the
#: sweeps against 14.5 ms with Newton–CG (benchmarks/bench_nonsteady.py --grid-series,
#: docs/benchmarks.md)
CG_MIN_ELEMENTS = 200
CG_PAIR_RATIO = 3.0
#: Newton iterations and CG iterations per Newton iteration of that solver
CG_MAX_NEWTON = 30
CG_MAX_CG = 400
#: its preconditioner: the inverse of the kernel's circulant by FFT (kalker_fft.inverse_symbol;
#: CG iterations independent of the grid, tests/contact/test_kalker_cg.py) or the diagonal
CG_PRECOND_FFT, CG_PRECOND_DIAGONAL = 1.0, 0.0
#: ... and its slip prediction (1: elements whose best response slips are put on their bound
#: before each Newton step, kept when the energy does not increase; 0: off)
CG_PREDICT_SLIP = 1.0
# indices into KalkerState.cgpar
CG_MODE, CG_MIN, CG_RATIO, CG_NEWTON, CG_CG, CG_PRECOND, CG_PREDICT, CG_LAST_NEWTON, \
    CG_LAST_CG, CG_LAST_PRODUCTS, CG_LAST_CHANGE, CG_FALLBACKS = range(12)
#: KalkerState.cgpar[CG_MODE]: choose by size (default), always Gauss–Seidel, always Newton–CG
CG_AUTO, CG_NEVER, CG_ALWAYS = -1.0, 0.0, 1.0

# indices into KalkerState.fpar
_DX, _DY, _G, _NU, _SHIFT = 0, 1, 2, 3, 4
# indices into KalkerState.out
OUT_F1, OUT_F2, OUT_MZ, OUT_SLIPFRAC, OUT_NCONTACT, OUT_ITER, OUT_RESID = range(7)

KalkerState = namedtuple(
    "KalkerState",
    [
        "fpar",  # float64[5]: dx, dy, G, nu, shift of Ks
        "rows",  # int64[6]: ilo, ihi (current contact rows), pilo, pihi (previous),
        #         u-valid flag, steps since the last full product u = A q
        "K0",  # (3, 2n1-1, 2n2-1) unshifted kernel A11, A12, A22
        "Ks",  # (3, 2n1-1, 2n2-1) kernel shifted by fpar[_SHIFT] along +x1
        "p",  # (n1, n2) pressure, Pa
        "g",  # (n1, n2) traction bound μ p, Pa
        "gp",  # (n1, n2) previous traction bound
        "q1", "q2",  # (n1, n2) traction on the wheel, Pa
        "u1", "u2",  # (n1, n2) u = A q on the current contact elements, m
        "qp1", "qp2",  # previous traction
        "qpp1", "qpp2",  # traction two steps back (warm-start extrapolation)
        "h1", "h2",  # previous displacement of the same particles, m
        "s1", "s2",  # slip distance (m) of the last solve
        "w1", "w2",  # rigid slip distance (m) of the last solve
        "status",  # int8 (n1, n2)
        "jlo", "jhi",  # int64 (n1,) contact columns [jlo, jhi) per row, current
        "pjlo", "pjhi",  # previous
        "cilo", "cihi",  # int64 (n2,) contact rows [cilo, cihi) per column (steady solver)
        "out",  # float64[8]: F1, F2, Mz, slip fraction, n contact, iterations, last max|dq|
        # --- fast non-steady path (appended; see nonsteady_step) ---
        "KT0",  # (3, 2n2-1, 2n1-1) K0 transposed (x1 index contiguous)
        "KTs",  # (3, 2n2-1, 2n1-1) Ks transposed
        "tpar",  # float64[2]: shift of KTs (nan: not filled), spare
        "tq1", "tq2",  # (n2, n1) traction, transposed work copy
        "tu1", "tu2",  # (n2, n1) u = A q, transposed work copy
        "th1", "th2",  # (n2, n1) h, transposed
        "qppp1", "qppp2",  # (n1, n2) traction three steps back (warm-start extrapolation)
        "act",  # int64 (n1*n2,): flat indices i*n2 + j of the active elements (partial sweeps)
        "fastpar",  # float64[7]: tuning of the fast path, FP_* indices (defaults FAST_*)
        "hq1", "hq2",  # (n1, n2) source traction of the h held in th1/th2
        "hset",  # int64 (4 + 2 n1,): valid, ilo, ihi, steps since a full product, jlo, jhi of th
        # --- FFT products of the fast path (appended; see _full_product) ---
        "Kf0",  # complex (3, L1, L2//2 + 1): rfft2 of K0 zero-padded to (L1, L2)
        "Kfs",  # complex (3, L1, L2//2 + 1): rfft2 of Ks (shift fftpar[FFT_SHIFT])
        "fw",  # (L1, L2) real work array of the transforms
        "ff1", "ff2",  # complex (L1, L2//2 + 1) work arrays
        "fftpar",  # float64[5]: mode (FFT_AUTO/NEVER/ALWAYS), shift of Kfs (nan: not filled),
        #            the size rule's pairs per transform point and offset, FFT products made
        # --- Newton–CG solver of the fast path (appended; see _cg_solve) ---
        "cgw",  # (CG_SLOTS, n1, n2) work arrays of railsqueal.contact.kalker_cg
        "Kinv",  # complex (3, L1, L2//2 + 1): the clipped inverse symbol (preconditioner)
        "cgpar",  # float64[12]: mode, min elements, pair ratio, max Newton, max CG per
        #           Newton, preconditioner, prediction, the last solve's Newton and CG
        #           iterations, products and last change, fallbacks
    ],
)


def make_state(grid: ContactGrid, G: float, nu: float) -> KalkerState:
    """Allocate the solver state for ``grid`` and combined elastic constants (G, ν).

    Use :func:`railsqueal.contact.influence.combined_constants` for two different materials.
    """
    if not (G > 0.0 and math.isfinite(G)):
        raise ValueError(f"G={G!r}: expected a positive combined shear modulus in Pa")
    if not (0.0 <= nu <= 0.5):
        raise ValueError(f"nu={nu!r}: expected Poisson's ratio in [0, 0.5]")
    n1, n2 = grid.n1, grid.n2
    L1, L2 = fft_shape(n1, n2)
    z = lambda: np.zeros((n1, n2))  # noqa: E731
    zt = lambda: np.zeros((n2, n1))  # noqa: E731
    st = KalkerState(
        fpar=np.array([grid.dx, grid.dy, G, nu, np.nan]),
        rows=np.zeros(6, dtype=np.int64),
        K0=np.empty((3, 2 * n1 - 1, 2 * n2 - 1)),
        Ks=np.empty((3, 2 * n1 - 1, 2 * n2 - 1)),
        p=z(), g=z(), gp=z(), q1=z(), q2=z(), u1=z(), u2=z(), qp1=z(), qp2=z(), qpp1=z(), qpp2=z(),
        h1=z(), h2=z(), s1=z(), s2=z(), w1=z(), w2=z(),
        status=np.zeros((n1, n2), dtype=np.int8),
        jlo=np.zeros(n1, dtype=np.int64), jhi=np.zeros(n1, dtype=np.int64),
        pjlo=np.zeros(n1, dtype=np.int64), pjhi=np.zeros(n1, dtype=np.int64),
        cilo=np.zeros(n2, dtype=np.int64), cihi=np.zeros(n2, dtype=np.int64),
        out=np.zeros(8),
        KT0=np.empty((3, 2 * n2 - 1, 2 * n1 - 1)),
        KTs=np.empty((3, 2 * n2 - 1, 2 * n1 - 1)),
        tpar=np.array([np.nan, 0.0]),
        tq1=zt(), tq2=zt(), tu1=zt(), tu2=zt(), th1=zt(), th2=zt(),
        qppp1=z(), qppp2=z(),
        act=np.zeros(n1 * n2, dtype=np.int64),
        fastpar=np.array([FAST_SKIP, FAST_ACT, FAST_PART_TOL, FAST_NPART, FAST_EXTRAP,
                          FAST_OMEGA, FAST_ADAPT, FAST_TOL_INC, FAST_TOL_FLOOR],
                         dtype=np.float64),
        hq1=z(), hq2=z(), hset=np.zeros(4 + 2 * n1, dtype=np.int64),
        Kf0=np.zeros((3, L1, L2 // 2 + 1), dtype=np.complex128),
        Kfs=np.zeros((3, L1, L2 // 2 + 1), dtype=np.complex128),
        fw=np.zeros((L1, L2)),
        ff1=np.zeros((L1, L2 // 2 + 1), dtype=np.complex128),
        ff2=np.zeros((L1, L2 // 2 + 1), dtype=np.complex128),
        fftpar=np.array([FFT_AUTO, np.nan, FFT_PAIRS_PER_POINT, FFT_PAIRS_OFFSET, 0.0]),
        cgw=np.zeros((CG_SLOTS, n1, n2)),
        Kinv=np.zeros((3, L1, L2 // 2 + 1), dtype=np.complex128),
        cgpar=np.array([CG_AUTO, CG_MIN_ELEMENTS, CG_PAIR_RATIO, CG_MAX_NEWTON, CG_MAX_CG,
                        CG_PRECOND_FFT, CG_PREDICT_SLIP, 0.0, 0.0, 0.0, 0.0, 0.0]),
    )
    fill_tangential_kernel(n1, n2, grid.dx, grid.dy, G, nu, 0.0, st.K0)
    _transpose_kernel(st.K0, st.KT0)
    _kernel_fft(st.K0, st.fw, st.Kf0)
    st.Kinv[...] = inverse_symbol(st.K0, (L1, L2))
    return st


# ----------------------------------------------------------------------------------------------
# numba kernels
# ----------------------------------------------------------------------------------------------


@numba.njit(cache=True)
def _contact_rows(p, jlo, jhi):
    """Per-row column range [jlo, jhi) of p > 0 (convex, Hertzian area); returns (ilo, ihi)."""
    n1, n2 = p.shape
    ilo = n1
    ihi = 0
    for i in range(n1):
        lo = n2
        hi = 0
        for j in range(n2):
            if p[i, j] > 0.0:
                if j < lo:
                    lo = j
                hi = j + 1
        if hi > lo:
            jlo[i] = lo
            jhi[i] = hi
            if i < ilo:
                ilo = i
            ihi = i + 1
        else:
            jlo[i] = 0
            jhi[i] = 0
    if ihi <= ilo:
        ilo = 0
        ihi = 0
    return ilo, ihi


@numba.njit(cache=True, fastmath=True)
def _matvec(K, q1, q2, silo, sihi, sjlo, sjhi, oilo, oihi, ojlo, ojhi, out1, out2):
    """out = K q at the observation rows [oilo, oihi) × [ojlo, ojhi) from the source set.

    Dense product restricted to the elements in contact, with the compact Toeplitz kernel.
    """
    n1 = q1.shape[0]
    n2 = q1.shape[1]
    for i in range(oilo, oihi):
        for j in range(ojlo[i], ojhi[i]):
            out1[i, j] = 0.0
            out2[i, j] = 0.0
    for i2 in range(silo, sihi):
        for j2 in range(sjlo[i2], sjhi[i2]):
            d1 = q1[i2, j2]
            d2 = q2[i2, j2]
            if d1 == 0.0 and d2 == 0.0:
                continue
            for i in range(oilo, oihi):
                di = i - i2 + n1 - 1
                k11 = K[0, di]
                k12 = K[1, di]
                k22 = K[2, di]
                o = n2 - 1 - j2
                for j in range(ojlo[i], ojhi[i]):
                    out1[i, j] += k11[j + o] * d1 + k12[j + o] * d2
                    out2[i, j] += k12[j + o] * d1 + k22[j + o] * d2


@numba.njit(cache=True, fastmath=True)
def _scatter(K, d1, d2, i0, j0, ilo, ihi, jlo, jhi, u1, u2):
    """u += K(· − (i0, j0)) d on the contact rows (one element's change)."""
    n1 = u1.shape[0]
    n2 = u1.shape[1]
    o = n2 - 1 - j0
    for i in range(ilo, ihi):
        di = i - i0 + n1 - 1
        for j in range(jlo[i], jhi[i]):
            k11 = K[0, di, j + o]
            k12 = K[1, di, j + o]
            k22 = K[2, di, j + o]
            u1[i, j] += k11 * d1 + k12 * d2
            u2[i, j] += k12 * d1 + k22 * d2


@numba.njit(cache=True)
def _gs_transient(K0, g, ilo, ihi, jlo, jhi, w1, w2, h1, h2, q1, q2, u1, u2, s1, s2,
                  status, tol, maxit, omega):
    """Block (projected SOR) Gauss–Seidel for S = w + A q − h (shift / non-steady).

    u = A q on entry. ``omega``: over-relaxation of the element update, projected back onto the
    disc |q| ≤ g (convergent for 0 < ω < 2 on this convex problem; ω = 1 is plain
    Gauss–Seidel). Stops when a sweep changes no traction by more than tol·max|q|.
    Returns (sweeps, last max |Δq|).
    """
    n1 = q1.shape[0]
    n2 = q1.shape[1]
    a11 = K0[0, n1 - 1, n2 - 1]
    a22 = K0[2, n1 - 1, n2 - 1]
    gmax = 0.0
    for i in range(ilo, ihi):
        for j in range(jlo[i], jhi[i]):
            if g[i, j] > gmax:
                gmax = g[i, j]
    it = 0
    dmax = 0.0
    while it < maxit:
        it += 1
        dmax = 0.0
        qmax = 0.0
        for i in range(ihi - 1, ilo - 1, -1):  # leading edge (+x1) first
            for j in range(jlo[i], jhi[i]):
                r1 = w1[i, j] - h1[i, j] + u1[i, j] - a11 * q1[i, j]
                r2 = w2[i, j] - h2[i, j] + u2[i, j] - a22 * q2[i, j]
                n1v, n2v, sa, sb, slip = _local(r1, r2, a11, a22, g[i, j])
                s1[i, j] = sa
                s2[i, j] = sb
                status[i, j] = SLIP if slip else ADHESION
                if omega != 1.0:
                    n1v = q1[i, j] + omega * (n1v - q1[i, j])
                    n2v = q2[i, j] + omega * (n2v - q2[i, j])
                    tn = math.sqrt(n1v * n1v + n2v * n2v)
                    if tn > g[i, j]:
                        n1v *= g[i, j] / tn
                        n2v *= g[i, j] / tn
                d1 = n1v - q1[i, j]
                d2 = n2v - q2[i, j]
                ad = max(abs(d1), abs(d2))
                if ad > dmax:
                    dmax = ad
                qn = max(abs(n1v), abs(n2v))
                if qn > qmax:
                    qmax = qn
                if ad > 0.0:
                    q1[i, j] = n1v
                    q2[i, j] = n2v
                    _scatter(K0, d1, d2, i, j, ilo, ihi, jlo, jhi, u1, u2)
        if dmax <= tol * max(qmax, 1e-6 * gmax):
            break
    return it, dmax


@numba.njit(cache=True)
def _gs_steady(K0, g, ilo, ihi, jlo, jhi, cilo, w1, w2, q1, q2, d1a, d2a, s1, s2, status,
               tol, maxit, lead_first):
    """Gauss–Seidel for the steady problem S = dx·w + (A − B) q, B = A shifted by dx.

    (A − B) q = A z with z = q − T q (T: upstream neighbour) on the contact plus one row
    behind its trailing edge, so the steady displacement is a *difference* field. An update of
    element I by Δ is applied as a column shift: q of I and of all elements downstream of I in
    its column change by Δ, i.e. z_I += Δ and z_trail −= Δ (trail: the element behind the
    column's trailing edge). The local coefficient is then A(0) − A(x_I − x_trail), positive,
    instead of the tiny A(0) − A(dx) on which point Gauss–Seidel diverges. ``d`` = (A − B) q on
    entry. Sweep order: leading edge first (``lead_first``) suits slip-dominated patches
    (downstream elements are processed after the column shift that moved them); trailing edge
    first suits adhesion-dominated ones: for the linear (full adhesion) problem the spectral
    radius of this z-Gauss–Seidel is 0.5–0.6 trailing-first but ≈ 3 leading-first on the
    paper's grid (dense matrices, benchmarks/bench_contact.py). Returns −sweeps on divergence.
    """
    n1 = q1.shape[0]
    n2 = q1.shape[1]
    gmax = 0.0
    for i in range(ilo, ihi):
        for j in range(jlo[i], jhi[i]):
            if g[i, j] > gmax:
                gmax = g[i, j]
    it = 0
    dmax = 0.0
    dref = 0.0
    while it < maxit:
        it += 1
        dmax = 0.0
        qmax = 0.0
        for k in range(ihi - ilo):
            i = ihi - 1 - k if lead_first else ilo + k
            for j in range(jlo[i], jhi[i]):
                it0 = cilo[j] - 1
                k11 = K0[0, n1 - 1, n2 - 1] - K0[0, i - it0 + n1 - 1, n2 - 1]
                k22 = K0[2, n1 - 1, n2 - 1] - K0[2, i - it0 + n1 - 1, n2 - 1]
                r1 = w1[i, j] + d1a[i, j] - k11 * q1[i, j]
                r2 = w2[i, j] + d2a[i, j] - k22 * q2[i, j]
                n1v, n2v, sa, sb, slip = _local(r1, r2, k11, k22, g[i, j])
                s1[i, j] = sa
                s2[i, j] = sb
                status[i, j] = SLIP if slip else ADHESION
                e1 = n1v - q1[i, j]
                e2 = n2v - q2[i, j]
                ad = max(abs(e1), abs(e2))
                if ad > dmax:
                    dmax = ad
                qn = max(abs(n1v), abs(n2v))
                if qn > qmax:
                    qmax = qn
                if ad > 0.0:
                    for i2 in range(cilo[j], i + 1):
                        q1[i2, j] += e1
                        q2[i2, j] += e2
                    _scatter(K0, e1, e2, i, j, ilo, ihi, jlo, jhi, d1a, d2a)
                    _scatter(K0, -e1, -e2, it0, j, ilo, ihi, jlo, jhi, d1a, d2a)
        if dmax <= tol * max(qmax, 1e-6 * gmax):
            break
        if not dmax < 10.0 * gmax:  # diverging (or NaN): let the caller switch method
            return -it, dmax
        # stalled: a sweep order that has not halved its change over 50 sweeps (rate > 0.986)
        # would not reach tol within the caller's budget (limit cycles of the lead-first
        # order at moderate spin, see steady_solve); give up early
        if it % 50 == 0:
            if it >= 100 and dmax > 0.5 * dref:
                return -it, dmax
            dref = dmax
    return it, dmax


@numba.njit(cache=True)
def _rigid_slip(n1, n2, dx, dy, c1, c2, rot, scale, ilo, ihi, jlo, jhi, w1, w2):
    """w = scale·(c1 − rot·x2, c2 + rot·x1) on the contact elements."""
    for i in range(ilo, ihi):
        x = (i - 0.5 * (n1 - 1)) * dx
        for j in range(jlo[i], jhi[i]):
            y = (j - 0.5 * (n2 - 1)) * dy
            w1[i, j] = scale * (c1 - rot * y)
            w2[i, j] = scale * (c2 + rot * x)


@numba.njit(cache=True)
def _totals(st, scale_slip):
    """Forces, moment, slip fraction into st.out; zero outside; slip distance → slip/scale."""
    n1, n2 = st.q1.shape
    dx = st.fpar[_DX]
    dy = st.fpar[_DY]
    ilo = st.rows[0]
    ihi = st.rows[1]
    F1 = 0.0
    F2 = 0.0
    Mz = 0.0
    nin = 0
    nslip = 0
    for i in range(n1):
        x = (i - 0.5 * (n1 - 1)) * dx
        inside_row = ilo <= i < ihi
        for j in range(n2):
            if inside_row and st.jlo[i] <= j < st.jhi[i]:
                y = (j - 0.5 * (n2 - 1)) * dy
                F1 += st.q1[i, j]
                F2 += st.q2[i, j]
                Mz += x * st.q2[i, j] - y * st.q1[i, j]
                nin += 1
                if st.status[i, j] == SLIP:
                    nslip += 1
                st.s1[i, j] *= scale_slip
                st.s2[i, j] *= scale_slip
            else:
                st.q1[i, j] = 0.0
                st.q2[i, j] = 0.0
                st.u1[i, j] = 0.0
                st.u2[i, j] = 0.0
                st.s1[i, j] = 0.0
                st.s2[i, j] = 0.0
                st.status[i, j] = OUTSIDE
    dA = dx * dy
    st.out[OUT_F1] = F1 * dA
    st.out[OUT_F2] = F2 * dA
    st.out[OUT_MZ] = Mz * dA
    st.out[OUT_SLIPFRAC] = nslip / nin if nin > 0 else 0.0
    st.out[OUT_NCONTACT] = nin


@numba.njit(cache=True)
def _set_pressure(st, F3, a, b, mu):
    n1, n2 = st.p.shape
    fill_hertz_pressure(n1, n2, st.fpar[_DX], st.fpar[_DY], a, b, F3, st.p)
    ilo, ihi = _contact_rows(st.p, st.jlo, st.jhi)
    st.rows[0] = ilo
    st.rows[1] = ihi
    for i in range(n1):
        for j in range(n2):
            st.g[i, j] = mu * st.p[i, j]
    # the contact area must not touch the grid boundary rows/columns: the grid is too small
    # if it does (reported as a negative element count, see nonsteady_step)
    clipped = False
    if ihi > ilo:
        if ilo == 0 or ihi == n1:
            clipped = True
        for i in range(ilo, ihi):
            if st.jlo[i] == 0 or st.jhi[i] == n2:
                if st.jhi[i] > st.jlo[i]:
                    clipped = True
    return clipped


@numba.njit(cache=True)
def _warm_scan(st, ilo, ihi):
    """For the warm start of both non-steady solvers: whether the contact set is that of the
    previous step (and u = A q' is valid), the largest extrapolation increment |q' − q''| over
    the elements in contact in both previous steps, and max|q'|."""
    same_set = (st.rows[4] == 1 and st.rows[0] == st.rows[2] and st.rows[1] == st.rows[3])
    dext = 0.0
    qmax = 0.0
    for i in range(ilo, ihi):
        if st.jlo[i] != st.pjlo[i] or st.jhi[i] != st.pjhi[i]:
            same_set = False
        for j in range(st.jlo[i], st.jhi[i]):
            qmax = max(qmax, abs(st.qp1[i, j]), abs(st.qp2[i, j]))
            if st.qpp1[i, j] != 0.0 or st.qpp2[i, j] != 0.0:
                dext = max(dext, abs(st.qp1[i, j] - st.qpp1[i, j]),
                           abs(st.qp2[i, j] - st.qpp2[i, j]))
    return same_set, dext, qmax


@numba.njit(cache=True)
def _transient_core(st, c1, c2, rot, rigid_scale, tol, maxit, extrapolate):
    """Shared part of the shift and non-steady steps once h = u'(shifted) is in st.h."""
    n1, n2 = st.p.shape
    ilo = st.rows[0]
    ihi = st.rows[1]
    # warm start: previous traction linearly extrapolated in time (q' + (q' − q'')) where the
    # element was in contact in both previous steps, else q'; clipped to the new bound; zero
    # outside the new contact. The inputs vary smoothly at dt = 5 µs, so the extrapolation
    # removes most of the per-step change (benchmarks/bench_contact.py). If the extrapolation
    # increment is below 10·tol·max|q| it is not applied; then, if the contact set and all
    # start values are unchanged, u = A q' from the last solve is reused (no product; a full
    # product is still made every _REFRESH steps against rounding drift).
    same_set, dext, qmax = _warm_scan(st, ilo, ihi)
    use_ext = extrapolate and dext > 10.0 * tol * qmax
    changed = False
    for i in range(n1):
        for j in range(n2):
            if ilo <= i < ihi and st.jlo[i] <= j < st.jhi[i]:
                t1 = st.qp1[i, j]
                t2 = st.qp2[i, j]
                if use_ext and (t1 != 0.0 or t2 != 0.0) and (
                        st.qpp1[i, j] != 0.0 or st.qpp2[i, j] != 0.0):
                    t1 += t1 - st.qpp1[i, j]
                    t2 += t2 - st.qpp2[i, j]
                gg = st.g[i, j]
                tn = math.sqrt(t1 * t1 + t2 * t2)
                if tn > gg * (1.0 + 1e-12):  # not for rounding-level excess (keeps u reusable)
                    t1 *= gg / tn
                    t2 *= gg / tn
                if t1 != st.qp1[i, j] or t2 != st.qp2[i, j]:
                    changed = True
                st.q1[i, j] = t1
                st.q2[i, j] = t2
            else:
                st.q1[i, j] = 0.0
                st.q2[i, j] = 0.0
    if same_set and not changed and st.rows[5] < _REFRESH:
        st.rows[5] += 1
    else:
        _matvec(st.K0, st.q1, st.q2, ilo, ihi, st.jlo, st.jhi, ilo, ihi, st.jlo, st.jhi,
                st.u1, st.u2)
        st.rows[5] = 0
    # rigid slip distance into s (used as w), then solve
    _rigid_slip(n1, n2, st.fpar[_DX], st.fpar[_DY], c1, c2, rot, rigid_scale, ilo, ihi,
                st.jlo, st.jhi, st.w1, st.w2)
    it, dmax = _gs_transient(st.K0, st.g, ilo, ihi, st.jlo, st.jhi, st.w1, st.w2, st.h1, st.h2,
                             st.q1, st.q2, st.u1, st.u2, st.s1, st.s2, st.status, tol, maxit,
                             SOR_OMEGA)
    st.rows[4] = 1  # u = A q on the current contact
    return it, dmax


@numba.njit(cache=True)
def _save_previous(st):
    n1 = st.q1.shape[0]
    for i in range(n1):
        st.pjlo[i] = st.jlo[i]
        st.pjhi[i] = st.jhi[i]
    st.rows[2] = st.rows[0]
    st.rows[3] = st.rows[1]
    st.qppp1[:, :] = st.qpp1
    st.qppp2[:, :] = st.qpp2
    st.qpp1[:, :] = st.qp1
    st.qpp2[:, :] = st.qp2
    st.qp1[:, :] = st.q1
    st.qp2[:, :] = st.q2
    st.gp[:, :] = st.g


@numba.njit(cache=True)
def _finish(st, it, dmax, clipped, converged):
    """Record the sweep count and last change; the return code of the solvers: the sweep count,
    -2 when the contact reaches the grid boundary, -1 when not converged."""
    st.out[OUT_ITER] = it
    st.out[OUT_RESID] = dmax
    if clipped:
        return -2
    if not converged:
        return -1
    return it


@numba.njit(cache=True)
def nonsteady_step_reference(st, F3, a, b, xi1, xi2, phi, mu, distance, tol, maxit):
    """Reference implementation of :func:`nonsteady_step` (the validated Gauss–Seidel solver
    with the dense restricted products in the row layout), kept for the tests and benchmarks.

    One non-steady rolling step (numba-callable, allocation-free).

    The particles move by ``distance`` = V·dt (m, > 0) along −x1 since the previous call; the
    previous traction is in ``st.q1/q2`` on entry (zero for a fresh start). F3 (N), semi-axes a
    (rolling), b (lateral) (m), creepages ξ1, ξ2 (−), spin φ (1/m) and μ are those of this step;
    F3 ≤ 0 means no contact. Results: ``st.q1/q2`` (traction on the wheel), ``st.s1/s2`` (slip
    velocity / V), ``st.status``, ``st.out`` (F1, F2, Mz, slip fraction, elements in contact,
    sweeps, last max|Δq|). Returns the number of sweeps; −1 if not converged in ``maxit``,
    −2 if the contact area touches the grid boundary (grid too small; forces still computed).
    """
    n1, n2 = st.p.shape
    _save_previous(st)
    clipped = _set_pressure(st, F3, a, b, mu)
    if distance != st.fpar[_SHIFT]:
        fill_tangential_kernel(n1, n2, st.fpar[_DX], st.fpar[_DY], st.fpar[_G], st.fpar[_NU],
                               distance, st.Ks)
        st.fpar[_SHIFT] = distance
    ilo = st.rows[0]
    ihi = st.rows[1]
    _matvec(st.Ks, st.qp1, st.qp2, st.rows[2], st.rows[3], st.pjlo, st.pjhi, ilo, ihi,
            st.jlo, st.jhi, st.h1, st.h2)
    it, dmax = _transient_core(st, xi1, xi2, phi, distance, tol, maxit, True)
    _totals(st, 1.0 / distance)
    return _finish(st, it, dmax, clipped, it < maxit)


# ----------------------------------------------------------------------------------------------
# fast non-steady path (default behind nonsteady_step)
# ----------------------------------------------------------------------------------------------


@numba.njit(cache=True)
def _transpose_kernel(K, KT):
    """KT[c, dj, di] = K[c, di, dj] (x1 index contiguous for the vectorised scatter)."""
    for c in range(3):
        for a in range(K.shape[1]):
            for b in range(K.shape[2]):
                KT[c, b, a] = K[c, a, b]


@numba.njit(cache=True)
def _col_ranges(ilo, ihi, jlo, jhi, cilo, cihi):
    """Per-column row range [cilo, cihi) of the contact (convex); returns (jmin, jmax)."""
    n2 = cilo.shape[0]
    for j in range(n2):
        cilo[j] = 0
        cihi[j] = 0
    jmin = n2
    jmax = 0
    for i in range(ilo, ihi):
        for j in range(jlo[i], jhi[i]):
            if cihi[j] == 0:
                cilo[j] = i
            cihi[j] = i + 1
            if j < jmin:
                jmin = j
            if j + 1 > jmax:
                jmax = j + 1
    if jmax <= jmin:
        jmin = 0
        jmax = 0
    return jmin, jmax


@numba.njit(cache=True, fastmath=True, boundscheck=False)
def _tscatter(KT, d1, d2, i0, j0, jmin, jmax, cilo, cihi, tu1, tu2):
    """tu += K(· − (i0, j0)) d on the contact, transposed layout: the inner loop runs along
    x1 (contiguous in both tu and KT, ~2a/dx long) and vectorises. The indices are unsigned
    so that numba emits no negative-index wrap-around, which otherwise keeps LLVM from
    vectorising (measured 6 → 1.1 ns per element pair)."""
    n2 = tu1.shape[0]
    n1 = tu1.shape[1]
    uo = numba.uint64(n1 - 1 - i0)
    for j in range(jmin, jmax):
        uj = numba.uint64(j)
        dj = numba.uint64(j - j0 + n2 - 1)
        k11 = KT[0, dj]
        k12 = KT[1, dj]
        k22 = KT[2, dj]
        v1 = tu1[uj]
        v2 = tu2[uj]
        for i in range(numba.uint64(cilo[j]), numba.uint64(cihi[j])):
            a = k11[i + uo]
            b = k12[i + uo]
            c = k22[i + uo]
            v1[i] += a * d1 + b * d2
            v2[i] += b * d1 + c * d2


@numba.njit(cache=True)
def _tproduct(KT, q1, q2, silo, sihi, sjlo, sjhi, jmin, jmax, cilo, cihi, tu1, tu2):
    """tu = K q (q in the row layout on the source rows) on the contact columns, transposed.

    Same summation order as :func:`_matvec` (sources outer, in row order)."""
    for j in range(jmin, jmax):
        for i in range(cilo[j], cihi[j]):
            tu1[j, i] = 0.0
            tu2[j, i] = 0.0
    for i2 in range(silo, sihi):
        for j2 in range(sjlo[i2], sjhi[i2]):
            d1 = q1[i2, j2]
            d2 = q2[i2, j2]
            if d1 == 0.0 and d2 == 0.0:
                continue
            _tscatter(KT, d1, d2, i2, j2, jmin, jmax, cilo, cihi, tu1, tu2)


@numba.njit(cache=True)
def _count_sources(ilo, ihi, jlo, jhi):
    m = 0
    for i in range(ilo, ihi):
        if jhi[i] > jlo[i]:
            m += jhi[i] - jlo[i]
    return m


@numba.njit(cache=True)
def _fft_cost_pairs(st):
    """The cost of one FFT product on the state's transform grid, in dense element pairs
    (FFT_PAIRS_OFFSET + FFT_PAIRS_PER_POINT·L1·L2)."""
    return st.fftpar[FFT_OFFSET] + st.fftpar[FFT_RATIO] * st.fw.shape[0] * st.fw.shape[1]


@numba.njit(cache=True)
def _fft_wins(st, pairs):
    """Whether a product of ``pairs`` element pairs is made by FFT (KalkerState.fftpar)."""
    mode = st.fftpar[FFT_MODE]
    if mode == FFT_NEVER:
        return False
    if mode == FFT_ALWAYS:
        return True
    return pairs > _fft_cost_pairs(st)


@numba.njit(cache=True)
def _full_product(st, ilo, ihi, jmin, jmax):
    """tu = A q (st.q1/q2 on the current contact) on the current contact, transposed: by FFT or
    by the dense restricted product, whichever the size rule takes."""
    m = _count_sources(ilo, ihi, st.jlo, st.jhi)
    if _fft_wins(st, m * m):
        _fft_tproduct(st.Kf0, st.q1, st.q2, ilo, ihi, st.jlo, st.jhi, jmin, jmax, st.cilo,
                      st.cihi, st.fw, st.ff1, st.ff2, st.tu1, st.tu2)
        st.fftpar[FFT_COUNT] += 1.0
    else:
        _tproduct(st.KT0, st.q1, st.q2, ilo, ihi, st.jlo, st.jhi, jmin, jmax, st.cilo,
                  st.cihi, st.tu1, st.tu2)


@numba.njit(cache=True)
def _relax(KT0, a11, a22, g, i, j, jmin, jmax, cilo, cihi, w1, w2, th1, th2, tq1, tq2, tu1,
           tu2, s1, s2, status, skip, omega):
    """Element (i, j) of a Gauss–Seidel sweep: exact local solve, scatter of its change when
    the change exceeds ``skip``. Returns (max-norm of the change, max-norm of the traction)."""
    q1o = tq1[j, i]
    q2o = tq2[j, i]
    r1 = w1[i, j] - th1[j, i] + tu1[j, i] - a11 * q1o
    r2 = w2[i, j] - th2[j, i] + tu2[j, i] - a22 * q2o
    n1v, n2v, sa, sb, slip = _local(r1, r2, a11, a22, g[i, j])
    s1[i, j] = sa
    s2[i, j] = sb
    status[i, j] = SLIP if slip else ADHESION
    if omega != 1.0 and not slip:
        n1v = q1o + omega * (n1v - q1o)
        n2v = q2o + omega * (n2v - q2o)
        tn = math.sqrt(n1v * n1v + n2v * n2v)
        if tn > g[i, j]:
            n1v *= g[i, j] / tn
            n2v *= g[i, j] / tn
    d1 = n1v - q1o
    d2 = n2v - q2o
    ad = max(abs(d1), abs(d2))
    if ad > skip:
        tq1[j, i] = n1v
        tq2[j, i] = n2v
        _tscatter(KT0, d1, d2, i, j, jmin, jmax, cilo, cihi, tu1, tu2)
    return ad, max(abs(n1v), abs(n2v))


@numba.njit(cache=True)
def _stop_floor(fp, tol):
    """The fast step's stopping floor relative to max|q|: FAST_TOL_FLOOR·tol, never below the
    round-off of the sums (_FLOOR_ROUNDING); the warm start's extrapolation threshold is
    _EXT_OVER_FLOOR times it."""
    return max(fp[FP_TOL_FLOOR] * tol, _FLOOR_ROUNDING)


@numba.njit(cache=True)
def _gs_fast(KT0, g, ilo, ihi, jlo, jhi, jmin, jmax, cilo, cihi, w1, w2, th1, th2, tq1, tq2,
             tu1, tu2, s1, s2, status, act, qp1, qp2, tol, maxit, work, fp):
    """Block Gauss–Seidel of :func:`_gs_transient` (same order, same local solve) on the
    transposed work arrays with the vectorised scatter, plus *partial sweeps*: after a full
    sweep that did not converge, the elements whose change exceeded FAST_ACT × the sweep's
    largest change are relaxed again on their own (same order) until their largest change
    falls below FAST_PART_TOL·tol·max|q| or FAST_NPART partial sweeps; then the next full
    sweep. Every partial sweep is block coordinate descent on the same strictly convex energy,
    so the convergence of the full sweeps is kept; only full sweeps are tested for the stop:
    no traction changed by more than ref = min(tol·Q, max(FAST_TOL_INC·Δ, FAST_TOL_FLOOR·tol·Q)),
    Q = max(max|q|, 1e-6 max g), Δ = max|q − q'| the largest increment of the step so far
    (q' = ``qp1/qp2``, the previous step's traction, row layout). The first term is the
    reference's test; the second makes the stop relative to the step, so that an increment
    smaller than tol·Q is resolved to FAST_TOL_INC of itself instead of falling inside the
    dead band of an absolute test (docs/theory/contact_kalker.md, "Stopping test relative to
    the step"). The first sweep skips changes below FAST_SKIP times the same bound with Δ from
    the warm start.

    Returns (full sweeps, last max|Δq|); ``work[0]`` receives the element updates of the
    partial sweeps divided by the number of contact elements (their cost in sweeps)."""
    n2 = tq1.shape[0]
    n1 = tq1.shape[1]
    a11 = KT0[0, n2 - 1, n1 - 1]
    a22 = KT0[2, n2 - 1, n1 - 1]
    gmax = 0.0
    m = 0
    for i in range(ilo, ihi):
        m += jhi[i] - jlo[i]
        for j in range(jlo[i], jhi[i]):
            if g[i, j] > gmax:
                gmax = g[i, j]
    it = 0
    dmax = 0.0
    qmax0 = 0.0
    inc0 = 0.0
    for i in range(ilo, ihi):
        for j in range(jlo[i], jhi[i]):
            qmax0 = max(qmax0, abs(tq1[j, i]), abs(tq2[j, i]))
            inc0 = max(inc0, abs(tq1[j, i] - qp1[i, j]), abs(tq2[j, i] - qp2[i, j]))
    tol_inc = fp[FP_TOL_INC]
    floor = _stop_floor(fp, tol)
    # changes below FAST_SKIP × the stopping bound are not applied (nor scattered), also in the
    # first sweep (the warm start is often exact to far better than tol in most elements)
    qref = max(qmax0, 1e-6 * gmax)
    skip = fp[FP_SKIP] * min(tol * qref, max(tol_inc * inc0, floor * qref))
    nupd = 0
    npart = int(fp[FP_NPART])
    omega = fp[FP_OMEGA]
    while it < maxit:
        it += 1
        dmax = 0.0
        qmax = 0.0
        inc = 0.0
        for i in range(ihi - 1, ilo - 1, -1):  # leading edge (+x1) first
            for j in range(jlo[i], jhi[i]):
                ad, qn = _relax(KT0, a11, a22, g, i, j, jmin, jmax, cilo, cihi, w1, w2, th1,
                                th2, tq1, tq2, tu1, tu2, s1, s2, status, skip, omega)
                if ad > dmax:
                    dmax = ad
                if qn > qmax:
                    qmax = qn
                inc = max(inc, abs(tq1[j, i] - qp1[i, j]), abs(tq2[j, i] - qp2[i, j]))
        qref = max(qmax, 1e-6 * gmax)
        ref = min(tol * qref, max(tol_inc * inc, floor * qref))
        skip = max(fp[FP_SKIP] * ref, fp[FP_ADAPT] * dmax)
        if dmax <= ref or it >= maxit:
            break
        if npart > 0:
            # active set: elements that changed by more than FAST_ACT·dmax in this sweep
            # (their residual is recomputed: one more local solve without update)
            thr = fp[FP_ACT] * dmax
            na = _collect(KT0, a11, a22, g, ilo, ihi, jlo, jhi, w1, w2, th1, th2, tq1, tq2,
                          tu1, tu2, thr, act)
            if na > 0 and na < m:
                for _ in range(npart):
                    pmax = 0.0
                    for k in range(na):
                        i = act[k] // n2
                        j = act[k] - i * n2
                        ad, qn = _relax(KT0, a11, a22, g, i, j, jmin, jmax, cilo, cihi, w1,
                                        w2, th1, th2, tq1, tq2, tu1, tu2, s1, s2, status,
                                        skip, omega)
                        if ad > pmax:
                            pmax = ad
                    nupd += na
                    if pmax <= fp[FP_PART_TOL] * ref:
                        break
    work[0] = nupd / m if m > 0 else 0.0
    return it, dmax


@numba.njit(cache=True)
def _collect(KT0, a11, a22, g, ilo, ihi, jlo, jhi, w1, w2, th1, th2, tq1, tq2, tu1, tu2, thr,
             act):
    """Flat indices (sweep order) of the elements whose local solve would change them by more
    than ``thr`` now; returns their number."""
    n2 = tq1.shape[0]
    na = 0
    for i in range(ihi - 1, ilo - 1, -1):
        for j in range(jlo[i], jhi[i]):
            q1o = tq1[j, i]
            q2o = tq2[j, i]
            r1 = w1[i, j] - th1[j, i] + tu1[j, i] - a11 * q1o
            r2 = w2[i, j] - th2[j, i] + tu2[j, i] - a22 * q2o
            n1v, n2v, sa, sb, slip = _local(r1, r2, a11, a22, g[i, j])
            if max(abs(n1v - q1o), abs(n2v - q2o)) > thr:
                act[na] = i * n2 + j
                na += 1
    return na


@numba.njit(cache=True)
def _shifted_kernel(st, n1, n2, distance):
    """The kernel of the shifted observation points (and its transpose) for ``distance``."""
    if distance != st.fpar[_SHIFT]:
        fill_tangential_kernel(n1, n2, st.fpar[_DX], st.fpar[_DY], st.fpar[_G], st.fpar[_NU],
                               distance, st.Ks)
        st.fpar[_SHIFT] = distance
    if st.tpar[0] != st.fpar[_SHIFT]:
        _transpose_kernel(st.Ks, st.KTs)
        st.tpar[0] = st.fpar[_SHIFT]
        st.hset[0] = 0


@numba.njit(cache=True)
def _shifted_kernel_fft(st):
    """Kfs = rfft2 of the shifted kernel, when it is not that of the current shift."""
    if st.fftpar[FFT_SHIFT] != st.fpar[_SHIFT]:
        _kernel_fft(st.Ks, st.fw, st.Kfs)
        st.fftpar[FFT_SHIFT] = st.fpar[_SHIFT]


@numba.njit(cache=True)
def _fast_solve(st, n1, n2, xi1, xi2, phi, distance, tol, maxit, ilo, ihi, jmin, jmax):
    """The fast path's Gauss–Seidel from the start traction in st.tq/tu (transposed), the
    solution copied back to the row layout; returns (sweeps, last change)."""
    _rigid_slip(n1, n2, st.fpar[_DX], st.fpar[_DY], xi1, xi2, phi, distance, ilo, ihi,
                st.jlo, st.jhi, st.w1, st.w2)
    it, dmax = _gs_fast(st.KT0, st.g, ilo, ihi, st.jlo, st.jhi, jmin, jmax, st.cilo, st.cihi,
                        st.w1, st.w2, st.th1, st.th2, st.tq1, st.tq2, st.tu1, st.tu2, st.s1,
                        st.s2, st.status, st.act, st.qp1, st.qp2, tol, maxit, st.tpar[1:],
                        st.fastpar)
    for i in range(ilo, ihi):
        for j in range(st.jlo[i], st.jhi[i]):
            st.q1[i, j] = st.tq1[j, i]
            st.q2[i, j] = st.tq2[j, i]
            st.u1[i, j] = st.tu1[j, i]
            st.u2[i, j] = st.tu2[j, i]
            st.h1[i, j] = st.th1[j, i]
            st.h2[i, j] = st.th2[j, i]
    return it, dmax


@numba.njit(cache=True)
def _cg_wins(st, ilo, ihi):
    """Whether the fast path's step is solved by Newton–CG (KalkerState.cgpar)."""
    mode = st.cgpar[CG_MODE]
    if mode == CG_NEVER:
        return False
    if mode == CG_ALWAYS:
        return ihi > ilo
    m = _count_sources(ilo, ihi, st.jlo, st.jhi)
    if m < st.cgpar[CG_MIN]:
        return False
    return m * m > st.cgpar[CG_RATIO] * _fft_cost_pairs(st)


@numba.njit(cache=True)
def _cg_solve(st, n1, n2, xi1, xi2, phi, distance, tol, maxit, ilo, ihi, jmin, jmax):
    """The fast step by the Newton–CG iteration from the warm start in st.q1/q2 (h in the
    transposed th): rigid slip, h in the row layout, :func:`kalker_cg.newton_cg`; if it does
    not converge within its budget, the Gauss–Seidel sweeps of :func:`_fast_solve` from where
    it stopped (counted in cgpar[CG_FALLBACKS]). Returns (influence products + sweeps, last
    change, converged)."""
    _rigid_slip(n1, n2, st.fpar[_DX], st.fpar[_DY], xi1, xi2, phi, distance, ilo, ihi,
                st.jlo, st.jhi, st.w1, st.w2)
    for i in range(ilo, ihi):
        for j in range(st.jlo[i], st.jhi[i]):
            st.h1[i, j] = st.th1[j, i]
            st.h2[i, j] = st.th2[j, i]
    a11 = st.K0[0, n1 - 1, n2 - 1]
    a22 = st.K0[2, n1 - 1, n2 - 1]
    fp = st.fastpar
    fft_pre = st.cgpar[CG_PRECOND] == CG_PRECOND_FFT
    ok = newton_cg(st.Kf0, st.Kinv, fft_pre, a11, a22, ilo, ihi, st.jlo, st.jhi, st.fw, st.ff1,
                   st.ff2, st.w1, st.w2, st.h1, st.h2, st.g, st.q1, st.q2, st.u1, st.u2,
                   st.qp1, st.qp2, st.s1, st.s2, st.status, st.cgw, tol, fp[FP_TOL_INC],
                   _stop_floor(fp, tol), int(st.cgpar[CG_NEWTON]), int(st.cgpar[CG_CG]),
                   st.cgpar[CG_PREDICT] != 0.0, st.cgpar[CG_LAST_NEWTON:])
    st.fftpar[FFT_COUNT] += st.cgpar[CG_LAST_PRODUCTS]
    work = int(st.cgpar[CG_LAST_PRODUCTS])
    dmax = st.cgpar[CG_LAST_CHANGE]
    if ok:
        return work, dmax, True
    # the sweeps continue on the transposed work copies (each step rebuilds them otherwise)
    st.cgpar[CG_FALLBACKS] += 1.0
    for i in range(n1):
        for j in range(n2):
            st.tq1[j, i] = st.q1[i, j]
            st.tq2[j, i] = st.q2[i, j]
    for i in range(ilo, ihi):
        for j in range(st.jlo[i], st.jhi[i]):
            st.tu1[j, i] = st.u1[i, j]
            st.tu2[j, i] = st.u2[i, j]
    it, dmax = _fast_solve(st, n1, n2, xi1, xi2, phi, distance, tol, maxit, ilo, ihi, jmin,
                           jmax)
    return work + it, dmax, it < maxit


@numba.njit(cache=True)
def _prepare_step(st, F3, a, b, mu, distance):
    """Pressure, bound and contact of this step, the shifted kernel and h = K_Δ q' (previous
    traction, previous contact) at the current contact. Returns (clipped, ilo, ihi, jmin,
    jmax)."""
    n1, n2 = st.p.shape
    clipped = _set_pressure(st, F3, a, b, mu)
    _shifted_kernel(st, n1, n2, distance)
    ilo = st.rows[0]
    ihi = st.rows[1]
    jmin, jmax = _col_ranges(ilo, ihi, st.jlo, st.jhi, st.cilo, st.cihi)
    _shifted_product(st, jmin, jmax)
    return clipped, ilo, ihi, jmin, jmax


@numba.njit(cache=True)
def _solve_step(st, xi1, xi2, phi, distance, tol, maxit, ilo, ihi, jmin, jmax, clipped,
                reuse):
    """The fast step from the start traction in st.q1/q2: Newton–CG where :func:`_cg_wins`,
    else the Gauss–Seidel sweeps on the transposed copies (u = A q reused when ``reuse``, else
    a full product); then u-valid flag, totals and return code."""
    n1, n2 = st.p.shape
    if _cg_wins(st, ilo, ihi):
        it, dmax, ok = _cg_solve(st, n1, n2, xi1, xi2, phi, distance, tol, maxit, ilo, ihi,
                                 jmin, jmax)
        st.rows[5] = 0
    else:
        for i in range(n1):
            for j in range(n2):
                st.tq1[j, i] = st.q1[i, j]
                st.tq2[j, i] = st.q2[i, j]
        if reuse:
            for i in range(ilo, ihi):
                for j in range(st.jlo[i], st.jhi[i]):
                    st.tu1[j, i] = st.u1[i, j]
                    st.tu2[j, i] = st.u2[i, j]
            st.rows[5] += 1
        else:
            _full_product(st, ilo, ihi, jmin, jmax)
            st.rows[5] = 0
        it, dmax = _fast_solve(st, n1, n2, xi1, xi2, phi, distance, tol, maxit, ilo, ihi,
                               jmin, jmax)
        ok = it < maxit
    st.rows[4] = 1  # u = A q on the current contact
    _totals(st, 1.0 / distance)
    return _finish(st, it, dmax, clipped, ok)


@numba.njit(cache=True)
def nonsteady_step(st, F3, a, b, xi1, xi2, phi, mu, distance, tol, maxit):
    """One non-steady rolling step (numba-callable, allocation-free).

    The particles move by ``distance`` = V·dt (m, > 0) along −x1 since the previous call; the
    previous traction is in ``st.q1/q2`` on entry (zero for a fresh start). F3 (N), semi-axes a
    (rolling), b (lateral) (m), creepages ξ1, ξ2 (−), spin φ (1/m) and μ are those of this step;
    F3 ≤ 0 means no contact. Results: ``st.q1/q2`` (traction on the wheel), ``st.s1/s2`` (slip
    velocity / V), ``st.status``, ``st.out`` (F1, F2, Mz, slip fraction, elements in contact,
    sweeps, last max|Δq|). Returns the number of sweeps; −1 if not converged in ``maxit``,
    −2 if the contact area touches the grid boundary (grid too small; forces still computed).

    Same discrete problem as :func:`nonsteady_step_reference`, whose stopping test it tightens
    where the step's traction increment is small (FAST_TOL_INC); see
    docs/theory/contact_kalker.md ("Fast non-steady step").
    """
    _save_previous(st)
    clipped, ilo, ihi, jmin, jmax = _prepare_step(st, F3, a, b, mu, distance)
    reuse = _warm_start(st, tol)
    return _solve_step(st, xi1, xi2, phi, distance, tol, maxit, ilo, ihi, jmin, jmax, clipped,
                       reuse)


@numba.njit(cache=True)
def nonsteady_resolve(st, F3, a, b, xi1, xi2, phi, mu, distance, tol, maxit):
    """The last :func:`nonsteady_step` again with other inputs, from the same previous state
    (numba-callable, allocation-free): for an outer iteration on the inputs within one time
    step (the quasi-static residual flexibility of the time loop, whose creepages and approach
    depend on this step's forces). The same discrete problem as a :func:`nonsteady_step` with
    these inputs would solve from the previous step's state; the start traction is the last
    solve's, clipped to the new traction bound and zero outside the new contact, and
    u = A q is recomputed. Outputs and return codes as :func:`nonsteady_step`."""
    n1, n2 = st.p.shape
    clipped, ilo, ihi, jmin, jmax = _prepare_step(st, F3, a, b, mu, distance)
    for i in range(n1):
        for j in range(n2):
            if ilo <= i < ihi and st.jlo[i] <= j < st.jhi[i]:
                t1 = st.q1[i, j]
                t2 = st.q2[i, j]
                gg = st.g[i, j]
                tn = math.sqrt(t1 * t1 + t2 * t2)
                if tn > gg * (1.0 + 1e-12):
                    t1 *= gg / tn
                    t2 *= gg / tn
                st.q1[i, j] = t1
                st.q2[i, j] = t2
            else:
                st.q1[i, j] = 0.0
                st.q2[i, j] = 0.0
    return _solve_step(st, xi1, xi2, phi, distance, tol, maxit, ilo, ihi, jmin, jmax, clipped,
                       False)


@numba.njit(cache=True)
def _shifted_product(st, jmin, jmax):
    """th = K_Δ q' on the current contact (transposed). Incremental when the h of an earlier
    fast step is still at hand for the same observation set and shift: th += K_Δ (q' − hq),
    scattering only the elements whose traction changed (hq: the source of the h held); a
    full product otherwise and at least every _REFRESH steps (rounding drift). The full product
    is by FFT when the size rule (:func:`_fft_wins`) takes it, and then also in place of an
    incremental one whose scatters would cost more."""
    n1, n2 = st.p.shape
    ilo = st.rows[0]
    ihi = st.rows[1]
    hs = st.hset
    same = hs[0] == 1 and hs[1] == ilo and hs[2] == ihi and hs[3] < _REFRESH
    if same:
        for i in range(n1):
            if hs[4 + i] != st.jlo[i] or hs[4 + n1 + i] != st.jhi[i]:
                same = False
                break
    m_obs = _count_sources(ilo, ihi, st.jlo, st.jhi)
    if same:
        # the incremental product scatters the sources that changed; by FFT a full product
        # when that is cheaper by the size rule
        changed = 0
        for i in range(n1):
            for j in range(n2):
                if st.qp1[i, j] != st.hq1[i, j] or st.qp2[i, j] != st.hq2[i, j]:
                    changed += 1
        if _fft_wins(st, changed * m_obs):
            same = False
    if same:
        hs[3] += 1
        for i in range(n1):
            for j in range(n2):
                d1 = st.qp1[i, j] - st.hq1[i, j]
                d2 = st.qp2[i, j] - st.hq2[i, j]
                if d1 != 0.0 or d2 != 0.0:
                    _tscatter(st.KTs, d1, d2, i, j, jmin, jmax, st.cilo, st.cihi, st.th1,
                              st.th2)
    else:
        m_src = _count_sources(st.rows[2], st.rows[3], st.pjlo, st.pjhi)
        if _fft_wins(st, m_src * m_obs):
            _shifted_kernel_fft(st)
            _fft_tproduct(st.Kfs, st.qp1, st.qp2, st.rows[2], st.rows[3], st.pjlo, st.pjhi,
                          jmin, jmax, st.cilo, st.cihi, st.fw, st.ff1, st.ff2, st.th1, st.th2)
            st.fftpar[FFT_COUNT] += 1.0
        else:
            _tproduct(st.KTs, st.qp1, st.qp2, st.rows[2], st.rows[3], st.pjlo, st.pjhi, jmin,
                      jmax, st.cilo, st.cihi, st.th1, st.th2)
        hs[0] = 1
        hs[1] = ilo
        hs[2] = ihi
        hs[3] = 0
        for i in range(n1):
            hs[4 + i] = st.jlo[i]
            hs[4 + n1 + i] = st.jhi[i]
    st.hq1[:, :] = st.qp1
    st.hq2[:, :] = st.qp2


@numba.njit(cache=True)
def _warm_start(st, tol):
    """Start traction of the fast step into st.q1/q2 (zero outside the new contact); returns
    True when u = A q left in st.u1/u2 by the previous solve is still exact (same contact,
    same start values, fewer than _REFRESH reuses in a row).

    The reference's rule (:func:`_transient_core`), q' + (q' − q'') where the element was in
    contact in both previous steps (or the quadratic extrapolation, FAST_EXTRAP), clipped to
    the new bound; skipped only when the increment is below _EXT_OVER_FLOOR × the stopping
    floor (FAST_TOL_FLOOR·tol·max|q|), not below the reference's 10·tol·max|q|, since the
    stopping test is relative to the step's increment."""
    n1, n2 = st.p.shape
    ilo = st.rows[0]
    ihi = st.rows[1]
    same_set, dext, qmax = _warm_scan(st, ilo, ihi)
    use_ext = dext > _EXT_OVER_FLOOR * _stop_floor(st.fastpar, tol) * qmax
    order = int(st.fastpar[FP_EXTRAP])
    changed = False
    for i in range(n1):
        for j in range(n2):
            if ilo <= i < ihi and st.jlo[i] <= j < st.jhi[i]:
                t1 = st.qp1[i, j]
                t2 = st.qp2[i, j]
                if use_ext and (t1 != 0.0 or t2 != 0.0) and (
                        st.qpp1[i, j] != 0.0 or st.qpp2[i, j] != 0.0):
                    if order == 2 and (st.qppp1[i, j] != 0.0 or st.qppp2[i, j] != 0.0):
                        t1 = 3.0 * (t1 - st.qpp1[i, j]) + st.qppp1[i, j]
                        t2 = 3.0 * (t2 - st.qpp2[i, j]) + st.qppp2[i, j]
                    elif order >= 1:
                        t1 += t1 - st.qpp1[i, j]
                        t2 += t2 - st.qpp2[i, j]
                gg = st.g[i, j]
                tn = math.sqrt(t1 * t1 + t2 * t2)
                if tn > gg * (1.0 + 1e-12):
                    t1 *= gg / tn
                    t2 *= gg / tn
                if t1 != st.qp1[i, j] or t2 != st.qp2[i, j]:
                    changed = True
                st.q1[i, j] = t1
                st.q2[i, j] = t2
            else:
                st.q1[i, j] = 0.0
                st.q2[i, j] = 0.0
    return same_set and not changed and st.rows[5] < _REFRESH


@numba.njit(cache=True)
def shift_step(st, F3, a, b, d1, d2, rot, mu, tol, maxit):
    """Shift (Cattaneo) problem from the state in ``st`` (numba-callable).

    Rigid shift of the wheel relative to the rail: (d1 − rot·x2, d2 + rot·x1), m; the
    particles do not move (Δ = 0) so u' = A q' at the same points. ``st.s1/s2`` receive the
    slip *distance* in m. Return codes as :func:`nonsteady_step`.
    """
    _save_previous(st)
    clipped = _set_pressure(st, F3, a, b, mu)
    ilo = st.rows[0]
    ihi = st.rows[1]
    _matvec(st.K0, st.qp1, st.qp2, st.rows[2], st.rows[3], st.pjlo, st.pjhi, ilo, ihi,
            st.jlo, st.jhi, st.h1, st.h2)
    it, dmax = _transient_core(st, d1, d2, rot, 1.0, tol, maxit, False)
    _totals(st, 1.0)
    return _finish(st, it, dmax, clipped, it < maxit)


@numba.njit(cache=True)
def steady_solve(st, F3, a, b, xi1, xi2, phi, mu, tol, maxit, warm):
    """Steady rolling (numba-callable). ``warm``: start from st.q1/q2 instead of zero.

    The steady equations S = dx·w + A q − B q (B: kernel shifted by dx) have a nearly
    skew-symmetric operator A − B on which plain Gauss–Seidel diverges. First the column-shift
    Gauss–Seidel of :func:`_gs_steady` (both sweep orders, ≤ 400 sweeps each, abandoned early
    when stalled); if both fail, the pseudo-time march of non-steady steps with Δ = dx (their
    fixed point is the steady solution): h = B q^k, one sweep on the positive-definite A (its
    largest change is the steady residual, tested), then the inner solve to the adaptive
    tolerance max(tol/10, f·residual/max|q|), f = 0.1 (halved when the residual grows 4× above
    its minimum). Stops when a sweep changes no traction by more than
    tol·max(max|q|, 1e-6·max g). See docs/theory/contact_kalker.md ("Pseudo-time march").
    """
    n1, n2 = st.p.shape
    dx = st.fpar[_DX]
    clipped = _set_pressure(st, F3, a, b, mu)
    if dx != st.fpar[_SHIFT]:
        fill_tangential_kernel(n1, n2, dx, st.fpar[_DY], st.fpar[_G], st.fpar[_NU], dx, st.Ks)
        st.fpar[_SHIFT] = dx
    ilo = st.rows[0]
    ihi = st.rows[1]
    for i in range(n1):
        for j in range(n2):
            inside = ilo <= i < ihi and st.jlo[i] <= j < st.jhi[i]
            if not (inside and warm):
                st.q1[i, j] = 0.0
                st.q2[i, j] = 0.0
            else:
                tn = math.hypot(st.q1[i, j], st.q2[i, j])
                if tn > st.g[i, j]:
                    st.q1[i, j] *= st.g[i, j] / tn
                    st.q2[i, j] *= st.g[i, j] / tn
    for j in range(n2):
        st.cilo[j] = n1
        st.cihi[j] = 0
    for i in range(ilo, ihi):
        for j in range(st.jlo[i], st.jhi[i]):
            if i < st.cilo[j]:
                st.cilo[j] = i
            st.cihi[j] = i + 1
    # d = (A − B) q  (u1/u2 = A q, h1/h2 = B q as work arrays)
    _matvec(st.K0, st.q1, st.q2, ilo, ihi, st.jlo, st.jhi, ilo, ihi, st.jlo, st.jhi,
            st.u1, st.u2)
    _matvec(st.Ks, st.q1, st.q2, ilo, ihi, st.jlo, st.jhi, ilo, ihi, st.jlo, st.jhi,
            st.h1, st.h2)
    for i in range(ilo, ihi):
        for j in range(st.jlo[i], st.jhi[i]):
            st.u1[i, j] -= st.h1[i, j]
            st.u2[i, j] -= st.h2[i, j]
    _rigid_slip(n1, n2, dx, st.fpar[_DY], xi1, xi2, phi, dx, ilo, ihi, st.jlo, st.jhi,
                st.w1, st.w2)
    # save the start (warm or zero) in qp for restarts
    st.qp1[:, :] = st.q1
    st.qp2[:, :] = st.q2
    st.h1[:, :] = st.u1  # d of the start
    st.h2[:, :] = st.u2
    it = 0
    dmax = 0.0
    # first sweep order from a Carter-type slip estimate at the patch centre (see _gs_steady)
    p0 = st.p.max()
    wc = math.hypot(xi1, xi2) + abs(phi) * 0.5 * (ihi - ilo) * dx
    ratio = wc * st.fpar[_G] / (2.0 * mu * p0 * (1.0 - st.fpar[_NU]) + 1e-300)
    lead = ratio > 0.3
    for attempt in range(2):
        if attempt > 0:
            st.q1[:, :] = st.qp1
            st.q2[:, :] = st.qp2
            st.u1[:, :] = st.h1
            st.u2[:, :] = st.h2
        k, dmax = _gs_steady(st.K0, st.g, ilo, ihi, st.jlo, st.jhi, st.cilo, st.w1, st.w2,
                             st.q1, st.q2, st.u1, st.u2, st.s1, st.s2, st.status, tol,
                             min(maxit, 400), lead == (attempt == 0))
        it += abs(k)
        converged = 0 < k < min(maxit, 400)
        if converged:
            break
    if not converged:
        # both orders failed: pseudo-time march of non-steady steps with Δ = dx (robust)
        st.q1[:, :] = st.qp1
        st.q2[:, :] = st.qp2
        _matvec(st.K0, st.q1, st.q2, ilo, ihi, st.jlo, st.jhi, ilo, ihi, st.jlo, st.jhi,
                st.u1, st.u2)
        # Each outer step: h = B q, then (1) ONE sweep of the transient problem, whose largest
        # change is the steady residual (zero exactly at the steady solution) and is tested
        # against the same tol·max|q| as above; (2) if not converged, the inner solve is
        # continued to the tighter, adaptive tolerance max(tol/10, f·residual/max|q|), f = 0.1
        # halved (down to 1e-3) when the residual exceeds 4× its running minimum (an exact
        # inner solve is the always-convergent non-steady march; f = 0.3 was unstable).
        # (Stopping when an inner solve to tol itself took one sweep never happened at tight
        # tol: the inner solve leaves an error of order tol·ρ/(1 − ρ) > tol, which the next
        # outer step sees, so the march stalled at a residual of several tol·max|q|.)
        gmax = 0.0
        for i in range(ilo, ihi):
            for j in range(st.jlo[i], st.jhi[i]):
                gmax = max(gmax, st.g[i, j])
        converged = False
        frac = 0.1  # inner tolerance relative to the residual (0.3 was unstable, measured)
        dmin = math.inf
        while it < maxit:
            _matvec(st.Ks, st.q1, st.q2, ilo, ihi, st.jlo, st.jhi, ilo, ihi, st.jlo, st.jhi,
                    st.h1, st.h2)
            inner, dmax = _gs_transient(st.K0, st.g, ilo, ihi, st.jlo, st.jhi, st.w1, st.w2,
                                        st.h1, st.h2, st.q1, st.q2, st.u1, st.u2, st.s1,
                                        st.s2, st.status, 0.0, 1, 1.0)
            it += 1
            qmax = 0.0
            for i in range(ilo, ihi):
                for j in range(st.jlo[i], st.jhi[i]):
                    qmax = max(qmax, abs(st.q1[i, j]), abs(st.q2[i, j]))
            if dmax <= tol * max(qmax, 1e-6 * gmax):
                converged = True
                break
            if it >= maxit:
                break
            if dmax > 4.0 * dmin:  # safeguard: the residual grew well above its minimum so
                frac = max(0.5 * frac, 1e-3)  # far: solve the inner problems tighter
                dmin = dmax
            dmin = min(dmin, dmax)
            tin = max(0.1 * tol, frac * dmax / max(qmax, 1e-6 * gmax))
            inner, dm = _gs_transient(st.K0, st.g, ilo, ihi, st.jlo, st.jhi, st.w1, st.w2,
                                      st.h1, st.h2, st.q1, st.q2, st.u1, st.u2, st.s1,
                                      st.s2, st.status, tin, maxit - it, 1.0)
            it += inner
    # u = A q for a following non-steady step
    _matvec(st.K0, st.q1, st.q2, ilo, ihi, st.jlo, st.jhi, ilo, ihi, st.jlo, st.jhi,
            st.u1, st.u2)
    st.rows[4] = 1
    st.rows[5] = 0
    st.qp1[:, :] = st.q1  # so that a following non-steady step does not extrapolate
    st.qp2[:, :] = st.q2
    _totals(st, 1.0 / dx)
    return _finish(st, it, dmax, clipped, converged)


# ----------------------------------------------------------------------------------------------
# Python API
# ----------------------------------------------------------------------------------------------


def _check_inputs(F3, a, b, mu, **kw):
    for name, val in (("F3", F3), ("a", a), ("b", b), ("mu", mu), *kw.items()):
        if not math.isfinite(val):
            raise ValueError(f"{name}={val!r}: expected a finite number")
    if mu < 0.0:
        raise ValueError(f"mu={mu!r}: expected a friction coefficient >= 0")
    if F3 > 0.0 and not (a > 0.0 and b > 0.0):
        raise ValueError(f"semi-axes (a, b)=({a}, {b}): expected positive lengths in m")


def _solution(st: KalkerState, grid: ContactGrid, code: int) -> TangentialSolution:
    if code == -2:
        raise ValueError(
            "the contact ellipse reaches the grid boundary: grid "
            f"{grid.n1}x{grid.n2} of {grid.dx}x{grid.dy} m is too small (use grid_for_ellipse "
            "with margin > 1)"
        )
    if code == -1:
        raise RuntimeError(
            f"Kalker solver did not converge in {int(st.out[OUT_ITER])} sweeps "
            f"(last max|dq| = {st.out[OUT_RESID]:.3e} Pa)"
        )
    return TangentialSolution(
        F1=float(st.out[OUT_F1]), F2=float(st.out[OUT_F2]), Mz=float(st.out[OUT_MZ]),
        x1=grid.x1, x2=grid.x2, pressure=st.p.copy(),
        traction=np.stack([st.q1, st.q2]).copy(), slip=np.stack([st.s1, st.s2]).copy(),
        status=st.status.copy(), slip_fraction=float(st.out[OUT_SLIPFRAC]),
        iterations=int(st.out[OUT_ITER]),
    )


def solve_steady(
    grid: ContactGrid, *, F3: float, a: float, b: float, xi1: float, xi2: float = 0.0,
    phi: float = 0.0, mu: float, G: float, nu: float, tol: float = 1e-7, maxit: int = 20000,
    initial: TangentialSolution | None = None,
) -> TangentialSolution:
    """Steady rolling for creepages (ξ1, ξ2, φ) on a Hertzian patch (a along x1, b along x2).

    ``slip`` of the result is the slip velocity / V. (G, ν) are the combined constants.
    """
    _check_inputs(F3, a, b, mu, xi1=xi1, xi2=xi2, phi=phi)
    st = make_state(grid, G, nu)
    warm = initial is not None
    if warm:
        st.q1[:] = initial.traction[0]
        st.q2[:] = initial.traction[1]
    code = steady_solve(st, float(F3), float(a), float(b), float(xi1), float(xi2), float(phi),
                        float(mu), float(tol), int(maxit), warm)
    return _solution(st, grid, code)


def solve_shift(
    grid: ContactGrid, *, F3: float, a: float, b: float, shift1: float, shift2: float = 0.0,
    rotation: float = 0.0, mu: float, G: float, nu: float,
    previous: TangentialSolution | None = None, tol: float = 1e-8, maxit: int = 20000,
) -> TangentialSolution:
    """Shift (Cattaneo) problem: rigid shift of the wheel w.r.t. the rail from ``previous``.

    Rigid slip (shift1 − rotation·x2, shift2 + rotation·x1) in m (rotation in rad);
    ``previous`` = None means an unloaded start. ``slip`` is the slip distance in m.
    """
    _check_inputs(F3, a, b, mu, shift1=shift1, shift2=shift2, rotation=rotation)
    st = make_state(grid, G, nu)
    if previous is not None:
        if previous.traction.shape != (2, grid.n1, grid.n2):
            raise ValueError(
                f"previous.traction shape {previous.traction.shape}: expected "
                f"(2, {grid.n1}, {grid.n2}) for this grid"
            )
        st.q1[:] = previous.traction[0]
        st.q2[:] = previous.traction[1]
        ilo, ihi = _contact_rows(previous.pressure, st.jlo, st.jhi)
        st.rows[0] = ilo
        st.rows[1] = ihi
    code = shift_step(st, float(F3), float(a), float(b), float(shift1), float(shift2),
                      float(rotation), float(mu), float(tol), int(maxit))
    return _solution(st, grid, code)


class NonSteadyKalker:
    """Non-steady rolling on a fixed grid: a thin wrapper around :func:`nonsteady_step`.

    ``state`` (a :class:`KalkerState`) can be handed to a numba-compiled time loop that calls
    :func:`nonsteady_step` itself; this class is the Python-side convenience.
    """

    def __init__(self, grid: ContactGrid, G: float, nu: float, tol: float = 1e-5,
                 maxit: int = 5000):
        self.grid = grid
        self.state = make_state(grid, G, nu)
        self.tol = float(tol)
        self.maxit = int(maxit)

    def reset(self) -> None:
        """Forget the previous traction (unloaded start)."""
        for arr in (self.state.q1, self.state.q2, self.state.u1, self.state.u2,
                    self.state.qp1, self.state.qp2, self.state.qpp1, self.state.qpp2,
                    self.state.qppp1, self.state.qppp2):
            arr[:] = 0.0
        self.state.rows[:] = 0
        self.state.jlo[:] = 0
        self.state.jhi[:] = 0

    def step(self, *, F3: float, a: float, b: float, xi1: float, xi2: float = 0.0,
             phi: float = 0.0, mu: float, distance: float) -> TangentialSolution:
        """Advance one step in which the particles move by ``distance`` = V·dt (m)."""
        _check_inputs(F3, a, b, mu, xi1=xi1, xi2=xi2, phi=phi, distance=distance)
        if not distance > 0.0:
            raise ValueError(f"distance={distance!r}: expected V*dt > 0 in m")
        code = nonsteady_step(self.state, float(F3), float(a), float(b), float(xi1),
                              float(xi2), float(phi), float(mu), float(distance), self.tol,
                              self.maxit)
        return _solution(self.state, self.grid, code)
