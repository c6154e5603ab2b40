"""Wheelset contact geometry for the curving solver: a table over (yaw, lateral shift).

The rigid contact geometry of :mod:`railsqueal.geometry.contact` (``solve_contact``) is
tabulated once on a grid of yaw angles ψ_j and lateral shifts y_i. A query (y, ψ) uses the four
surrounding nodes with bilinear weights w_k. The wheelset height z and roll φ are interpolated
bilinearly (they are continuous). On each wheel the four nodal contact points are grouped by
their position s on the wheel profile (rigid table: points closer than ``branch_gap`` = 2 mm
form one branch; elastic table: points in the same zone of the wheel, tread or flange, form
one branch, so the conformal flange root and flank make one contact): within a branch the
point data are averaged with the weights; where the contact jumps between nodes (tread →
flange root → flange, the jumps of the S1002/UIC60 pair) two branches remain and carry the
fractions W_1, W_2 (W_1 + W_2 = 1) of that wheel's normal force. This is
a regularised two-point contact: across one table interval the load passes linearly from one
contact point to the other (documented in docs/theory/curving.md; the width of the transition
is the table spacing, 0.1 mm by default, comparable with the elastic approach of a
Hertz contact, ~0.05–0.1 mm).

A constant-conicity geometry (:class:`ConicalGeometry`) with the same interface serves the
linear closed-form check (docs/validation/curving.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from railsqueal.geometry.contact import TrackWheelset, centred_height, solve_contact

__all__ = ["ContactTable", "ConicalGeometry", "build_contact_table", "POINT_FIELDS"]

#: per-point data in this order (s, eta: wheel/rail lateral position; X, Y, Z: contact point in
#: the wheelset's local track frame relative to (x_w, 0, 0); r rolling radius; gamma contact
#: angle (track); A, B Hertz curvatures; nx, ny, nz unit normal into the wheel)
POINT_FIELDS = ("s", "eta", "X", "Y", "Z", "r", "gamma", "A", "B", "nx", "ny", "nz")
_NF = len(POINT_FIELDS)


@dataclass
class ContactTable:
    """Tabulated rigid contact geometry; ``points`` has shape (2, n_psi, n_y, n_fields)."""

    y: np.ndarray
    psi: np.ndarray
    z: np.ndarray  #: (n_psi, n_y) axle-centre height, m
    roll: np.ndarray  #: (n_psi, n_y) roll angle, rad
    points: np.ndarray
    z0: float  #: axle-centre height of the centred wheelset, m
    r0: float
    branch_gap: float = 2.0e-3
    #: elastic tables: nodal points group by wheel zone (tread s >= zone_boundary, flange
    #: s < zone_boundary) instead of by ``branch_gap``; None for rigid tables
    zone_boundary: float | None = None

    def to_datasets(self) -> dict:
        """{name: (array, units, description)} for caching the table as a stage artifact."""
        return {
            "table/lateral_shift": (self.y, "m", "table nodes y"),
            "table/yaw_angle": (self.psi, "rad", "table nodes psi"),
            "table/z": (self.z, "m", "axle-centre height (n_psi, n_y)"),
            "table/roll": (self.roll, "rad", "roll (n_psi, n_y)"),
            "table/points": (self.points, "SI", "contact data (side, n_psi, n_y, field): "
                             + ", ".join(POINT_FIELDS) + " (SI)"),
            "table/z0": (np.array(self.z0), "m", "centred axle-centre height"),
            "table/r0": (np.array(self.r0), "m", "nominal rolling radius"),
            "table/zone_boundary": (np.array(np.nan if self.zone_boundary is None
                                             else self.zone_boundary), "m",
                                    "tread/flange zone boundary on the wheel for grouping the "
                                    "points of an elastic table (NaN: rigid table, 2 mm "
                                    "proximity grouping)"),
        }

    @classmethod
    def from_datasets(cls, d: dict) -> ContactTable:
        """Inverse of :meth:`to_datasets` (values may be arrays or (array, units, desc))."""
        from railsqueal.io import dataset_array

        g = {k: dataset_array(d, k) for k in d}
        if g["table/points"].shape[-1] != _NF:
            raise ValueError(f"table/points: last axis {g['table/points'].shape[-1]}, "
                             f"expected {_NF} fields {POINT_FIELDS}")
        zb = float(g["table/zone_boundary"]) if "table/zone_boundary" in g else math.nan
        return cls(y=g["table/lateral_shift"], psi=g["table/yaw_angle"], z=g["table/z"],
                   roll=g["table/roll"], points=g["table/points"], z0=float(g["table/z0"]),
                   r0=float(g["table/r0"]), zone_boundary=None if math.isnan(zb) else zb)

    def _locate(self, grid, v, name):
        if not (grid[0] - 1e-12 <= v <= grid[-1] + 1e-12):
            keys = {"y": "table_lateral_shift_min_m / _max_m",
                    "psi": "table_yaw_min_mrad / _max_mrad"}[name]
            raise ValueError(
                f"{name}={v!r} outside the contact table [{grid[0]!r}, {grid[-1]!r}] "
                f"(enlarge curving.{keys})")
        if grid.size == 1:
            return 0, 0.0
        i = min(max(int(np.searchsorted(grid, v)) - 1, 0), grid.size - 2)
        t = (v - grid[i]) / (grid[i + 1] - grid[i])
        return i, min(max(float(t), 0.0), 1.0)

    def evaluate(self, y: float, psi: float):
        """(z, roll, contacts) with contacts[side] = list of (weight, field array)."""
        i, ty = self._locate(self.y, y, "y")
        if self.psi.size == 1:
            corners = [(0, i, 1.0 - ty), (0, i + 1, ty)]
        else:
            j, tp = self._locate(self.psi, psi, "psi")
            corners = [(j, i, (1 - ty) * (1 - tp)), (j, i + 1, ty * (1 - tp)),
                       (j + 1, i, (1 - ty) * tp), (j + 1, i + 1, ty * tp)]
        z = sum(w * self.z[jj, ii] for jj, ii, w in corners)
        roll = sum(w * self.roll[jj, ii] for jj, ii, w in corners)
        contacts = []
        for side in (0, 1):
            pts = [(w, self.points[side, jj, ii]) for jj, ii, w in corners if w > 0.0]
            pts.sort(key=lambda p: p[1][0])
            branches = []
            zb = self.zone_boundary
            for w, p in pts:
                if zb is not None:
                    same = bool(branches) and (p[0] < zb) == (branches[-1][2] < zb)
                else:
                    same = bool(branches) and abs(p[0] - branches[-1][2]) < self.branch_gap
                if same:
                    b = branches[-1]
                    b[0] += w
                    b[1] += w * p
                    b[2] = p[0]
                else:
                    branches.append([w, w * p, p[0]])
            out = []
            for w, acc, _ in branches:
                f = acc / w
                n = f[9:12]
                f[9:12] = n / math.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
                out.append((w, f))
            contacts.append(out)
        return z, roll, contacts


def _point_array(cp) -> np.ndarray:
    return np.array([cp.s, cp.eta, cp.X, cp.Y, cp.Z, cp.rolling_radius, cp.gamma_track, cp.A,
                     cp.B, *cp.normal])


def _table_row(geom: TrackWheelset, y: np.ndarray, p: float, elastic):
    """Rigid (or elastic equivalent) contact data of one yaw angle over the lateral shifts.

    One BLAS thread: rows run in parallel processes, and oversubscribed OpenBLAS threads slow
    the small dense solves of the elastic contact by orders of magnitude.
    """
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        return _table_row_1(geom, y, p, elastic)


def _table_row_1(geom, y, p, elastic):
    z = np.empty(y.size)
    roll = np.empty(y.size)
    pts = np.empty((2, y.size, _NF))
    for i, yy in enumerate(y):
        sol = solve_contact(geom, float(yy), float(p))
        z[i] = sol.z
        roll[i] = sol.roll
        for side in (0, 1):
            if elastic is None:
                cp = sol.primary[side]
            else:
                from railsqueal.curving.elastic_contact import wheel_patch

                e = tuple(elastic)
                load, material = e[0], e[1]
                per_axis = e[2] if len(e) > 2 else 6.0
                solver = e[3] if len(e) > 3 else "dense"
                try:
                    cp = wheel_patch(geom, float(yy), float(p), side, load, material, sol=sol,
                                     elements_per_semi_axis=per_axis,
                                     normal_solver=solver)[2]
                except RuntimeError as exc:  # non-convergence: say where, as a clean error
                    raise ValueError(
                        f"elastic contact of the {('inner', 'outer')[side]} wheel at lateral "
                        f"shift y={yy:.6g} m, yaw psi={p:.6g} rad (curving table): {exc}; "
                        "try curving.elastic_elements_per_semi_axis or contact_model: rigid"
                    ) from exc
            pts[side, i] = _point_array(cp)
    return z, roll, pts


def build_contact_table(geom: TrackWheelset, y: np.ndarray, psi: np.ndarray, elastic=None,
                        workers: int = 1, progress=None) -> ContactTable:
    """Tabulate the contact over the lateral shifts ``y`` and yaw angles ``psi`` (m, rad).

    ``elastic=None``: the rigid contact points of ``solve_contact`` with their Hertz
    curvatures. ``elastic=(wheel_load_N, material[, elements_per_semi_axis[,
    normal_solver]])`` (normal_solver "dense" or "fft_cg", see
    :func:`railsqueal.curving.elastic_contact.wheel_patch`): every wheel's contact is
    the equivalent point of the elastic (non-Hertzian) normal contact of
    :mod:`.elastic_contact` at that vertical wheel load. ``workers`` > 1 spreads the yaw rows
    over processes. ``progress``: optional :class:`railsqueal.progress.Progress`, advanced by
    one per yaw row (in the order the rows finish; the table does not depend on it).
    """
    y = np.asarray(y, dtype=float)
    psi = np.asarray(psi, dtype=float)
    if y.ndim != 1 or y.size < 2 or np.any(np.diff(y) <= 0):
        raise ValueError(f"table lateral shifts y: expected >= 2 increasing values, got {y!r}")
    if psi.ndim != 1 or psi.size < 1 or np.any(np.diff(psi) <= 0):
        raise ValueError(f"table yaw angles psi: expected increasing values, got {psi!r}")
    if int(workers) < 1:
        raise ValueError(f"workers={workers!r}: expected a positive integer")
    z = np.empty((psi.size, y.size))
    roll = np.empty_like(z)
    pts = np.empty((2, psi.size, y.size, _NF))

    def done(j):
        if progress is not None:
            progress.update(1, f"yaw {1e3 * float(psi[j]):.1f} mrad")

    if int(workers) > 1 and psi.size > 1:
        from concurrent.futures import ProcessPoolExecutor, as_completed

        rows = [None] * psi.size
        with ProcessPoolExecutor(max_workers=int(workers)) as ex:
            futures = {ex.submit(_table_row, geom, y, float(p), elastic): j
                       for j, p in enumerate(psi)}
            for fut in as_completed(futures):
                j = futures[fut]
                rows[j] = fut.result()
                done(j)
    else:
        rows = []
        for j, p in enumerate(psi):
            rows.append(_table_row(geom, y, float(p), elastic))
            done(j)
    for j, (zr, rr, pr) in enumerate(rows):
        z[j], roll[j], pts[:, j] = zr, rr, pr
    zone = None
    if elastic is not None:
        from railsqueal.geometry.profiles import S1002_TREAD_FLANGE_JOINT

        zone = S1002_TREAD_FLANGE_JOINT
    return ContactTable(y=y, psi=psi, z=z, roll=roll, points=pts, z0=centred_height(geom),
                        r0=geom.r0, zone_boundary=zone)


@dataclass(frozen=True)
class ConicalGeometry:
    """Conical wheels (constant conicity λ) on knife-edge rails: Boocock's linear model.

    Contact at Y = ±l0 + y, Z = 0, X = 0; radius r0 ± λ y (+ inner); contact angle γ on both
    wheels (normal tilted to the track centre; default atan λ, None; ``contact_angle=0`` gives
    the classical linear model whose normal forces have no lateral component, as in Boocock
    1969); roll φ = λ y / l0; Hertz curvatures fixed.
    """

    conicity: float = 0.15
    l0: float = 0.75
    r0: float = 0.46
    A: float = 1.087  #: ≈ 1/(2 r0)
    B: float = 3.0  #: typical tread/crown value, 1/m
    contact_angle: float | None = None  #: rad; None = atan(conicity)

    @property
    def z0(self) -> float:
        return self.r0

    def evaluate(self, y: float, psi: float):
        lam = self.conicity
        g = float(np.arctan(lam)) if self.contact_angle is None else float(self.contact_angle)
        out = []
        for sgn in (1.0, -1.0):
            f = np.array([0.0, 0.0, 0.0, sgn * self.l0 + y, 0.0, self.r0 + sgn * lam * y, g,
                          self.A, self.B, 0.0, -sgn * np.sin(g), np.cos(g)])
            out.append([(1.0, f)])
        return self.r0, lam * y / self.l0, out
