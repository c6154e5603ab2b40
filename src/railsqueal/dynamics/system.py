"""The coupled wheelset/track/contact system, assembled from the three artifacts as plain arrays.

Wheelset, paper Eq. (2), mass-normalised modal coordinates q (trajectory frame):

    q̈ + (Ω A + B + C_ζ) q̇ + (Ω² D + Ω E + K) q = α + Ω β + Ω² γ + Q_g + Q_s + Q_c

with B = (V/R)·B₁, E = (V/R)·E₁, α = (V²/R)·α₁, β = (V/R)·β₁ as stored per unit yaw rate /
lateral acceleration by the wheelset stage, C_ζ = diag(2ζω) the modal damping, Q_g the body
force of the canted frame (gravity and the centrifugal term, acting only on the rigid
translations: flexible modes are mass-orthogonal to uniform translations), Q_s = Φ_sᵀF_s the
constant axlebox forces (the paper's Q_s) and Q_c = Φ_cᵀF_c the contact forces.

Rails, paper Eq. (24), one modal basis per rail (inner and outer share it):

    p̈ + (C_W − V G) ṗ + (diag ω² − V C̃_W − V² M̂) p = θ_cᵀ F_rail

block-diagonal by |k| (``block_ptr``); F_rail = −F_c expressed in that rail's frame.

Non-rotating variant (Fig. 9, paper Section 5.3): ``rotating=False`` sets Ω = 0 in ΩA, Ω²D, ΩE,
Ωβ, Ω²γ; the rolling kinematics of the contact (creepage definitions, the rigid yaw's ξ2) stay.
``convective_creepage=False`` drops the convective term ΩΦ,θq of the flexible modes in the
creepage (docs/theory/dynamics.md).

Nothing here reads files: the stage runner hands the datasets down as dicts of arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from railsqueal.contact.grid import ContactGrid
from railsqueal.contact.hertz import combined_modulus, hertz_constant, hertz_contact
from railsqueal.contact.influence import combined_constants
from railsqueal.dynamics import kinematics as kin
from railsqueal.io import dataset_array as _get

__all__ = ["ContactSide", "CoupledSystem", "assemble", "rail_blocks", "wheelset_families",
           "channel_rows", "quasi_static_split", "GRAVITY"]

#: gravity used by the curving stage (docs/theory/curving.md §1), m/s²
GRAVITY = 9.81


@dataclass
class ContactSide:
    """One wheel/rail contact, frozen at the quasi-static point (incremental model)."""

    side: str
    frame: np.ndarray  #: (3, 3) rows x1, x2, x3 in trajectory components
    phi_w: np.ndarray  #: (3, nw) wheel Φ at the contact
    dphi_w: np.ndarray  #: (3, nw) convective shapes Φ,θ − JΦ at the fixed contact point
    theta_r: np.ndarray  #: (3, nr) rail θ at the contact, trajectory components
    dtheta_r: np.ndarray  #: (3, nr) ∂θ/∂x at the contact, trajectory components
    rail_frame: np.ndarray  #: (3, 3) columns X_r, Y_r, Z_r
    wheel_s: float  #: wheel profile coordinate s, m
    wheel_theta: float  #: angle θ_c of the contact on the wheel, rad
    rail_section_yz: tuple  #: (y_s, z_s) of the contact in the rail section, m
    rail_inset: float  #: distance the point was moved into the section mesh, m
    curv_A: float  #: Hertz relative curvature along x1, 1/m
    curv_B: float  #: along x2, 1/m
    F3_bar: float  #: quasi-static normal force, N
    K_H: float  #: Hertz constant, N/m^1.5
    delta_bar: float  #: quasi-static approach, m
    alpha_a: float  #: a = alpha_a (F3/E*)^(1/3)
    alpha_b: float
    xi_bar: np.ndarray  #: (3,) quasi-static ξ1, ξ2 (1), spin (1/m)
    friction: float
    grid: ContactGrid
    curving_forces: np.ndarray  #: (3,) F1, F2, F3 of the curving state (for reports)


@dataclass
class CoupledSystem:
    """Everything the time loop needs, as arrays (SI units)."""

    sim_id: str
    speed: float  #: V, m/s
    radius: float  #: R, m
    spin: float  #: Ω of the curving state, rad/s
    rotating: bool
    convective_creepage: bool
    friction: float
    E_star: float
    G: float
    nu: float
    # wheelset
    nw: int
    omega2_w: np.ndarray
    C_w: np.ndarray  #: dense (nw, nw) velocity matrix
    K_w: np.ndarray  #: dense (nw, nw) stiffness matrix
    f_body_w: np.ndarray  #: α + Ωβ + Ω²γ + Q_g (nw,)
    rigid: np.ndarray  #: bool (nw,)
    order_w: np.ndarray  #: circumferential order n of each mode (blocks of A, D, K)
    family_w: np.ndarray  #: int (nw,) index into WHEEL_FAMILIES
    mass_fe: float  #: FE wheelset mass, kg
    mass_vehicle: float  #: the curving vehicle's wheelset mass, kg
    axlebox_phi: np.ndarray  #: (2, 3, nw) [inner, outer] journal Φ
    axlebox_force: np.ndarray  #: (2, 3) [inner, outer] × XYZ from the curving state
    body_force_per_mass: np.ndarray  #: (3,) b of the canted frame, m/s²
    rigid_translation: np.ndarray  #: (nw, 3) centroid translation of each mode (0: flexible)
    # rails
    nr: int
    omega2_r: np.ndarray
    C_r: sp.csr_matrix
    K_r: sp.csr_matrix
    block_ptr: np.ndarray
    contacts: tuple  #: (inner, outer) ContactSide
    spin_mode: int  #: index of the rigid spin mode
    spin_per_q: float  #: its rotation about +Y_T per unit modal coordinate, rad
    info: dict = field(default_factory=dict)
    #: residual flexibility of the modes taken quasi-statically (:func:`quasi_static_split`):
    #: y_res = G₀ dF + G₁ dḞ on the contact channels (δδ, δξ1, δξ2 per contact) from the
    #: force increments (F1, F2, F3 per contact, contact frame); zero without
    residual_G0: np.ndarray = field(default_factory=lambda: np.zeros((6, 6)))
    residual_G1: np.ndarray = field(default_factory=lambda: np.zeros((6, 6)))


#: modal-energy families of the wheelset (labels of the wheelset stage)
WHEEL_FAMILIES = ("rigid", "wheel_axial", "wheel_radial", "axle", "other")


def wheelset_families(ws) -> np.ndarray:
    """Family index (WHEEL_FAMILIES) of each wheelset mode from the stage's labels."""
    rigid = _get(ws, "rigid").astype(bool)
    part = np.char.decode(_get(ws, "label_part").astype("S"), "ascii")
    dirn = np.char.decode(_get(ws, "label_direction").astype("S"), "ascii")
    fam = np.full(rigid.size, 4, dtype=np.int64)
    fam[(part == "wheel") & (dirn == "a")] = 1
    fam[(part == "wheel") & (dirn != "a")] = 2
    fam[part == "axle"] = 3
    fam[rigid] = 0
    return fam


