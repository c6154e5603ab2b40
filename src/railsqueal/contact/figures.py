"""Adhesion/slip maps and tractions of Kalker's exact solver (cf. the paper's Fig. 6, steps 1–2).

``make_figures(out_dir, patch)`` draws, for the contact ``patch`` of one wheel of a simulation's
quasi-static curving state (:func:`patch_from_state`: normal force F3, Hertz curvatures A, B,
creepages ξ1, ξ2 and spin φ of the state; μ and V of the simulation; E and ν from
``materials.steel``; the element sizes ``contact.grid_rolling_m`` × ``grid_lateral_<wheel>_m``
and the time step ``discretisation.time_step_s`` of the configuration)
* ``kalker_steady.png``: steady rolling at the state's creepages, and × 0.3: status map and
  traction magnitude / (μ p0) with arrows;
* ``kalker_nonsteady.png``: non-steady rolling with the longitudinal/lateral creepage
  oscillating ±60 % at 1.6 kHz around the × 0.7 state: a partial-stick step (adhesion at the
  leading edge, "step 1") and a full-slip step ("step 2").
The grid covers 1.15 × the Hertz semi-axes of the patch.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from railsqueal.contact.grid import grid_for_ellipse
from railsqueal.contact.hertz import hertz_contact
from railsqueal.contact.kalker import NonSteadyKalker, solve_steady
from railsqueal.contact.types import ADHESION, SLIP

#: the curving state's datasets of one wheel that the figures read (pipeline reads them)
STATE_DATASETS = ("normal_force", "longitudinal_creepage", "lateral_creepage", "spin_creepage",
                  "points/hertz_A", "points/hertz_B", "points/load_share")


@dataclass(frozen=True)
class FigurePatch:
    """One wheel's contact as the figures draw it (SI units)."""

    simulation: str
    wheel: str
    F3: float
    A: float
    B: float
    xi1: float
    xi2: float
    spin: float
    mu: float
    speed: float
    E: float
    nu: float
    dx: float
    dy: float
    dt: float

    @property
    def G(self) -> float:
        return self.E / (2.0 * (1.0 + self.nu))

    def caption(self) -> str:
        return (f"Simulation {self.simulation}, {self.wheel} wheel: F3 = {self.F3 / 1e3:.1f} kN, "
                f"μ = {self.mu:g}, E = {self.E / 1e9:g} GPa, ν = {self.nu:g}, grid "
                f"{self.dx * 1e3:g} × {self.dy * 1e3:g} mm")


def patch_from_state(state: Mapping, operating: Mapping, cfg: Mapping, simulation: str,
                     wheel: str = "inner") -> FigurePatch:
    """The patch of ``wheel`` from a curving state and the configuration.

    ``state``: the wheel's datasets (names of :data:`STATE_DATASETS`, values as arrays or
    numbers); ``operating``: ``friction`` and ``speed`` (m/s) of the state; ``cfg`` the sections
    ``materials``, ``contact`` and ``discretisation``. With two contact points the Hertz
    curvatures are those of the point carrying the larger share of the load.
    """
    if wheel not in ("inner", "outer"):
        raise ValueError(f"wheel: value {wheel!r}; expected 'inner' or 'outer'")
    share = np.atleast_1d(np.asarray(state["points/load_share"], dtype=float))
    k = int(np.argmax(share))
    steel = cfg["materials"]["steel"]
    contact = cfg["contact"]
    return FigurePatch(
        simulation=simulation, wheel=wheel,
        F3=float(state["normal_force"]),
        A=float(np.atleast_1d(state["points/hertz_A"])[k]),
        B=float(np.atleast_1d(state["points/hertz_B"])[k]),
        xi1=float(state["longitudinal_creepage"]), xi2=float(state["lateral_creepage"]),
        spin=float(state["spin_creepage"]),
        mu=float(operating["friction"]), speed=float(operating["speed"]),
        E=float(steel["youngs_modulus_pa"]), nu=float(steel["poisson_ratio"]),
        dx=float(contact["grid_rolling_m"]), dy=float(contact[f"grid_lateral_{wheel}_m"]),
        dt=float(cfg["discretisation"]["time_step_s"]))


def _patch(patch: FigurePatch):
    hz = hertz_contact(patch.A, patch.B, patch.F3, E=patch.E, nu=patch.nu)
    return hz.a, hz.b, grid_for_ellipse(hz.a, hz.b, dx=patch.dx, dy=patch.dy, margin=1.15)


def _draw(ax_status, ax_trac, sol, title, mu):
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
    tn = np.hypot(*sol.traction) / (mu * sol.pressure.max())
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


def make_figures(out_dir: Path, patch: FigurePatch) -> list[Path]:
    """Draw the steady and non-steady adhesion/slip figures of ``patch`` into ``out_dir``."""
    from railsqueal._plot import pyplot_into

    plt, out_dir = pyplot_into(out_dir)
    a, b, grid = _patch(patch)
    G, nu, mu, F3 = patch.G, patch.nu, patch.mu, patch.F3
    xi = (patch.xi1, patch.xi2, patch.spin)
    paths = []

    fig, axes = plt.subplots(1, 4, figsize=(13, 5), constrained_layout=True)
    for k, fac in enumerate((1.0, 0.3)):
        sol = solve_steady(grid, F3=F3, a=a, b=b, xi1=xi[0] * fac, xi2=xi[1] * fac,
                           phi=xi[2] * fac, mu=mu, G=G, nu=nu)
        im = _draw(axes[2 * k], axes[2 * k + 1], sol,
                   f"steady, creepages x {fac} (curving state)", mu)
    _colorbar_and_legend(fig, im, axes)
    fig.suptitle(patch.caption(), fontsize=10)
    p = out_dir / "kalker_steady.png"
    fig.savefig(p, dpi=120)
    plt.close(fig)
    paths.append(p)

    ns = NonSteadyKalker(grid, G, nu, tol=1e-5)
    dt, V = patch.dt, patch.speed
    best = {}
    n = int(round(3 / 1600 / dt))
    for k in range(n):
        c = 0.7 * (1.0 + 0.6 * math.sin(2 * math.pi * 1600 * k * dt))
        sol = ns.step(F3=F3, a=a, b=b, xi1=xi[0] * c, xi2=xi[1] * c, phi=xi[2],
                      mu=mu, distance=V * dt)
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
                   f"non-steady, {label} (t = {step * dt * 1e3:.3f} ms)", mu)
    _colorbar_and_legend(fig, im, axes)
    fig.suptitle(patch.caption() + f", V = {V:.2f} m/s, dt = {dt:g} s", fontsize=10)
    p = out_dir / "kalker_nonsteady.png"
    fig.savefig(p, dpi=120)
    plt.close(fig)
    paths.append(p)
    return paths


__all__ = ["make_figures", "patch_from_state", "FigurePatch", "STATE_DATASETS", "ADHESION", "SLIP"]
