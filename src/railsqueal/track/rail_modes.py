"""Modal basis of the cyclic rail on a Winkler bedding (paper Section 3.2-3.3, Eq. 21-23).

For a uniform prism on a uniform bedding, the modes of the cyclic rail of length L are exactly
``U_b(y, z) e^{i k_j x}`` with k_j = 2 pi j / L (DESIGN.md §5): one section eigenproblem per
wavenumber (``railsqueal.fem.waveguide``). With the real form (axial DOFs times i), each real
eigenvector v of wavenumber k_j > 0 gives the cos/sin pair

    c:  w_yz = v_yz cos(k x),  w_x = -v_x sin(k x)
    s:  w_yz = v_yz sin(k x),  w_x =  v_x cos(k x)

and j = 0 gives one mode w = v (uniform in x). Mass normalisation over the rail
(Eq. 23, theta^T M theta = I): (L/2) v^T M v = 1 for j > 0 and L v^T M v = 1 for j = 0;
Eq. (22) holds with omega_r the section eigenfrequencies (K + K_W includes the bedding).

Winkler bedding (DESIGN.md §5): the paper's 43.7 MN/m and 12.6 kNs/m "equivalent to discrete
rail supports", read either per metre of rail (N/m^2, N s/m^2: default) or per support at the
sleeper spacing (divided by the spacing); spread uniformly over the foot underside (divided by
the foot width) to give the surface values of Eq. (13). Tangential (X, Y) values: "10 % and
80 % of the previous values": stiffness 10 % and damping 80 % in both tangential directions
(default), or longitudinal 10 % and lateral 80 % for both stiffness and damping.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railsqueal.fem.axisymmetric import eigen_residual
from railsqueal.fem.waveguide import (
    SectionMesh,
    WaveguideMatrices,
    assemble_bedding,
    assemble_waveguide,
    rigid_section_participation,
    solve_wavenumber,
)

__all__ = ["bedding_surface_values", "RailModes", "compute_rail_modes", "WAVE_TYPES"]

WAVE_TYPES = ("extension", "lateral", "vertical", "torsion", "other")
READINGS = ("per_metre", "per_support")
RATIO_READINGS = ("stiffness10_damping80", "longitudinal10_lateral80")


def bedding_surface_values(vertical_stiffness: float, vertical_damping: float, *,
                           reading: str = "per_metre", support_spacing: float = 0.6,
                           ratio_reading: str = "stiffness10_damping80",
                           foot_width: float = 0.150):
    """Surface stiffness and damping (X, Y, Z) of the bedding, N/m^3 and N s/m^3.

    vertical_stiffness / vertical_damping: the paper's values; per metre of rail (N/m^2,
    N s/m^2) if reading == "per_metre", per support (N/m, N s/m) if "per_support".
    """
    if reading not in READINGS:
        raise ValueError(f"winkler_reading: expected one of {READINGS}, got {reading!r}")
    if ratio_reading not in RATIO_READINGS:
        raise ValueError(
            f"tangential_ratio_reading: expected one of {RATIO_READINGS}, got {ratio_reading!r}")
    for name, v in (("winkler_vertical_stiffness", vertical_stiffness),
                    ("winkler_vertical_damping", vertical_damping)):
        if not (np.isfinite(v) and v >= 0):
            raise ValueError(f"{name}: expected a finite value >= 0, got {v}")
    if not support_spacing > 0:
        raise ValueError(f"support_spacing_m: expected > 0, got {support_spacing}")
    kz, cz = float(vertical_stiffness), float(vertical_damping)
    if reading == "per_support":
        kz, cz = kz / support_spacing, cz / support_spacing
    if ratio_reading == "stiffness10_damping80":
        k = np.array([0.1, 0.1, 1.0]) * kz
        c = np.array([0.8, 0.8, 1.0]) * cz
    else:  # longitudinal (X) 10 %, lateral (Y) 80 %, for both
        k = np.array([0.1, 0.8, 1.0]) * kz
        c = np.array([0.1, 0.8, 1.0]) * cz
    return k / foot_width, c / foot_width


@dataclass
class RailModes:
    """Modal basis of the cyclic rail, ordered by wavenumber index j, then (c, s), branch.

    Per mode r: j[r], k[r] (rad/m), branch[r] (ascending frequency within j), kind[r]
    (0: j = 0 uniform, 1: cos "c", 2: sin "s"), omega[r] (rad/s), wave_type[r] (index into
    WAVE_TYPES, from the rigid-section participation of the branch).
    block_ptr: start of each j block in the mode list (len n_blocks + 1).
    rail_loss_factor: eta of the optional modal damping of the rail's own modes, zeta = eta/2
    (config ``track.rail_loss_factor``; 0 = the paper's model); applied by
    ``moving_frame.modal_matrices`` (docs/theory/rail.md §4a).
    V: (n_dof, n_branches_total) the real-form section vectors of each (j, branch), normalised
    so that the modes are mass-normalised over L; branch_of_mode[r] indexes its column.
    """

    length: float
    j: np.ndarray
    k: np.ndarray
    branch: np.ndarray
    kind: np.ndarray
    omega: np.ndarray
    wave_type: np.ndarray
    block_ptr: np.ndarray
    V: np.ndarray
    branch_of_mode: np.ndarray
    mesh: SectionMesh
    mats: WaveguideMatrices
    rail_loss_factor: float = 0.0
    #: largest relative eigen-residual |K v - w^2 M v| / |w^2 M v| over the wavenumbers
    residual_max: float = 0.0

    @property
    def n_modes(self) -> int:
        return int(self.omega.size)

    @property
    def frequency_hz(self) -> np.ndarray:
        return self.omega / (2 * np.pi)


def _classify(mesh, mats, V):
    P = rigid_section_participation(mesh, mats, V)
    t = np.argmax(P, axis=1)
    t[P.max(axis=1) < 0.5] = 4
    return t


def compute_rail_modes(mesh: SectionMesh, *, youngs_modulus: float, poisson_ratio: float,
                       density: float, length: float, f_max_hz: float,
                       stiffness_per_area, damping_per_area, margin: float = 0.1,
                       j_max: int | None = None, stop_after: int = 3,
                       mats: WaveguideMatrices | None = None,
                       rail_loss_factor: float = 0.0, progress=None) -> RailModes:
    """All modes of the cyclic rail with f <= f_max_hz (1 + margin).

    Wavenumbers j = 0, 1, ... are solved until ``stop_after`` consecutive j have no eigenvalue
    below the cut (the lowest branch, vertical/lateral bending, rises monotonically), or until
    j_max. Deterministic (dense LAPACK or ARPACK with a fixed start vector; signs normalised).
    rail_loss_factor: eta in [0, 0.5), stored on the result; the modal damping 2 zeta_i omega_i
    = eta omega_i it implies is added by ``moving_frame.modal_matrices`` (the modes themselves,
    being undamped, do not depend on it).
    ``progress``: optional :class:`railsqueal.progress.Progress`, advanced once per wavenumber
    with its mode count and relative eigen-residual (the largest: ``RailModes.residual_max``).
    """
    if not (np.isfinite(rail_loss_factor) and 0.0 <= rail_loss_factor < 0.5):
        raise ValueError(f"rail_loss_factor: expected 0 <= eta < 0.5, got {rail_loss_factor}")
    if not length > 0:
        raise ValueError(f"rail_length_m: expected > 0, got {length}")
    if not f_max_hz > 0:
        raise ValueError(f"f_max_hz: expected > 0, got {f_max_hz}")
    if not 0 <= margin <= 2:
        raise ValueError(f"frequency_margin: expected 0 ... 2, got {margin}")
    if mats is None:
        mats = assemble_waveguide(mesh, youngs_modulus, poisson_ratio, density)
    KW, CW = assemble_bedding(mesh, stiffness_per_area, damping_per_area)
    mats = mats.with_bedding(KW, CW)
    w_cut = 2 * np.pi * f_max_hz * (1 + margin)
    cols, rows = [], []  # section vectors; mode records
    res_max = 0.0
    empty = 0
    jj = 0
    while True:
        if j_max is not None and jj > j_max:
            break
        kj = 2 * np.pi * jj / length
        w, V = solve_wavenumber(mats, kj, w_cut)
        res = eigen_residual(mats.stiffness_real(kj), mats.M, w**2, V) if w.size else 0.0
        res_max = max(res_max, res)
        if progress is not None:
            progress.update(1, f"j = {jj}: {w.size} branches, residual {res:.1e}")
        if w.size == 0:
            empty += 1
            if empty >= stop_after:
                break
            jj += 1
            continue
        empty = 0
        types = _classify(mesh, mats, V)
        scale = np.sqrt(1.0 / length) if jj == 0 else np.sqrt(2.0 / length)
        base = sum(c.shape[1] for c in cols)
        cols.append(V * scale)
        kinds = (0,) if jj == 0 else (1, 2)
        for kd in kinds:
            for b in range(w.size):
                rows.append((jj, kj, b, kd, w[b], types[b], base + b))
        jj += 1
    rec = np.array(rows, dtype=float).reshape(-1, 7)
    j = rec[:, 0].astype(np.int64)
    block_ptr = np.concatenate([[0], np.flatnonzero(np.diff(j)) + 1, [j.size]]).astype(np.int64)
    Vall = np.hstack(cols) if cols else np.zeros((mats.n_dof, 0))
    return RailModes(length=float(length), j=j, k=rec[:, 1], branch=rec[:, 2].astype(np.int64),
                     kind=rec[:, 3].astype(np.int64), omega=rec[:, 4],
                     wave_type=rec[:, 5].astype(np.int64), block_ptr=block_ptr, V=Vall,
                     branch_of_mode=rec[:, 6].astype(np.int64), mesh=mesh, mats=mats,
                     rail_loss_factor=float(rail_loss_factor), residual_max=res_max)
