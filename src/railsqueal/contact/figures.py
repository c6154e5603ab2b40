"""Adhesion/slip maps and tractions of Kalker's exact solver (cf. the paper's Fig. 6, steps 1–2).

``make_figures(out_dir)`` draws
* ``kalker_steady.png``: steady rolling of the Simulation I inner-wheel stand-in patch
  (Table 4 creepages, and × 0.3): status map and traction magnitude / (μ p0) with arrows;
* ``kalker_nonsteady.png``: non-steady rolling with the longitudinal/lateral creepage
  oscillating ±60 % at 1.6 kHz around the × 0.7 state: a partial-stick step (adhesion at the
  leading edge, "step 1") and a full-slip step ("step 2").
Stand-in patch: Hertz with wheel radius 0.46 m, rail crown 0.3 m (contact/hertz.py),
F3 = 52 kN, μ = 0.4, steel E = 210 GPa, ν = 0.28, paper grid 0.25 mm × 1 mm, V = 22.18 m/s,
dt = 5e-6 s.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from railsqueal.contact.grid import grid_for_ellipse
from railsqueal.contact.hertz import hertz_contact
from railsqueal.contact.kalker import NonSteadyKalker, solve_steady
from railsqueal.contact.types import ADHESION, SLIP

_E, _NU = 210e9, 0.28
_G = _E / (2 * (1 + _NU))
_F3, _MU = 52e3, 0.4
_XI = (0.0037, 0.0046, 0.021)


def _patch():
    hz = hertz_contact(0.5 / 0.46, 0.5 / 0.3, _F3, E=_E, nu=_NU)
    return hz.a, hz.b, grid_for_ellipse(hz.a, hz.b, margin=1.15)


def _draw(ax_status, ax_trac, sol, title):
    import matplotlib.colors as mcolors

    x1 = sol.x1 * 1e3
    x2 = sol.x2 * 1e3
    ext = [x2[0] - 0.5 * (x2[1] - x2[0]), x2[-1] + 0.5 * (x2[1] - x2[0]),
           x1[0] - 0.5 * (x1[1] - x1[0]), x1[-1] + 0.5 * (x1[1] - x1[0])]
    cmap = mcolors.ListedColormap(["white", "tab:blue", "tab:red"])
    ax_status.imshow(sol.status, origin="lower", extent=ext, aspect="auto", cmap=cmap,
                     vmin=-0.5, vmax=2.5, interpolation="nearest")
    ax_status.set_title(f"{title}\nslip fraction {sol.slip_fraction:.2f}", fontsize=9)
    ax_status.set_xlabel("x2 (lateral), mm")
    ax_status.set_ylabel("x1 (rolling, leading edge up), mm")
    tn = np.hypot(*sol.traction) / (_MU * sol.pressure.max())
    im = ax_trac.imshow(np.ma.masked_where(sol.pressure <= 0, tn), origin="lower", extent=ext,
                        aspect="auto", cmap="viridis", vmin=0, vmax=1)
    X2, X1 = np.meshgrid(x2, x1)
    step = max(1, len(x1) // 14)
    ax_trac.quiver(X2[::step], X1[::step], sol.traction[1][::step], sol.traction[0][::step],
                   color="w", scale=None, width=0.006)
    ax_trac.set_title(f"|q|/(μ p0), F = ({sol.F1 / 1e3:.1f}, {sol.F2 / 1e3:.1f}) kN",
                      fontsize=9)
    ax_trac.set_xlabel("x2, mm")
    return im


def _colorbar_and_legend(fig, im, axes):
    """The traction colour bar and the adhesion/slip legend, placed outside the axes (below
    them, in space the constrained layout reserves) so that it hides no axis label."""
    from matplotlib.patches import Patch

    fig.colorbar(im, ax=axes[-1], shrink=0.8, label="|q|/(μ p0) [1]")
    fig.legend(handles=[Patch(color="tab:blue", label="adhesion"),
                        Patch(color="tab:red", label="slip")], loc="outside lower center",
               ncol=2)


def make_figures(out_dir: Path) -> list[Path]:
    """Draw the steady and non-steady adhesion/slip figures into ``out_dir``; return paths."""
    from railsqueal._plot import pyplot_into

    plt, out_dir = pyplot_into(out_dir)
    a, b, grid = _patch()
    paths = []

    fig, axes = plt.subplots(1, 4, figsize=(13, 5), constrained_layout=True)
    for k, fac in enumerate((1.0, 0.3)):
        sol = solve_steady(grid, F3=_F3, a=a, b=b, xi1=_XI[0] * fac, xi2=_XI[1] * fac,
                           phi=_XI[2] * fac, mu=_MU, G=_G, nu=_NU)
        im = _draw(axes[2 * k], axes[2 * k + 1], sol,
                   f"steady, creepages x {fac} (Table 4 inner wheel)")
    _colorbar_and_legend(fig, im, axes)
    p = out_dir / "kalker_steady.png"
    fig.savefig(p, dpi=120)
    plt.close(fig)
    paths.append(p)

    ns = NonSteadyKalker(grid, _G, _NU, tol=1e-5)
    dt, V = 5e-6, 22.18
    best = {}
    n = int(round(3 / 1600 / dt))
    for k in range(n):
        c = 0.7 * (1.0 + 0.6 * math.sin(2 * math.pi * 1600 * k * dt))
        sol = ns.step(F3=_F3, a=a, b=b, xi1=_XI[0] * c, xi2=_XI[1] * c, phi=_XI[2],
                      mu=_MU, distance=V * dt)
        if k < n // 3:
            continue  # let the start transient pass
        if "stick" not in best or sol.slip_fraction < best["stick"][0]:
            best["stick"] = (sol.slip_fraction, k, sol)
        if "slip" not in best or sol.slip_fraction > best["slip"][0] or (
                sol.slip_fraction == best["slip"][0] and k > best["slip"][1] + 50):
            best["slip"] = (sol.slip_fraction, k, sol)
    fig, axes = plt.subplots(1, 4, figsize=(13, 5), constrained_layout=True)
    for k, (key, label) in enumerate((("stick", "step 1: partial stick"),
                                      ("slip", "step 2: full slip"))):
        _, step, sol = best[key]
        im = _draw(axes[2 * k], axes[2 * k + 1], sol,
                   f"non-steady, {label} (t = {step * dt * 1e3:.3f} ms)")
    _colorbar_and_legend(fig, im, axes)
    p = out_dir / "kalker_nonsteady.png"
    fig.savefig(p, dpi=120)
    plt.close(fig)
    paths.append(p)
    return paths


__all__ = ["make_figures", "ADHESION", "SLIP"]
