"""Steady (quasi-static) curving of a bogie vehicle: equilibrium of 32 unknowns.

Theory and sign conventions: docs/theory/curving.md (frames of DESIGN.md §4 and
docs/conventions.md: X_T forward, Y_T to the curve centre, Z_T up, inner wheel on +Y_T).

Each body is described in its own local track frame (the trajectory frame at its position
along the curve, canted by θ, rotating about the vertical with V/R). Unknowns:

* wheelset k = 0..3: x_k, y_k, ψ_k (angle of attack), ε_k (spin: Ω = V (1 + ε) / r0),
  N_in,k, N_out,k (normal force of each wheel; with two branches of contact on one wheel the
  force is shared by the regularised two-point weights of :mod:`.contact_table`);
* bogie j = 0, 1: x_j, y_j, ψ_j;
* carbody: y_c, ψ_c (its longitudinal position is held: the reaction is the curving resistance).

Equations: the six force and moment equations of each wheelset (the moment about the axle is the
free-axle condition), and the longitudinal, lateral and yaw equations of each bogie and the
lateral and yaw equations of the carbody — 4·6 + 2·3 + 2 = 32. Wheelset height and roll follow
from the rigid contact geometry; bogie and carbody roll and bounce are not degrees of freedom
(the secondary carries the static load; zero cant deficiency makes the lateral body forces
vanish to O(θ²)). Relative displacements between bodies follow the curve (Boocock 1969): a body
at longitudinal offset a in its parent's frame has its local frame turned by a/R and shifted
by a²/(2R) towards the curve centre.

Creepages (DESIGN.md §4), with p the contact point and C the wheelset centre in the local
frame, Ω_f = (V/R)(0, −sin θ, cos θ) the frame's angular velocity:

    Δv = Ω e_axle × (p − C) + V e_X + Ω_f × p,    ξ_i = Δv·x_i / V,
    φ = (Ω e_axle + Ω_f)·x3 / V    (≈ ∓ sin γ / r + cos γ / R on the inner / outer wheel).

The equations are solved with scipy's MINPACK hybrid method (``scipy.optimize.root``, 'hybr',
with a structured finite-difference Jacobian), by continuation in the curvature 1/R from
straight track, with the smooth saturated law ('shen') on the continuation path and the final
law at the end; steps are halved on failure. An expensive final law (the exact Kalker solver,
the default) is reached by good-Broyden iterations from a FASTSIM solution and its Jacobian.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import root

from railsqueal.curving.creep import Material, get_law
from railsqueal.curving.vehicle import Vehicle

__all__ = ["Operating", "CurvingOptions", "CurvingError", "CurvingSolution", "solve_curving",
           "residual", "wheelset_details", "cant_angle", "N_UNKNOWNS", "G_ACC"]

G_ACC = 9.81  #: m/s², gravitational acceleration
N_WS = 6
N_UNKNOWNS = 4 * N_WS + 2 * 3 + 2
_SCALE_LEN = 1e-3  # unknowns in mm, mrad, 1e-3
_N_INDEX = [4, 5, 10, 11, 16, 17, 22, 23]  # normal forces in the unknown vector
_Y_INDEX = [1, 7, 13, 19]  # wheelset lateral shifts in the unknown vector


class CurvingError(RuntimeError):
    """The steady-curving equilibrium was not found (the message says where and why)."""


@dataclass(frozen=True)
class Operating:
    """Operating point: radius (m, inf = straight), speed (m/s), friction, cant."""

    radius: float
    speed: float
    friction: float
    rail_distance: float = 1.5  #: distance between rail centres for the cant, m
    cant: float | None = None  #: superelevation h, m; None = zero cant deficiency (V²/R = g h/s)

    def __post_init__(self):
        if not (self.radius > 0.0):
            raise ValueError(f"radius_m={self.radius!r}: expected > 0 (inf for straight track)")
        if not (math.isfinite(self.speed) and self.speed > 0.0):
            raise ValueError(f"speed={self.speed!r} m/s: expected a finite value > 0")
        if not (math.isfinite(self.friction) and 0.0 < self.friction <= 2.0):
            raise ValueError(f"friction={self.friction!r}: expected 0 < mu <= 2")


def cant_angle(op: Operating, curvature: float | None = None) -> float:
    """Cant angle θ (rad) at ``curvature``: sin θ = h / s (s = rail distance).

    h = s V² κ / g for zero cant deficiency (paper §5.1: V²/R = g h / s); a prescribed cant
    ``op.cant`` is ramped with κ R along the continuation from straight track.
    """
    k = 1.0 / op.radius if curvature is None else curvature
    h = op.rail_distance * op.speed**2 * k / G_ACC if op.cant is None else op.cant * (
        k * op.radius if math.isfinite(op.radius) else 0.0)
    s = h / op.rail_distance
    if abs(s) >= 0.5:
        raise ValueError(f"cant h={h!r} m for rail distance {op.rail_distance} m: too large")
    return math.asin(s)


@dataclass(frozen=True)
class CurvingOptions:
    """Solver options (config section ``curving``)."""

    final_law: object = "kalker"  #: name in creep.LAWS or a callable
    continuation_law: object = "shen"
    continuation_steps: int = 6  #: initial number of curvature steps from straight track
    max_halvings: int = 8
    tolerance: float = 1e-10  #: max |scaled residual| (forces / axle load, moments / (axle load·m))
    gyroscopic: bool = True
    #: expensive final laws (kalker): first solve with this law, then Broyden iterations on the
    #: final law starting from its Jacobian (no finite differences of the expensive law)
    predictor_law: object = "fastsim"
    expensive_laws: tuple = ("kalker",)
    max_broyden: int = 40
    #: restarts of a stalled predictor or final solve on a contact table: one wheelset's
    #: lateral shift moved by these numbers of table cells (docs/theory/curving.md §6.1)
    restart_shifts_cells: tuple = (3, -3, 6, -6, 12, -12)


@dataclass
class CurvingSolution:
    u: np.ndarray  #: scaled unknowns
    curvature: float
    theta: float
    law: object
    residual_max: float
    vehicle: Vehicle
    operating: Operating
    path: list = field(default_factory=list)  #: (curvature, law, iterations) per solve


def _cross(a, b):
    """3-vector cross product (np.cross is ~20x slower on single vectors)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def _axle(phi, psi):
    cf, sf, cp, sp = math.cos(phi), math.sin(phi), math.cos(psi), math.sin(psi)
    return np.array([-sp * cf, cp * cf, sf])


