"""The `wheelset-modes` stage kernel: geometry -> mesh -> harmonic modes -> Eq. (2) matrices.

``compute(wheelset_cfg, f_max_hz, materials)`` returns ``{name: (array, units, description)}``
for the lead's HDF5 writer (DESIGN.md §2).  No I/O here.  Config keys: see
the ``wheelset`` section of ``src/railsqueal/schemas/config.schema.json``.
"""

from __future__ import annotations

import numpy as np

from railsqueal.config import section_defaults
from railsqueal.fem import axisymmetric as ax
from railsqueal.progress import note, task
from railsqueal.wheelset import modes as wmod
from railsqueal.wheelset import rotation as rot
from railsqueal.wheelset.geometry import WheelsetGeometry
from railsqueal.wheelset.mesh import Material, mesh_wheelset

__all__ = ["compute", "DEFAULT_DAMPING", "part_direction", "web_line_points"]

#: Defaults of the ``wheelset`` config section, read from the one config schema. The modal
#: damping ratios per family (dominating part) are there: railway wheels are very lightly
#: damped, ~1e-4 for axial wheel modes with n >= 2, ~1e-3 for others, of order 1e-2 where the
#: axle participates.  Cited: D. J. Thompson, Railway Noise and Vibration: Mechanisms, Modelling
#: and Means of Control, Elsevier, Oxford, UK, 2009 (the paper's ref. [4]) — NOT verified: quoted
#: from memory, no readable copy of the book's values was found (search 2026-12-13); treat as
#: order-of-magnitude assumptions (see the schema description).
_DEFAULTS = section_defaults("wheelset")
DEFAULT_DAMPING = dict(_DEFAULTS["modal_damping"])
_MESH_KEYS = {k: _DEFAULTS[k] for k in ("mesh_size_m", "tread_size_factor",
                                         "tread_refine_distance_m", "corner_size_factor")}
_STEEL = section_defaults("materials")["steel"]


def _material(materials) -> Material:
    m = materials or {}
    if "steel" in m:
        m = m["steel"]
    try:
        m = {**_STEEL, **m}
        return Material(E=float(m["youngs_modulus_pa"]), nu=float(m["poisson_ratio"]),
                        rho=float(m["density_kg_m3"]))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"materials: expected numbers youngs_modulus_pa, poisson_ratio, "
                         f"density_kg_m3, got {m!r}") from exc


def half_symmetry(wm) -> dict | None:
    """Symmetry data for :func:`railsqueal.wheelset.modes.compute_modes` (None if the mesh is
    not mirrored)."""
    if wm.mirror is None:
        return None
    ne = wm.n_half_elements
    mh = ax.assemble(wm.nodes[: wm.n_half_nodes], wm.tri6[:ne], wm.E[:ne], wm.nu[:ne],
                     wm.rho[:ne])
    return {"mats_half": mh, "mirror": wm.mirror}


def part_direction(basis, wm, part_label) -> np.ndarray:
    """Direction label a/r/t of the motion *of the dominating part* (for the paper's Table 6
    names "axial axle", "radial axle", which describe the axle, not the rim).

    From the kinetic energy of the part's elements (axle, wheels or discs; the whole body for
    'combined'): 't' for the n = 0 torsional family (sin, U_θ only); 'a' when the axial energy
    ∫ρU_y² exceeds the transverse one ∫ρ(U_r² + U_θ²) (extension, axial wheel/disc motion);
    else 'r' (bending for n = 1, breathing/ovalling for n = 0, >= 2) — for a slender axle
    U_r and U_θ of a bending mode are of equal size, so they are not separated.
    """
    codes = {"axle": 0, "wheel": 1, "disc": 2}
    out = np.empty(basis.n_modes, dtype=object)
    U = basis.U
    for name in ("axle", "wheel", "disc", "combined"):
        j = np.nonzero(np.asarray(part_label) == name)[0]
        if j.size == 0:
            continue
        rho = wm.rho if name == "combined" else np.where(wm.part == codes[name], wm.rho, 0.0)
        M = ax.scalar_mass(wm.nodes, wm.tri6, rho)
        e = np.stack([np.einsum("nj,nj->j", U[:, c, j], M @ U[:, c, j]) for c in range(3)])
        out[j] = np.where(e[2] > e[0] + e[1], "a", "r")
    tors = (basis.n == 0) & (basis.kind == 1)
    out[tors] = "t"
    return out.astype(str)