def rail_blocks(rail) -> tuple[sp.csr_matrix, ...]:
    """(C_W, M̃, C̃_W, M̂) of Eq. (24) from the rail artifact's COO datasets."""
    n = _get(rail, "frequency_hz").size
    out = []
    for name in ("C_W", "M_tilde", "C_W_tilde", "M_hat"):
        out.append(sp.coo_matrix((_get(rail, f"{name}_val"),
                                  (_get(rail, f"{name}_row"), _get(rail, f"{name}_col"))),
                                 shape=(n, n)).tocsr())
    return tuple(out)


def _rigid_translations(ws, rigid) -> np.ndarray:
    """(nw, 3): displacement of the mass centre per unit modal coordinate (mean of the two
    journal centres, which are symmetric about it); zero for flexible modes."""
    ab = _get(ws, "axlebox_phi")  # (2, 3, nw) [−Y, +Y]
    T = 0.5 * (ab[0] + ab[1]).T
    T[~rigid] = 0.0
    return T


def _fe_mass(T: np.ndarray, rigid: np.ndarray) -> float:
    """Mass of the FE wheelset: a rigid translation mode of a mass-normalised basis moves the
    centre by 1/√m along its direction, so Σ_rigid |T_j|² = 3/m over the three translations."""
    t2 = float(np.sum(T[rigid] ** 2))
    if not t2 > 0.0:
        raise ValueError("wheelset modes artifact: no rigid translation modes found")
    return 3.0 / t2


