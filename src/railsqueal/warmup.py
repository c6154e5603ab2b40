"""Compile every numba kernel the compute stages use, once, before the pipeline fans out.

The kernels are compiled with ``cache=True`` into ``NUMBA_CACHE_DIR`` (a per-user folder keyed
by the package version, DESIGN.md §2), so parallel jobs — local or on SLURM nodes sharing the
file system — load them instead of each compiling (and racing on) the same cache entries.
Each warm-up solves a small, typical problem through the same public entry points the stages
call; the results are checked for finiteness so a broken kernel fails here, early.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np


def _creep_laws() -> tuple[float, ...]:
    from railsqueal.curving.creep import Material, fastsim_law, kalker_law

    material = Material()
    forces = []
    for law in (fastsim_law, kalker_law):
        forces += law(1.0e-3, 2.0e-3, 0.1, 5.0e4, 1.1, 3.0, 0.4, material)
    return tuple(forces)


def _hertz() -> tuple[float, ...]:
    from railsqueal.contact.hertz import hertz_semi_axes_nb

    return tuple(np.ravel(hertz_semi_axes_nb(1.1, 3.0, 5.0e4, 2.1e11 / (2 * (1 - 0.09)))))


def _dynamics_loop() -> tuple[float, ...]:
    """The time loop (``railsqueal simulate``) on a tiny synthetic coupled system: one rigid
    and two flexible wheelset modes, two rail blocks, both contacts with small grids."""
    import numpy as np
    import scipy.sparse as sp

    from railsqueal.contact.grid import ContactGrid
    from railsqueal.contact.kalker import make_state
    from railsqueal.dynamics import simulate as dsim
    from railsqueal.dynamics.equilibrium import Equilibrium
    from railsqueal.dynamics.system import ContactSide, CoupledSystem

    nw, nr = 3, 4
    rng = np.random.default_rng(0)
    frame = np.eye(3)

    def side(name):
        return ContactSide(
            side=name, frame=frame, phi_w=rng.normal(size=(3, nw)) * 0.05,
            dphi_w=rng.normal(size=(3, nw)) * 0.05, theta_r=rng.normal(size=(3, nr)) * 0.05,
            dtheta_r=rng.normal(size=(3, nr)) * 0.05, rail_frame=np.eye(3), wheel_s=0.0,
            wheel_theta=0.0, rail_section_yz=(0.0, 0.172), rail_inset=0.0, curv_A=1.1,
            curv_B=3.0, F3_bar=5e4, K_H=1e11, delta_bar=(5e4 / 1e11) ** (2 / 3),
            alpha_a=1.0, alpha_b=0.6, xi_bar=np.array([1e-3, 2e-3, 0.1]), friction=0.4,
            grid=ContactGrid(n1=12, n2=8, dx=5e-4, dy=1e-3),
            curving_forces=np.zeros(3))

    scale = (5e4 / 2.3e11) ** (1 / 3)  # (F3/E*)^(1/3): semi-axes 2.0 x 1.5 mm
    contacts = []
    for name in ("inner", "outer"):
        c = side(name)
        c.alpha_a, c.alpha_b = 2e-3 / scale, 1.5e-3 / scale
        contacts.append(c)
    w2 = np.array([0.0, 1e6, 4e6])
    system = CoupledSystem(
        sim_id="warmup", speed=20.0, radius=500.0, spin=43.0, rotating=True,
        convective_creepage=True, friction=0.4, E_star=2.3e11, G=8.1e10, nu=0.3, nw=nw,
        omega2_w=w2, C_w=np.diag([0.0, 20.0, 40.0]), K_w=np.diag(w2),
        f_body_w=np.zeros(nw), rigid=np.array([True, False, False]),
        order_w=np.array([0, 0, 1]),
        family_w=np.array([0, 1, 2]), mass_fe=1000.0, mass_vehicle=1000.0,
        axlebox_phi=np.zeros((2, 3, nw)), axlebox_force=np.zeros((2, 3)),
        body_force_per_mass=np.zeros(3), rigid_translation=np.zeros((nw, 3)), nr=nr,
        omega2_r=np.array([1e6, 2e6, 3e6, 4e6]), C_r=sp.diags([10.0] * nr).tocsr(),
        K_r=sp.diags([1e6, 2e6, 3e6, 4e6]).tocsr(), block_ptr=np.array([0, 2, 4]),
        contacts=tuple(contacts), spin_mode=0, spin_per_q=1.0)
    states = [make_state(c.grid, system.G, system.nu) for c in contacts]
    forces, steps = np.zeros((2, 3)), np.zeros(2, dtype=np.int64)
    eq = Equilibrium(q_bar=np.zeros(nw), p_bar=np.zeros((2, nr)), f0_w=np.zeros(nw),
                     contact_forces=forces, axlebox_force=np.zeros((2, 3)),
                     axlebox_correction=np.zeros((2, 3)), unmodelled_mass_force=np.zeros(3),
                     axle_torque=0.0, rigid_residual_before=np.zeros(1),
                     rigid_residual_after=np.zeros(1), ref=np.zeros((2, 9)),
                     tangential_steps=steps)
    run = dsim.build_run(system, dt=5e-6, duration=2e-4, eq=eq, states=states,
                         options={"patch_window_s": 1e-4, "modal_window_s": 1e-4})
    code, _ = dsim._chunk(run, run.n_steps)
    dsim.audit_cost_per_step(run, nsteps=1)  # the stage's cost split compiles it too
    return (float(code), float(run.arrays["rec"][-1, 0, 1]))


#: name -> function compiling one family of kernels (what the stages of the pipeline call).
WARMUPS: dict[str, Callable[[], tuple[float, ...]]] = {
    "hertz": _hertz,
    "creep_laws": _creep_laws,
    "dynamics_loop": _dynamics_loop,
}


def warm_up() -> dict[str, float]:
    """Run every warm-up; return the wall time of each (s). Non-finite results raise."""
    times = {}
    for name, func in WARMUPS.items():
        start = time.perf_counter()
        values = func()
        times[name] = time.perf_counter() - start
        if not all(math.isfinite(v) for v in values):
            raise RuntimeError(f"numba warm-up {name!r} returned non-finite values {values}")
    return times