class _Model:
    def __init__(self, vehicle, geometry, op, material, law, curvature, gyroscopic=True):
        self.v = vehicle
        self.geo = geometry
        self.op = op
        self.mat = material
        self.law = get_law(law)
        self.k = curvature
        self.th = cant_angle(op, curvature)
        V = op.speed
        s, c = math.sin(self.th), math.cos(self.th)
        self.body = np.array([0.0, G_ACC * s - V**2 * curvature * c,
                              -G_ACC * c - V**2 * curvature * s])
        self.om_f = V * curvature * np.array([0.0, -s, c])
        self.g_n = -self.body[2]
        self.W = vehicle.axle_load(self.g_n)
        self.Q = 0.5 * self.W
        self.w_box = vehicle.sprung_load_per_axlebox(self.g_n)
        self.gyro = gyroscopic

    # -------- unpacking
    def unpack(self, u):
        u = np.asarray(u, dtype=float)
        ws = u[: 4 * N_WS].reshape(4, N_WS)
        bg = u[4 * N_WS: 4 * N_WS + 6].reshape(2, 3) * _SCALE_LEN
        cb = u[4 * N_WS + 6:] * _SCALE_LEN
        return ws, bg, cb

    def geometry(self, wsu):
        return self.geo.evaluate(wsu[1] * _SCALE_LEN, wsu[2] * _SCALE_LEN)

    def wheelset(self, k, wsu, bog, geo, frame, record=False):
        """Residual (6,) of wheelset k and the reaction on its bogie (Fx, Fy, Mz).

        ``geo`` = (z, roll, contacts) of this wheelset; ``frame`` = (mean rise, mean roll) of
        the bogie's two wheelsets: the frame follows them in bounce, pitch and roll (no
        secondary roll restraint), so the primary vertical springs only see the warp.
        """
        v, op = self.v, self.op
        x, y, psi, eps = wsu[:4] * _SCALE_LEN
        N = wsu[4:6] * self.Q
        a = v.semi_wheelbase if k % 2 == 0 else -v.semi_wheelbase
        xb, yb, psib = bog
        z, phi, contacts = geo
        ea = _axle(phi, psi)
        C = np.array([x, y, z])
        V = op.speed
        Om = V / self.geo.r0 * (1.0 + eps)
        F = v.wheelset_mass * self.body.copy()
        M = np.zeros(3)
        react = np.zeros(3)
        boxes = []
        dpsi = psi + a * self.k - psib
        dy = y + 0.5 * a * a * self.k - yb - a * psib
        for b in (v.primary_semi_spacing, -v.primary_semi_spacing):
            dx = x - xb - b * dpsi
            dz = b * (math.sin(phi) - frame[1])
            Fb = np.array([-v.primary_kx * dx, -v.primary_ky * dy,
                           -self.w_box - v.primary_kz * dz])
            F += Fb
            M += _cross(b * ea, Fb)
            react += np.array([-Fb[0], -Fb[1], a * (-Fb[1]) - b * (-Fb[0])])
            boxes.append(Fb)
        rec = []
        for side in (0, 1):
            for w, f in contacts[side]:
                p = np.array([x + f[2], f[3], f[4]])
                n = f[9:12]
                x1 = np.array([1.0, 0.0, 0.0]) - n[0] * n
                x1 /= np.linalg.norm(x1)
                x2 = _cross(n, x1)
                rel = p - C
                dv = Om * _cross(ea, rel) + np.array([V, 0.0, 0.0]) + _cross(self.om_f, p)
                xi1 = float(dv @ x1) / V
                xi2 = float(dv @ x2) / V
                spin = float((Om * ea + self.om_f) @ n) / V
                Nw = N[side] * w
                F1, F2, Mz = self.law(xi1, xi2, spin, Nw, f[7], f[8], op.friction, self.mat)
                Fc = Nw * n + F1 * x1 + F2 * x2
                F += Fc
                M += _cross(rel, Fc) + Mz * n
                if record:
                    rec.append(dict(side=side, weight=w, f=f, p=p, n=n, x1=x1, x2=x2, xi1=xi1,
                                    xi2=xi2, spin=spin, N=Nw, F1=F1, F2=F2, Mz=Mz, Fc=Fc))
        if self.gyro:
            H = v.wheelset_polar_inertia * Om * ea
            M -= _cross(self.om_f, H)
        r = np.concatenate([F / self.W, M / self.W])
        if record:
            return r, react, dict(x=x, y=y, z=z, roll=phi, psi=psi, eps=eps, Omega=Om,
                                  N=N, boxes=boxes, contacts=rec, axle=ea, C=C)
        return r, react

    def _wheelset_parts(self, ws, bg, ks=range(4), record=False):
        geos = {k: self.geometry(ws[k]) for k in sorted({2 * (i // 2) + m for i in ks
                                                          for m in (0, 1)})}
        out = {}
        for k in ks:
            k0 = 2 * (k // 2)
            frame = (0.5 * (geos[k0][0] + geos[k0 + 1][0]) - self.geo.z0,
                     0.5 * (math.sin(geos[k0][1]) + math.sin(geos[k0 + 1][1])))
            out[k] = self.wheelset(k, ws[k], bg[k // 2], geos[k], frame, record)
        return out

    def _assemble(self, parts, bg, cb):
        v = self.v
        yc, psic = cb
        out = np.empty(N_UNKNOWNS)
        bres = np.zeros((2, 3))
        for k in range(4):
            r, react = parts[k]
            out[k * N_WS:(k + 1) * N_WS] = r
            bres[k // 2] += react
        cres = np.zeros(2)
        for j, Xj in enumerate((v.bogie_semi_distance, -v.bogie_semi_distance)):
            xb, yb, psib = bg[j]
            dpsi = psib + Xj * self.k - psic
            dy = yb + 0.5 * Xj * Xj * self.k - yc - Xj * psic
            Fy = -2.0 * v.secondary_ky * dy
            bres[j, 1] += Fy + v.bogie_mass * self.body[1]
            bres[j, 2] += -v.secondary_yaw_stiffness * dpsi
            cres[0] -= Fy
            cres[1] += Xj * (-Fy) + v.secondary_yaw_stiffness * dpsi
            for b in (v.secondary_semi_spacing, -v.secondary_semi_spacing):
                Fx = -v.secondary_kx * (xb - b * dpsi)
                bres[j, 0] += Fx
                bres[j, 2] += -b * Fx
                cres[1] += -b * (-Fx)
        cres[0] += v.carbody_mass * self.body[1]
        out[4 * N_WS: 4 * N_WS + 6] = (bres / self.W).ravel()
        out[4 * N_WS + 6:] = cres / self.W
        return out

    def residual(self, u):
        ws, bg, cb = self.unpack(u)
        return self._assemble(self._wheelset_parts(ws, bg), bg, cb)

    def jacobian(self, u, h=1e-6):
        """Forward-difference Jacobian that re-evaluates only the bodies a column touches."""
        u = np.asarray(u, dtype=float)
        ws, bg, cb = self.unpack(u)
        base = self._wheelset_parts(ws, bg)
        r0 = self._assemble(base, bg, cb)
        J = np.empty((N_UNKNOWNS, N_UNKNOWNS))
        for i in range(N_UNKNOWNS):
            du = h * max(1.0, abs(u[i]))
            up = u.copy()
            up[i] += du
            wsp, bgp, cbp = self.unpack(up)
            if i < 4 * N_WS:
                j = i // N_WS // 2
                ks = (2 * j, 2 * j + 1) if (i % N_WS) in (1, 2) else (i // N_WS,)
            elif i < 4 * N_WS + 6:
                j = (i - 4 * N_WS) // 3
                ks = (2 * j, 2 * j + 1)
            else:
                ks = ()
            parts = dict(base)
            parts.update(self._wheelset_parts(wsp, bgp, ks))
            J[:, i] = (self._assemble(parts, bgp, cbp) - r0) / du
        return J


def initial_guess(vehicle: Vehicle) -> np.ndarray:
    u = np.zeros(N_UNKNOWNS)
    for k in range(4):
        u[k * N_WS + 4: k * N_WS + 6] = 1.0
    return u


def residual(u, vehicle, geometry, op, material=None, law="fastsim", curvature=None):
    """Scaled equilibrium residual (forces / axle load, moments / (axle load · 1 m))."""
    k = 1.0 / op.radius if curvature is None else curvature
    return _Model(vehicle, geometry, op, material or Material(), law, k).residual(u)


def _solve_once(model, u0, tol):
    sol = root(model.residual, u0, jac=model.jacobian, method="hybr",
               options={"xtol": 1e-12, "maxfev": 400})
    r = model.residual(sol.x)
    rmax = float(np.max(np.abs(r)))
    ok = np.all(np.isfinite(r)) and rmax <= tol and np.all(sol.x[_N_INDEX] > 0.0)
    return ok, sol.x, rmax, sol.nfev, sol.message


def _table_cell(geometry) -> float | None:
    """Lateral-shift step of a tabulated geometry in unknown units (mm); None if analytic."""
    y = getattr(geometry, "y", None)
    if not hasattr(geometry, "points") or y is None or np.size(y) < 2:
        return None
    return float(np.min(np.diff(y))) / _SCALE_LEN


def _solutions(solve, model, u0, restarts):
    """Solutions of ``model`` by ``solve(u)`` from ``u0`` and, when that stalls, from the
    stalled state with one wheelset's lateral shift moved by each of ``restarts`` table cells
    (the wheelsets in the order of their largest equation residual there).

    The contact table is interpolated linearly and the creep laws saturate, so the residual is
    only piecewise smooth; where the slopes on the two sides of a table node differ strongly (a
    contact moving to the flange root) MINPACK's dogleg can stall at a local minimum of |r|
    while a root lies a few cells away (docs/theory/curving.md §6.1).
    ``solve`` returns ``(ok, u, rmax, nfev, message)`` (:func:`_solve_once`, :func:`_broyden`).
    Yields ``(ok, u, rmax, nfev, message, restart)``: first the plain try, then every converged
    restart, ``restart`` = (wheelset, cells) or None for the plain try."""
    first = solve(u0)
    yield (*first, None)
    cell = _table_cell(model.geo)
    stalled = first[1]
    r = model.residual(stalled)
    if first[0] or cell is None or not np.all(np.isfinite(r)):
        return
    order = np.argsort(-np.max(np.abs(r[: 4 * N_WS].reshape(4, N_WS)), axis=1), kind="stable")
    for cells in restarts:
        for k in order:
            u = np.array(stalled, dtype=float)
            u[_Y_INDEX[k]] += cells * cell
            try:
                ok, un, rmax, nfev, msg = solve(u)
            except ValueError:  # the iteration left the table
                continue
            if ok:
                yield ok, un, rmax, nfev, msg, (int(k), int(cells))


def _first_solution(solutions):
    """The first converged entry of :func:`_solutions`, else its first (failed) entry."""
    first = None
    for entry in solutions:
        if entry[0]:
            return entry
        first = first or entry
    return first


def _restart_note(restart) -> str:
    return "" if restart is None else (f", restarted with wheelset {restart[0]} moved "
                                       f"{restart[1]:+d} table cells")


def _broyden(model, u, J, tol, maxit):
    """Good-Broyden iterations from the predictor's Jacobian J (rank-one updates)."""
    u = np.array(u, dtype=float)
    r = model.residual(u)
    Jinv = np.linalg.inv(J)
    for it in range(1, maxit + 1):
        du = -Jinv @ r
        un = u + du
        rn = model.residual(un)
        dr = rn - r
        den = du @ Jinv @ dr
        if den != 0.0:
            Jinv += np.outer(du - Jinv @ dr, du @ Jinv) / den
        u, r = un, rn
        rmax = float(np.max(np.abs(r)))
        if rmax <= tol:
            ok = bool(np.all(u[_N_INDEX] > 0.0))
            return ok, u, rmax, it + 1, "Broyden converged" if ok else "a wheel unloads"
    return False, u, float(np.max(np.abs(r))), maxit + 1, f"Broyden: {maxit} iterations"


def _where(u):
    ws = np.asarray(u[: 4 * N_WS]).reshape(4, N_WS)
    return "; ".join(f"ws{k}: y={w[1]:.3f} mm psi={w[2]:.3f} mrad N={w[4]:.3f},{w[5]:.3f} Q"
                     for k, w in enumerate(ws))


def solve_curving(vehicle: Vehicle, geometry, op: Operating, material: Material | None = None,
                  options: CurvingOptions | None = None, u0=None,
                  progress=None) -> CurvingSolution:
    """Steady curving by continuation in curvature from straight track (module docstring).

    ``progress``: optional :class:`railsqueal.progress.Progress`, advanced once per solve
    (continuation steps, halvings, predictor, final law) with its radius, function
    evaluations and max residual.
    """

    def name(law):
        return law if isinstance(law, str) else getattr(law, "__name__", repr(law))

    def report(what, k, nfev, rmax, ok=True, why="", then="step halved"):
        if progress is not None:
            radius = f"{1.0 / k:.1f} m" if k > 0 else "inf"
            why = " ".join(str(why).split())
            why = why if len(why) <= 100 else why[:99] + "…"
            state = "" if ok else f"; failed ({why}), {then}"
            progress.update(1, f"{what} R = {radius}: {nfev} evaluations, max residual "
                               f"{rmax:.2e}{state}")

    material = material or Material()
    opt = options or CurvingOptions()
    k_target = 0.0 if not math.isfinite(op.radius) else 1.0 / op.radius
    u = initial_guess(vehicle) if u0 is None else np.array(u0, dtype=float)
    path = []
    k_done = 0.0 if u0 is None else k_target
    step = (k_target - k_done) / max(1, opt.continuation_steps)
    halvings = 0
    while k_done < k_target - 1e-15:
        k_try = min(k_target, k_done + step)
        m = _Model(vehicle, geometry, op, material, opt.continuation_law, k_try, opt.gyroscopic)
        try:
            ok, un, rmax, nfev, msg = _solve_once(m, u, max(opt.tolerance, 1e-9))
        except ValueError as e:  # outside the contact table etc.
            ok, un, rmax, nfev, msg = False, u, np.inf, 0, str(e)
        report(f"continuation ({name(opt.continuation_law)})", k_try, nfev, rmax, ok, msg)
        if ok:
            path.append((k_try, "continuation", nfev))
            u, k_done = un, k_try
            step = min(step * 1.5, k_target - k_done) if k_target > k_done else step
            continue
        halvings += 1
        if halvings > opt.max_halvings:
            raise CurvingError(
                f"no equilibrium at R = {1.0 / k_try:.1f} m (continuation from R = "
                f"{(1.0 / k_done) if k_done > 0 else math.inf:.1f} m, law "
                f"{opt.continuation_law!r}) after {opt.max_halvings} step halvings: "
                f"max residual {rmax:.3e} of the axle load; {msg}; last state {_where(un)}")
        step *= 0.5
    m = _Model(vehicle, geometry, op, material, opt.final_law, k_target, opt.gyroscopic)
    expensive = isinstance(opt.final_law, str) and opt.final_law in opt.expensive_laws
    restart = None
    tried = (f" (also restarted with each wheelset's lateral shift moved by "
             f"{list(opt.restart_shifts_cells)} contact-table cells)")
    try:
        if expensive:
            # the predictor's first root (plain, else restarted), Broyden on the final law
            # from it; if that stalls too, the final law's own hybrid solve from the
            # continuation state, restarted the same way (costly: only on failure)
            mp = _Model(vehicle, geometry, op, material, opt.predictor_law, k_target,
                        opt.gyroscopic)
            okp, up, rp, nfp, msgp, restart = _first_solution(_solutions(
                lambda v: _solve_once(mp, v, opt.tolerance), mp, u, opt.restart_shifts_cells))
            if not okp:
                raise CurvingError(f"predictor law {opt.predictor_law!r} at R = {op.radius} m: "
                                   f"max residual {rp:.3e}; {msgp}{tried}")
            path.append((k_target, "predictor" + _restart_note(restart), nfp))
            report(f"predictor ({name(opt.predictor_law)}){_restart_note(restart)}",
                   k_target, nfp, rp)
            ok, un, rmax, nfev, msg = _broyden(m, up, mp.jacobian(up), opt.tolerance,
                                               opt.max_broyden)
            restart = None
        if not (expensive and ok):
            if expensive:
                report(f"final ({name(opt.final_law)}) by Broyden", k_target, nfev, rmax,
                       False, msg, then="the final law's own solve follows")
            ok, un, rmax, nfev, msg, restart = _first_solution(_solutions(
                lambda v: _solve_once(m, v, opt.tolerance), m, u, opt.restart_shifts_cells))
    except ValueError as e:
        ok, un, rmax, nfev, msg = False, u, np.inf, 0, str(e)
    if not ok:
        raise CurvingError(
            f"final law {opt.final_law!r} at R = {op.radius} m, mu = {op.friction}: no "
            f"equilibrium from the continuation state (max residual {rmax:.3e} of the axle "
            f"load; {msg}); last state {_where(un)}")
    path.append((k_target, "final" + _restart_note(restart), nfev))
    report(f"final ({name(opt.final_law)}){_restart_note(restart)}", k_target, nfev, rmax)
    return CurvingSolution(u=un, curvature=k_target, theta=m.th, law=opt.final_law,
                           residual_max=rmax, vehicle=vehicle, operating=op, path=path)


def wheelset_details(sol: CurvingSolution, geometry, k: int, material: Material | None = None):
    """Recorded state of wheelset k at a solution (positions, contacts, axlebox forces)."""
    m = _Model(sol.vehicle, geometry, sol.operating, material or Material(), sol.law,
               sol.curvature)
    ws, bg, _ = m.unpack(sol.u)
    r, _, d = m._wheelset_parts(ws, bg, (k,), record=True)[k]
    d["residual"] = r
    d["axle_load"] = m.W
    d["body_force"] = sol.vehicle.wheelset_mass * m.body
    return d