def assemble(ws: dict, rail: dict, curving: dict, *, sim: dict, options: dict,
             materials: dict, geometry: dict, rail_height: float) -> CoupledSystem:
    """Assemble the coupled system of simulation ``sim`` from the artifacts' datasets.

    ``options``: the ``dynamics`` and ``contact`` config entries used here (keys
    ``rotating``, ``convective_creepage``, ``grid_rolling_m``, ``grid_lateral_inner_m``,
    ``grid_lateral_outer_m``, ``grid_margin``, ``min_elements_across``).
    ``geometry``: the geometry config section (for the wheel and rail placement).
    """
    for key in ("inner/normal_force", "inner/points/hertz_A", "wheelset/axlebox_force",
                "outer/normal_force", "outer/points/hertz_A"):
        if key not in curving:
            raise ValueError(f"curving state of simulation {sim['id']!r} lacks {key!r}: a "
                             "prescribed state without the axlebox split, normal forces or "
                             "curvatures cannot start a time-domain simulation")
    speed = float(_get(curving, "operating/speed"))
    radius = float(_get(curving, "operating/radius"))
    mu = float(_get(curving, "operating/friction"))
    spin = float(_get(curving, "wheelset/angular_velocity"))
    rotating = bool(options.get("rotating", True))
    conv = bool(options.get("convective_creepage", True))
    yaw_rate = speed / radius
    om = spin if rotating else 0.0

    E = float(materials["youngs_modulus_pa"])
    nu = float(materials["poisson_ratio"])
    E_star = combined_modulus(E, nu)
    G, nu_c = combined_constants(E / (2.0 * (1.0 + nu)), nu)

    # ---------------- wheelset, Eq. (2)
    omega2 = _get(ws, "omega2").astype(float)
    nw = omega2.size
    rigid = _get(ws, "rigid").astype(bool)
    zeta = _get(ws, "damping_ratio").astype(float).copy()
    # a damping treatment of the wheel (the squeal map's mitigation knob): modal damping added
    # to the wheel's axial modes
    zeta[wheelset_families(ws) == 1] += float(sim.get("added_wheel_axial_damping", 0.0))
    w = np.sqrt(np.maximum(omega2, 0.0))
    A = _get(ws, "A")
    D = _get(ws, "D")
    B = yaw_rate * _get(ws, "B_per_yaw_rate")
    Ey = yaw_rate * _get(ws, "E_per_yaw_rate")
    C_w = om * A + B + np.diag(2.0 * zeta * w)
    K_w = np.diag(omega2) + om * om * D + om * Ey
    T = _rigid_translations(ws, rigid)
    m_fe = _fe_mass(T, rigid)
    cant = float(_get(curving, "operating/cant_angle"))
    kappa = 1.0 / radius
    b = np.array([0.0,
                  GRAVITY * math.sin(cant) - speed**2 * kappa * math.cos(cant),
                  -GRAVITY * math.cos(cant) - speed**2 * kappa * math.sin(cant)])
    # body force: ∫ρ Φᵀ b dV = m (T b) on the rigid translations (the centrifugal part V²/R of
    # α is in b, in the canted frame); β, γ as stored
    f_body = m_fe * (T @ b)
    f_body += om * yaw_rate * _get(ws, "beta_per_yaw_rate") + om * om * _get(ws, "gamma")

    ab_phi = _get(ws, "axlebox_phi")  # [−Y (outer), +Y (inner)]
    axlebox_phi = np.stack([ab_phi[1], ab_phi[0]])  # [inner, outer]
    boxes = _get(curving, "wheelset/axlebox_force").astype(float)  # [inner, outer] × XYZ

    # ---------------- rails, Eq. (24)
    CW, Mt, Ct, Mh = rail_blocks(rail)
    omega2_r = (2.0 * np.pi * _get(rail, "frequency_hz")) ** 2
    nr = omega2_r.size
    C_r = (CW - speed * Mt).tocsr()
    K_r = (sp.diags(omega2_r) - speed * Ct - speed**2 * Mh).tocsr()
    from railsqueal.track.moving_frame import theta_at
    from railsqueal.track.stage import modes_from_datasets

    rmodes = modes_from_datasets(rail)

    # ---------------- contacts
    from railsqueal.geometry.stage import geometry_from_config

    geom = geometry_from_config(geometry)
    contacts = []
    tread_s = _get(ws, "tread_s")
    tread_phi = _get(ws, "tread_phi")
    n_ord, kind, partner = _get(ws, "order_n"), _get(ws, "kind"), _get(ws, "partner")
    for side in kin.SIDES:
        s_w = float(_get(curving, f"{side}/wheel_lateral_position"))
        kin.check_tread_range(tread_s, s_w, side)
        theta_c = wheel_contact_angle(curving, geom, side)
        phi_w, dphi_w = kin.wheel_shapes_at(tread_s, tread_phi[kin.TREAD_INDEX[side]], n_ord,
                                            kind, partner, s_w, theta_c)
        dphi_w = kin.spatial_convection(phi_w, dphi_w)
        if not conv:
            dphi_w[:, ~rigid] = 0.0
        eta = float(_get(curving, f"{side}/rail_lateral_position"))
        ys, zs = kin.rail_section_point(side, eta, rail_height)
        (ys, zs), inset = _inside_section(rmodes.mesh, ys, zs, rail_height)
        th, dth = theta_at(rmodes, ys, zs, 0.0)
        Rr = kin.rail_frame(side, geom.inclination)
        frame = kin.contact_frame(_get(curving, f"{side}/contact_normal"))
        A_c = float(np.atleast_1d(_get(curving, f"{side}/points/hertz_A"))[0])
        B_c = float(np.atleast_1d(_get(curving, f"{side}/points/hertz_B"))[0])
        F3 = float(_get(curving, f"{side}/normal_force"))
        if not F3 > 0.0:
            raise ValueError(f"simulation {sim['id']!r}: {side} normal force {F3} N of the "
                             "curving state; expected > 0")
        K_H = hertz_constant(A_c, B_c, E=E, nu=nu)
        hz = hertz_contact(A_c, B_c, F3, E=E, nu=nu)
        s3 = (F3 / E_star) ** (1.0 / 3.0)
        xi = np.array([float(_get(curving, f"{side}/longitudinal_creepage")),
                       float(_get(curving, f"{side}/lateral_creepage")),
                       float(_get(curving, f"{side}/spin_creepage"))])
        grid = contact_grid(side, hz.a, hz.b, options)
        contacts.append(ContactSide(
            side=side, frame=frame, phi_w=phi_w, dphi_w=dphi_w, theta_r=Rr @ th,
            dtheta_r=Rr @ dth, rail_frame=Rr, wheel_s=s_w, wheel_theta=theta_c,
            rail_section_yz=(ys, zs), rail_inset=inset, curv_A=A_c, curv_B=B_c, F3_bar=F3, K_H=K_H,
            delta_bar=(F3 / K_H) ** (2.0 / 3.0), alpha_a=hz.a / s3, alpha_b=hz.b / s3,
            xi_bar=xi, friction=mu, grid=grid,
            curving_forces=np.array([float(_get(curving, f"{side}/longitudinal_creep_force")),
                                     float(_get(curving, f"{side}/lateral_creep_force")), F3])))

    spin_mode = int(np.nonzero(rigid & (n_ord == 0) & (kind == 1))[0][0])
    c0 = contacts[0]
    r_in = float(_get(curving, "inner/rolling_radius"))
    # u = ϑ e_Y × x: at the contact (θ_c) u_X = −ϑ r cos θ_c
    spin_per_q = -float(c0.phi_w[0, spin_mode]) / (r_in * math.cos(c0.wheel_theta))

    system = CoupledSystem(
        sim_id=str(sim["id"]), speed=speed, radius=radius, spin=spin, rotating=rotating,
        convective_creepage=conv, friction=mu, E_star=E_star, G=G, nu=nu_c, nw=nw,
        omega2_w=omega2, C_w=C_w, K_w=K_w, f_body_w=f_body, rigid=rigid,
        order_w=np.asarray(n_ord, dtype=np.int64),
        family_w=wheelset_families(ws), mass_fe=m_fe,
        mass_vehicle=float(options.get("vehicle_wheelset_mass_kg", m_fe)),
        axlebox_phi=axlebox_phi, axlebox_force=boxes, body_force_per_mass=b,
        rigid_translation=T, nr=nr, omega2_r=omega2_r, C_r=C_r, K_r=K_r,
        block_ptr=_get(rail, "block_ptr").astype(np.int64), contacts=tuple(contacts),
        spin_mode=spin_mode, spin_per_q=spin_per_q,
        info={"cant_angle": cant, "yaw_rate": yaw_rate})
    f_dynamic = options.get("dynamic_f_max_hz")
    if f_dynamic is not None:
        system = quasi_static_split(system, float(f_dynamic),
                                    float(options.get("rail_frequency_margin", 0.1)))
    return system


