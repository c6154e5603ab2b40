"""Normal contact on the grid by a constrained conjugate gradient with FFT products (issue 15).

The discrete Boussinesq problem of :mod:`railsqueal.contact.kalker_normal` — piecewise-constant
pressures p ≥ 0 on a rectangular grid, deformed gap e = h − δ + A p ≥ 0, e·p = 0, with A the
compact Toeplitz kernel of :func:`railsqueal.contact.influence.normal_kernel` — solved without
forming A: the products A p are linear convolutions evaluated by zero-padded FFT
(O(N log N) per product instead of O(N²), no O(N³) factorisation), and the complementarity
problem by the conjugate gradient of Polonsky & Keer (1999, Wear 231, 206–219), the scheme
Vollebregt (2014, J. Comput. Phys. 257, 333–351) uses in CONTACT's NORM (with his GDsteady and
FFT products):

* the conjugate direction lives on the current contact set I_c = {p > 0}; a step along it is
  clipped at p = 0, and elements outside with a negative gap re-enter (the "overlap" set, which
  also resets the conjugacy);
* **approach prescribed** (``solve_normal_cg``, the same problem as ``solve_normal``): the
  residual is the gap e on I_c;
* **load prescribed** (``solve_normal_cg_load``): the residual is e minus its mean on I_c (the
  unknown approach), and p is rescaled to the load after each step.

Elements where ``mask`` is false (outside a candidate region) never carry pressure. Stops
when the pressure changes by less than ``tol`` × its mean (load form) or the largest
complementarity violation is below ``tol`` × the approach (approach form).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.fft

from railsqueal.contact.grid import ContactGrid
from railsqueal.contact.influence import normal_kernel

__all__ = ["NormalOperator", "normal_operator", "solve_normal_cg", "solve_normal_cg_load"]


@dataclass
class NormalOperator:
    """u = A p on an (n1, n2) grid by FFT (the kernel's rfft2 padded to (2n1, 2n2))."""

    n1: int
    n2: int
    kernel_fft: np.ndarray
    workers: int | None = None

    def __call__(self, p: np.ndarray) -> np.ndarray:
        shape = (2 * self.n1, 2 * self.n2)
        u = scipy.fft.irfft2(self.kernel_fft * scipy.fft.rfft2(p, s=shape, workers=self.workers),
                             s=shape, workers=self.workers)
        return u[self.n1 - 1:2 * self.n1 - 1, self.n2 - 1:2 * self.n2 - 1]


def normal_operator(grid: ContactGrid, G: float, nu: float,
                    workers: int | None = None) -> NormalOperator:
    """The FFT form of the grid's normal influence operator (combined G, ν of both bodies)."""
    K = normal_kernel(grid.n1, grid.n2, grid.dx, grid.dy, G, nu)
    pad = np.zeros((2 * grid.n1, 2 * grid.n2))
    pad[:K.shape[0], :K.shape[1]] = K
    return NormalOperator(grid.n1, grid.n2, scipy.fft.rfft2(pad), workers)


def _checked(grid: ContactGrid, gap, mask):
    gap = np.asarray(gap, dtype=float)
    if gap.shape != grid.shape:
        raise ValueError(f"gap shape {gap.shape}: expected the grid's {grid.shape}")
    mask = np.ones(grid.shape, bool) if mask is None else np.asarray(mask, dtype=bool)
    if mask.shape != grid.shape:
        raise ValueError(f"mask shape {mask.shape}: expected the grid's {grid.shape}")
    return gap, mask


def solve_normal_cg(grid: ContactGrid, gap, approach: float, G: float, nu: float, *,
                    mask=None, tol: float = 1e-12, maxit: int = 2000, operator=None,
                    p0=None) -> tuple[np.ndarray, int]:
    """Pressure (Pa, (n1, n2)) for undeformed separation ``gap`` (m) and ``approach`` δ (m);
    returns (p, iterations). ``p0``: a start (e.g. the previous solution of a nearby δ)."""
    gap, mask = _checked(grid, gap, mask)
    if not approach > 0.0:
        raise ValueError(f"approach={approach!r}: expected a positive approach in m")
    A = operator or normal_operator(grid, G, nu)
    p = np.zeros(grid.shape) if p0 is None else np.where(mask, np.maximum(p0, 0.0), 0.0)
    if not p.any():
        # start: the Hertz-like pressure of the interpenetration, scaled by the self-influence
        over = np.where(mask, np.maximum(approach - gap, 0.0), 0.0)
        p = over / _self_influence(grid, G, nu)
    t = np.zeros(grid.shape)
    G_old = 1.0
    conj = False
    for it in range(1, maxit + 1):
        e = gap - approach + A(p)
        ic = p > 0.0
        if not ic.any():
            return p, it
        r = np.where(ic, e, 0.0)
        Gk = float(np.sum(r * r))
        t = r + (Gk / G_old) * t if conj else r
        t[~ic] = 0.0
        G_old = Gk
        At = A(t)
        den = float(np.sum(np.where(ic, At * t, 0.0)))
        tau = float(np.sum(r * t)) / den if den > 0.0 else 0.0
        p_new = p - tau * t
        p_new[p_new < 0.0] = 0.0
        overlap = (p_new == 0.0) & (e < 0.0) & mask
        conj = not overlap.any()
        p_new[overlap] -= tau * e[overlap]
        p = p_new
        # complementarity: gap ≥ 0 everywhere allowed, = 0 where p > 0
        e = gap - approach + A(p)
        viol = max(float(np.max(np.abs(e[p > 0.0]), initial=0.0)),
                   float(np.max(-e[mask & (p == 0.0)], initial=0.0)))
        if viol <= tol * approach:
            return p, it
    raise RuntimeError(f"normal contact CG: no convergence in {maxit} iterations (largest "
                       f"gap violation {viol:.3e} m at approach {approach:.3e} m)")


def solve_normal_cg_load(grid: ContactGrid, gap, load: float, G: float, nu: float, *,
                         mask=None, tol: float = 1e-10, maxit: int = 2000, operator=None,
                         p0=None) -> tuple[np.ndarray, float, int]:
    """Pressure (Pa) for undeformed separation ``gap`` (m) and total normal ``load`` (N);
    returns (p, approach δ (m), iterations)."""
    gap, mask = _checked(grid, gap, mask)
    if not load > 0.0:
        raise ValueError(f"load={load!r}: expected a positive normal load in N")
    A = operator or normal_operator(grid, G, nu)
    dA = grid.element_area
    if p0 is not None and np.any(np.where(mask, p0, 0.0) > 0.0):
        p = np.where(mask, np.maximum(p0, 0.0), 0.0)
    else:
        # start: uniform pressure over the elements below the gap's lowest tenth
        h = np.where(mask, gap, np.inf)
        lo = np.min(h)
        cand = h <= lo + 0.1 * (np.max(h[np.isfinite(h)]) - lo)
        p = np.where(cand, 1.0, 0.0)
    p *= load / (np.sum(p) * dA)
    t = np.zeros(grid.shape)
    G_old = 1.0
    conj = False
    for it in range(1, maxit + 1):
        e = gap + A(p)
        ic = p > 0.0
        e_mean = float(np.mean(e[ic]))
        r = np.where(ic, e - e_mean, 0.0)
        Gk = float(np.sum(r * r))
        t = r + (Gk / G_old) * t if conj else r
        t[~ic] = 0.0
        G_old = Gk
        At = A(t)
        At_ic = np.where(ic, At - float(np.mean(At[ic])), 0.0)
        den = float(np.sum(At_ic * t))
        tau = float(np.sum(r * t)) / den if den > 0.0 else 0.0
        p_old = p
        p = p - tau * t
        p[p < 0.0] = 0.0
        overlap = (p == 0.0) & (e - e_mean < 0.0) & mask
        conj = not overlap.any()
        p[overlap] -= tau * (e[overlap] - e_mean)
        p *= load / (np.sum(p) * dA)
        change = float(np.sum(np.abs(p - p_old))) * dA / load
        if change <= tol:
            e = gap + A(p)
            return p, float(np.mean(e[p > 0.0])), it
    raise RuntimeError(f"normal contact CG (load {load:.4g} N): no convergence in {maxit} "
                       f"iterations (relative pressure change {change:.3e})")


def _self_influence(grid: ContactGrid, G: float, nu: float) -> float:
    """A33 of an element on itself (m/Pa): the diagonal of the operator."""
    K = normal_kernel(1, 1, grid.dx, grid.dy, G, nu)
    return float(K[0, 0])