def web_line_points(geom, samples: int = 41) -> np.ndarray:
    """(p, 2) meridian points (r, y) of the +Y wheel: the web centre line from the hub to the
    rim, then radially through the rim centre to the taping-line radius (for plots like the
    paper's Fig. 8)."""
    y_tl = geom.taping_line_half_distance_m
    t = np.linspace(0.0, 1.0, samples)
    r_web = geom.hub_outer_radius_m + t * (geom.rim_inner_radius_m - geom.hub_outer_radius_m)
    y_web = y_tl + geom.web_s_hub_m + t * (geom.web_s_rim_m - geom.web_s_hub_m)
    nr = max(3, samples // 4)
    r_rim = np.linspace(geom.rim_inner_radius_m, geom.nominal_radius_m - 1e-3, nr)[1:]
    y_rim = np.full(r_rim.size, y_tl + geom.web_s_rim_m)
    return np.column_stack([np.concatenate([r_web, r_rim]), np.concatenate([y_web, y_rim])])


def compute(wheelset_cfg: dict | None, f_max_hz: float, materials: dict | None = None) -> dict:
    """Run the wheelset stage; returns {name: (array, units, description)}."""
    cfg = dict(wheelset_cfg or {})
    mesh_opts = {k: float(cfg.pop(k, v)) for k, v in _MESH_KEYS.items()}
    rigid_treatment = cfg.pop("rigid_body_treatment", _DEFAULTS["rigid_body_treatment"])
    damping = dict(DEFAULT_DAMPING)
    damping.update(cfg.pop("modal_damping", {}) or {})
    for k, v in damping.items():
        if k not in DEFAULT_DAMPING or not (np.isfinite(v) and 0 <= v < 1):
            raise ValueError(f"wheelset.modal_damping.{k}={v!r}: expected a key of "
                             f"{sorted(DEFAULT_DAMPING)} with 0 <= ratio < 1")
    ds = float(cfg.pop("tread_sample_spacing_m", _DEFAULTS["tread_sample_spacing_m"]))
    if not (1e-4 <= ds <= 1e-2):
        raise ValueError(f"wheelset.tread_sample_spacing_m={ds!r}: expected 1e-4 ... 1e-2 m")
    geom = WheelsetGeometry.from_dict(cfg)
    mat = _material(materials)

    wm = mesh_wheelset(geom, mesh_opts["mesh_size_m"],
                       tread_size_factor=mesh_opts["tread_size_factor"],
                       tread_refine_distance_m=mesh_opts["tread_refine_distance_m"],
                       corner_size_factor=mesh_opts["corner_size_factor"], material=mat)
    mats = ax.assemble(wm.nodes, wm.tri6, wm.E, wm.nu, wm.rho)
    note(f"railsqueal wheelset-modes: meridian mesh of {wm.nodes.shape[0]} nodes, "
         f"{wm.tri6.shape[0]} six-node triangles")
    with task(f"railsqueal wheelset-modes: eigen-solves up to {float(f_max_hz):g} Hz", None,
              "orders", every_update=True) as bar:
        basis = wmod.compute_modes(mats, float(f_max_hz), symmetry=half_symmetry(wm),
                                   progress=bar)
        bar.close(f"{basis.n_modes} modes in orders 0..{basis.info['n_orders'] - 1}, max "
                  f"relative eigen-residual {basis.info['residual_max']:.1e}")
    lab = wmod.label_modes(basis, wm)
    rm = rot.rotation_matrices(basis, rigid_treatment=rigid_treatment)

    fam = np.where(basis.rigid, "rigid", lab["part"]).astype(object)
    fam[(fam == "wheel") & (lab["direction"] == "a") & (basis.n >= 2)] = "wheel_axial"
    zeta = np.array([damping[str(f)] for f in fam])

    s_grid = np.arange(-0.065, 0.060 + 1e-12, ds)
    tread_phi = np.zeros((2, s_grid.size, 3, basis.n_modes))
    tread_dphi = np.zeros_like(tread_phi)
    for iw, side in enumerate((-1, 1)):
        pts = wmod.tread_points(geom, s_grid, side)
        tread_phi[iw], tread_dphi[iw] = wmod.mode_shapes_at(basis, wm.tri6, pts, 0.0)
    jc = geom.journal_centre_m
    ab_phi, ab_dphi = wmod.mode_shapes_at(basis, wm.tri6, np.array([[0.0, -jc], [0.0, jc]]),
                                          0.0)
    pdir = part_direction(basis, wm, lab["part"])
    web_pts = web_line_points(geom)
    web_U = wmod._interp_on_line(wm.nodes, wm.tri6, basis.U.reshape(basis.U.shape[0], -1),
                                 web_pts).reshape(len(web_pts), 3, basis.n_modes)
    be = wm.boundary_edges()
    bnodes = np.unique(be)

    def s_(a):
        return np.asarray(a, dtype="S")

    out = {
        "frequency_hz": (basis.frequency_hz, "Hz", "natural frequencies (rigid-body modes = 0)"),
        "omega2": (basis.omega2, "rad^2/s^2", "K of Eq. (2): diagonal modal stiffness"),
        "order_n": (basis.n, "1", "circumferential order n (nodal diameters)"),
        "kind": (basis.kind, "1", "0 = cos partner, 1 = sin partner (n = 0: 0 radial/axial, "
                                  "1 torsional)"),
        "partner": (basis.partner, "1", "index of the cos/sin partner (itself for n = 0)"),
        "rigid": (basis.rigid.astype(np.int8), "1", "1 for the 6 rigid-body modes"),
        "label_m": (lab["m"], "1", "nodal circles on the wheel web"),
        "label_direction": (s_(lab["direction"]), "1", "a axial, r radial, t tangential "
                                                       "dominance at the rim"),
        "label_part": (s_(lab["part"]), "1", "dominating part: wheel, axle, disc, combined"),
        "label_part_direction": (s_(pdir), "1", "a/r/t of the dominating part's own motion "
                                                "(axial U_y vs transverse U_r, U_θ energy; t = "
                                                "n=0 torsion)"),
        "web_line_ry": (web_pts, "m", "(r, y) of the +Y wheel web centre line hub -> rim, "
                                      "then through the rim to the tread radius"),
        "web_line_shapes": (web_U, "kg^-0.5", "amplitudes (U_r, U_θ, U_y) of each mode on "
                                              "web_line_ry [point, component, mode]"),
        "energy_fraction": (lab["energy_fraction"], "1", "kinetic-energy share axle/wheel/disc"),
        "damping_ratio": (zeta, "1", "modal damping ratio (config per family)"),
        "A": (rm["A"], "1", "Eq. (2) A = 2∫ρΦᵀΦ,θ dV, multiplies Ω q̇ (skew)"),
        "D": (rm["D"], "1", "Eq. (2) D = −∫ρΦ,θᵀΦ,θ dV, multiplies Ω² q (rigid rows removed)"),
        "B_per_yaw_rate": (rm["B_per_yaw_rate"], "1",
                           "B/(V/R): 2∫ρΦᵀskew(e_Z)Φ dV, multiplies (V/R) q̇"),
        "E_per_yaw_rate": (rm["E_per_yaw_rate"], "1",
                           "E/(V/R): 2∫ρΦᵀskew(e_Z)Φ,θ dV, multiplies Ω (V/R) q"),
        "alpha_per_lateral_acceleration": (rm["alpha_per_lateral_acceleration"], "kg^0.5",
                                           "α/(V²/R) = −∫ρΦᵀe_Y dV"),
        "beta_per_yaw_rate": (rm["beta_per_yaw_rate"], "kg^0.5 m",
                              "β/(V/R) = 2∫ρ r cosθ u_y dV; multiplies Ω (V/R)"),
        "gamma": (rm["gamma"], "kg^0.5 m", "γ = ∫ρ r u_r dV; multiplies Ω²"),
        "tread_s": (s_grid, "m", "profile coordinate s of the tread samples (EN 13715)"),
        "tread_phi": (tread_phi, "kg^-0.5", "Φ at the tread bottom (θ=0), [wheel -Y/+Y, s, "
                                            "X/Y/Z trajectory frame, mode]"),
        "tread_phi_theta": (tread_dphi, "kg^-0.5", "Φ,θ at the tread bottom, same layout"),
        "axlebox_phi": (ab_phi, "kg^-0.5", "Φ at the journal centres [−Y, +Y], XYZ, mode"),
        "axlebox_phi_theta": (ab_dphi, "kg^-0.5", "Φ,θ at the journal centres"),
        "mesh_nodes": (wm.nodes, "m", "meridian mesh nodes (r, y)"),
        "mesh_tri6": (wm.tri6, "1", "6-node triangles (gmsh order)"),
        "mesh_part": (wm.part, "1", "0 axle, 1 wheel, 2 disc"),
        "surface_nodes": (bnodes, "1", "boundary node indices"),
        "surface_shapes": (basis.U[bnodes], "kg^-0.5", "amplitudes (U_r, U_θ, U_y) of each "
                                                      "mode at the boundary nodes"),
        "modes_per_order": (np.array([basis.info["modes_per_order"].get(k, 0)
                                      for k in range(basis.info["n_orders"] + 1)]), "1",
                            "number of 2D eigenpairs per order n below f_max"),
    }
    return out