def channel_rows(system: CoupledSystem, c: ContactSide):
    """The contact channels of contact ``c`` as rows over the modal coordinates: (wheel
    displacement rows, wheel velocity rows, rail displacement rows, rail velocity rows), each
    (3, n), of the outputs (δδ, δξ1, δξ2) — the approach δδ = x3·(θ p − Φ q) and the creepages
    δξ_i = x_i·(Φ q̇ + Ω Φ̃,θ q − θ ṗ + V θ,x p)/V, the time loop's kinematics
    (:func:`railsqueal.dynamics.loop.contact_kinematics`) —; and the input columns (wheel
    (nw, 3), rail (nr, 3)) of the forces (F1, F2, F3) on the wheel (the rail gets −F)."""
    V, Om = system.speed, system.spin
    n3, x1, x2 = c.frame[2], c.frame[0], c.frame[1]
    wd = np.stack([-n3 @ c.phi_w, Om * (x1 @ c.dphi_w) / V, Om * (x2 @ c.dphi_w) / V])
    wv = np.stack([np.zeros(system.nw), (x1 @ c.phi_w) / V, (x2 @ c.phi_w) / V])
    rd = np.stack([n3 @ c.theta_r, x1 @ c.dtheta_r, x2 @ c.dtheta_r])
    rv = np.stack([np.zeros(system.nr), -(x1 @ c.theta_r) / V, -(x2 @ c.theta_r) / V])
    win = c.phi_w.T @ c.frame.T  # (nw, 3): generalised force per (F1, F2, F3)
    rin = -(c.theta_r.T @ c.frame.T)
    return wd, wv, rd, rv, win, rin


