"""The element problem of Kalker's discretised tangential theory (shared by the solvers).

Kalker's local problem of the Gauss–Seidel solvers in :mod:`railsqueal.contact.kalker` (Kalker
1990, Ch. 5; Vollebregt's CONTACT, "TANG"): one element's traction q with the others fixed,
slip S = r + diag(a) q, Coulomb's law |q| ≤ g with q = −g S/|S| where S ≠ 0. Also the best
response of every element in the conjugate-gradient solver of
:mod:`railsqueal.contact.kalker_cg`, whose stopping test it defines.
"""

from __future__ import annotations

import math

import numba


@numba.njit(cache=True)
def local_solve(r1, r2, a11, a22, g):
    """Solve the element problem S = r + diag(a) q, |q| ≤ g, q = −g S/|S| if S ≠ 0.

    Returns (q1, q2, S1, S2, slip flag). Adhesion: q = −r/a if |q| ≤ g. Slip: q_k = −g r_k /
    (σ + a_k g) with σ = |S| the root of Σ r_k²/(σ + a_k g)² = 1, found by Newton from
    σ0 = max(0, |r| − g·max a), which approaches the root monotonically (convex, decreasing).
    """
    t1 = -r1 / a11
    t2 = -r2 / a22
    if t1 * t1 + t2 * t2 <= g * g:
        return t1, t2, 0.0, 0.0, False
    rn = math.sqrt(r1 * r1 + r2 * r2)
    am = a11 if a11 > a22 else a22
    sig = rn - g * am
    if sig < 0.0:
        sig = 0.0
    for _ in range(50):
        e1 = 1.0 / (sig + a11 * g)
        e2 = 1.0 / (sig + a22 * g)
        f = r1 * r1 * e1 * e1 + r2 * r2 * e2 * e2 - 1.0
        df = -2.0 * (r1 * r1 * e1 * e1 * e1 + r2 * r2 * e2 * e2 * e2)
        step = -f / df
        sig += step
        if abs(step) <= 1e-14 * (sig + 1e-300):
            break
    e1 = 1.0 / (sig + a11 * g)
    e2 = 1.0 / (sig + a22 * g)
    return -g * r1 * e1, -g * r2 * e2, r1 * sig * e1, r2 * sig * e2, True