def quasi_static_split(system: CoupledSystem, f_dynamic_hz: float,
                       rail_margin: float = 0.1) -> CoupledSystem:
    """The system with the wheelset's flexible modes above ``f_dynamic_hz`` and the rails'
    modes above ``f_dynamic_hz``·(1 + ``rail_margin``) taken quasi-statically (residual
    flexibility, docs/theory/dynamics.md §9): removed from the dynamic bases, their static
    response at the contacts kept as G₀ + s G₁ on the contact channels,

        q_d = K_dd⁻¹ B_d dF  (wheelset: both contacts; each rail: its own),
        y_res = (C_d + s C_v,d) q_d,

    with K_dd the dropped block of the stiffness (Ω²D, ΩE and the moving frame's terms
    included; its coupling to the kept modes, ≤ Ω²/ω² ≈ 1e-6, neglected), C_d and C_v,d the
    channel rows of :func:`channel_rows` (the approach, the convective and the rate parts of
    the creepages). The inertia, gyroscopic and damping terms of the dropped modes are
    neglected: at a frequency f below f_dynamic they are O((f/f_d)²)."""
    import dataclasses

    if not f_dynamic_hz > 0.0:
        raise ValueError(f"dynamics.dynamic_f_max_hz = {f_dynamic_hz!r}: expected > 0 Hz")
    fw = np.sqrt(np.maximum(system.omega2_w, 0.0)) / (2.0 * math.pi)
    fr = np.sqrt(np.maximum(system.omega2_r, 0.0)) / (2.0 * math.pi)
    keep_w = system.rigid | (fw <= f_dynamic_hz)
    keep_r = fr <= f_dynamic_hz * (1.0 + rail_margin)
    if not keep_r.any() or np.count_nonzero(keep_w & ~system.rigid) == 0:
        raise ValueError(f"dynamics.dynamic_f_max_hz = {f_dynamic_hz} Hz leaves no flexible "
                         "wheelset or rail mode dynamic; expected above the lowest ones "
                         f"({fw[~system.rigid].min():.0f} and {fr.min():.0f} Hz)")
    dw, dr = np.nonzero(~keep_w)[0], np.nonzero(~keep_r)[0]
    G0 = np.zeros((6, 6))
    G1 = np.zeros((6, 6))
    rows = [channel_rows(system, c) for c in system.contacts]
    if dw.size:
        Q = np.linalg.solve(system.K_w[np.ix_(dw, dw)],
                            np.hstack([r[4][dw] for r in rows]))  # (n_d, 6)
        for s, r in enumerate(rows):
            G0[3 * s:3 * s + 3] += r[0][:, dw] @ Q
            G1[3 * s:3 * s + 3] += r[1][:, dw] @ Q
    if dr.size:
        K = system.K_r.tocsr()
        bp = system.block_ptr
        for b in range(bp.size - 1):
            sel = dr[(dr >= bp[b]) & (dr < bp[b + 1])]
            if not sel.size:
                continue
            Kb = K[sel][:, sel].toarray()
            for s, r in enumerate(rows):
                P = np.linalg.solve(Kb, r[5][sel])
                G0[3 * s:3 * s + 3, 3 * s:3 * s + 3] += r[2][:, sel] @ P
                G1[3 * s:3 * s + 3, 3 * s:3 * s + 3] += r[3][:, sel] @ P
    iw, ir = np.nonzero(keep_w)[0], np.nonzero(keep_r)[0]
    blk = np.repeat(np.arange(system.block_ptr.size - 1), np.diff(system.block_ptr))[ir]
    counts = np.bincount(blk, minlength=system.block_ptr.size - 1)
    block_ptr = np.concatenate([[0], np.cumsum(counts[counts > 0])]).astype(np.int64)
    contacts = tuple(dataclasses.replace(c, phi_w=c.phi_w[:, iw], dphi_w=c.dphi_w[:, iw],
                                         theta_r=c.theta_r[:, ir], dtheta_r=c.dtheta_r[:, ir])
                     for c in system.contacts)
    # the kept modes' indices in the artifacts' bases (labels, Table 6's modal shares)
    kept_w = np.asarray(system.info.get("dynamic_wheelset_modes", np.arange(system.nw)))[iw]
    info = dict(system.info, dynamic_f_max_hz=float(f_dynamic_hz),
                n_quasi_static_wheelset=int(dw.size), n_quasi_static_rail=int(dr.size),
                dynamic_wheelset_modes=kept_w)
    return dataclasses.replace(
        system, nw=iw.size, omega2_w=system.omega2_w[iw], C_w=system.C_w[np.ix_(iw, iw)],
        K_w=system.K_w[np.ix_(iw, iw)], f_body_w=system.f_body_w[iw], rigid=system.rigid[iw],
        order_w=system.order_w[iw], family_w=system.family_w[iw],
        axlebox_phi=system.axlebox_phi[:, :, iw], rigid_translation=system.rigid_translation[iw],
        nr=ir.size, omega2_r=system.omega2_r[ir], C_r=system.C_r.tocsr()[ir][:, ir].tocsr(),
        K_r=system.K_r.tocsr()[ir][:, ir].tocsr(), block_ptr=block_ptr, contacts=contacts,
        spin_mode=int(np.nonzero(iw == system.spin_mode)[0][0]), info=info,
        residual_G0=system.residual_G0 + G0, residual_G1=system.residual_G1 + G1)


def _inside_section(mesh, ys: float, zs: float, rail_height: float, max_inset: float = 5e-4):
    """The rail-surface contact point, moved into the section mesh if its curved boundary
    (quadratic edges) passes a hair inside the true head profile: along the line to a point
    20 mm below the crown, in 10 µm steps, at most ``max_inset`` (returns the point and the
    inset, m). A point farther out is an error naming it."""
    from railsqueal.fem.waveguide import locate_point

    centre = np.array([0.0, rail_height - 0.02])
    p = np.array([ys, zs])
    d = centre - p
    d /= np.linalg.norm(d)
    for k in range(int(round(max_inset / 1e-5)) + 1):
        q = p + k * 1e-5 * d
        try:
            locate_point(mesh, float(q[0]), float(q[1]))
            return (float(q[0]), float(q[1])), k * 1e-5
        except ValueError:
            continue
    raise ValueError(f"rail contact point (y, z) = ({ys * 1e3:.2f}, {zs * 1e3:.2f}) mm of the "
                     f"section: more than {max_inset * 1e3:.1f} mm outside the rail section mesh "
                     "(track.mesh_head_size_m too coarse for this contact?)")


def contact_grid(side: str, a: float, b: float, options: dict) -> ContactGrid:
    """Tangential grid of one wheel covering the potential contact.

    Element sizes: ``grid_rolling_m`` × ``grid_lateral_<side>_m`` (paper: 0.25 × 1 mm), the
    lateral size reduced where the quasi-static patch is narrow so that 2b holds at least
    ``min_elements_across`` elements (the outer flange-root patch). The grid covers
    ``grid_margin`` × the quasi-static semi-axes: a margin m admits F3 up to m³·F̄3 (Hertz,
    a ∝ F3^{1/3}); a patch that outgrows it stops the run (return code −2 of the solver).
    """
    dx = float(options["grid_rolling_m"])
    dy = float(options[f"grid_lateral_{side}_m"])
    n_min = float(options.get("min_elements_across", 8))
    dy = min(dy, 2.0 * b / n_min)
    margin = float(options.get("grid_margin", 1.5))
    n1 = max(3, math.ceil(2.0 * margin * a / dx))
    n2 = max(3, math.ceil(2.0 * margin * b / dy))
    return ContactGrid(n1=n1, n2=n2, dx=dx, dy=dy)


def wheel_contact_angle(curving: dict, geom, side: str) -> float:
    """θ_c of the contact on the wheel (body frame, θ = 0 the lowest generator): the angle
    of the contact locus point of the rigid geometry (Wang's locus: the wheel-circle point whose
    normal is perpendicular to the rail) at the wheelset's yaw and roll, for the profile
    coordinate s of the curving state. For an unyawed wheelset θ_c = 0."""
    from railsqueal.geometry import profiles as P
    from railsqueal.geometry.contact import _model

    s = np.array([float(_get(curving, f"{side}/wheel_lateral_position"))])
    psi = float(_get(curving, "wheelset/yaw_angle"))
    phi = float(_get(curving, "wheelset/roll_angle")) if "wheelset/roll_angle" in curving \
        else 0.0
    model = _model(geom)
    idx = 0 if side == "inner" else 1
    ea = model.axle(phi, psi)
    _, _, nh = model.locus(idx, s, P.s1002_offset(s), P.s1002_slope(s), 0.0, 0.0, phi, psi)
    ez = np.array([0.0, 0.0, 1.0])
    u1 = -ez + ea[2] * ea
    u1 /= np.linalg.norm(u1)
    u2 = np.cross(ea, u1)
    return float(math.atan2(float(nh[0] @ u2), float(nh[0] @ u1)))
