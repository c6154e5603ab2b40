"""Linear stability of the time-domain model about its own equilibrium (issue 13).

The coupled system of :mod:`railsqueal.dynamics.system` is linearised about the state the
time loop starts from (:func:`railsqueal.dynamics.equilibrium.start_tangential`: each Kalker
state stepped at frozen quasi-static inputs until stationary):

* **structure** (linear already): the wheelset, Eq. (2) with Ω and the frame rotation
  (``C_w``, ``K_w``), and both rails in the moving frame, Eq. (24) (``C_r``, ``K_r``, block
  by |k|), with six force inputs (F1, F2, F3 of each contact, contact frame) and six outputs
  (per contact: the approach δδ = x3·(θ p − Φ q) and the creepages
  δξ_i = x_i·(Φ q̇ + Ω Φ̃,θ q − θ ṗ + V θ,x p)/V, i = 1, 2 — the time loop's own kinematics,
  :func:`railsqueal.dynamics.loop.contact_kinematics`), in pole–residue form
  (:class:`railsqueal.stability.roots.ModalModel`; the wheelset's rigid-body cluster kept as
  an invariant subspace);
* **contacts**: the Hertz tangent k_n = 1.5 K_H δ̄^{1/2} and the linearised discrete
  non-steady step (:mod:`railsqueal.contact.kalker_linear`) at z = e^{sΔt}, same grid, same
  shift V·Δt, active set frozen:

      δF3 = k_n δδ,   (δF1, δF2) = H_t(z) (δξ1, δξ2, δF3);

* the closed-loop eigenvalues: zeros of det(I − H(s) G(s)) (6 × 6),
  :func:`railsqueal.stability.roots.coupled_eigenvalues`, started from every wheelset pole up
  to f_max and from the rail poles the contact can move by more than their own damping.

Per eigenvalue: frequency, growth rate σ = Re s (1/s), damping ratio −Re s/|s|, the dominant
wheelset and rail modes of its eigenvector, and the power each contact's tangential force
feeds into it (½ Re(δF̄_t·V δξ)): the contact that drives it. Derivation and verification:
docs/theory/stability.md, docs/validation/stability.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sl

from railsqueal.contact.kalker_linear import DiscreteContact, linearise_nonsteady
from railsqueal.dynamics.system import channel_rows as _channel_rows
from railsqueal.stability.roots import ModalModel, complete_in_box, coupled_eigenvalues

__all__ = ["structure_model", "contact_elements", "contact_law", "analyse", "Stability",
           "N_CHANNELS"]

#: channels per contact: outputs (δδ, δξ1, δξ2), inputs (F1, F2, F3)
N_CHANNELS = 3


def _rigid_cluster_radius(lam: np.ndarray, n_rigid: int) -> float:
    """Radius separating the 2·n_rigid eigenvalues of smallest modulus (the rigid-body
    cluster of the free wheelset) from the rest: the geometric mean of the two moduli at the
    gap. Refused if there is no clear gap (factor 3)."""
    r = np.sort(np.abs(lam))
    k = 2 * n_rigid
    if k == 0 or k >= r.size:
        return 0.0
    lo, hi = r[k - 1], r[k]
    if not hi > 3.0 * lo:
        raise ValueError(f"wheelset: no gap between the {k} rigid-body eigenvalues (|λ| up to "
                         f"{lo:.3g} rad/s) and the flexible ones (from {hi:.3g} rad/s)")
    return math.sqrt(max(lo, 1e-6 * hi) * hi)


def structure_model(system) -> ModalModel:
    """G(s) of the free structure: six outputs (δδ, δξ1, δξ2 per contact) per six inputs
    (F1, F2, F3 per contact), channel block 3·side."""
    nw = system.nw
    rows = [_channel_rows(system, c) for c in system.contacts]
    # wheelset
    A = np.block([[np.zeros((nw, nw)), np.eye(nw)], [-system.K_w, -system.C_w]])
    B = np.vstack([np.zeros((nw, 6)), np.hstack([r[4] for r in rows])])
    C = np.vstack([np.hstack([r[0], r[1]]) for r in rows])
    lam = np.linalg.eigvals(A)
    radius = _rigid_cluster_radius(lam, int(np.count_nonzero(system.rigid)))
    wheel = ModalModel.from_first_order(A, B, C, cluster_radius=radius)
    parts, outs, ins = [wheel], [np.arange(6)], [np.arange(6)]
    # rails: one eigen-decomposition per |k| block, residues per side
    Kr, Cr = system.K_r.tocsr(), system.C_r.tocsr()
    bp = system.block_ptr
    poles, Us, Rs = [], [[], []], [[], []]
    for b in range(bp.size - 1):
        sl_ = slice(int(bp[b]), int(bp[b + 1]))
        m = sl_.stop - sl_.start
        Ab = np.block([[np.zeros((m, m)), np.eye(m)],
                       [-Kr[sl_, sl_].toarray(), -Cr[sl_, sl_].toarray()]])
        lb, Wb, Vb = sl.eig(Ab, left=True, right=True, check_finite=False)
        nrm = np.einsum("ij,ij->j", Wb.conj(), Vb)
        poles.append(lb)
        for s, r in enumerate(rows):
            Cb = np.hstack([r[2][:, sl_], r[3][:, sl_]])
            Bb = np.vstack([np.zeros((m, 3)), r[5][sl_]])
            Us[s].append(Cb @ Vb)
            Rs[s].append((Wb.conj().T @ Bb) / nrm[:, None])
            # per-block check against a direct solve (ill-conditioned eigenvectors raise)
            sc = 1j * float(np.max(np.abs(lb.imag))) * 0.61 + 1.0
            direct = Cb @ np.linalg.solve(sc * np.eye(2 * m) - Ab, Bb)
            modal = (Us[s][-1] * (1.0 / (sc - lb))) @ Rs[s][-1]
            err = np.max(np.abs(modal - direct)) / max(np.max(np.abs(direct)), 1e-300)
            if not err < 1e-8:
                raise np.linalg.LinAlgError(f"rail block {b}: pole-residue form error {err:.1e}")
    lam_r = np.concatenate(poles)
    for s in range(2):
        parts.append(ModalModel(poles=lam_r, U=np.hstack(Us[s]), R=np.vstack(Rs[s])))
        outs.append(np.arange(3 * s, 3 * s + 3))
        ins.append(np.arange(3 * s, 3 * s + 3))
    model = ModalModel.combine(parts, outs, ins, 6, 6)
    model.cluster_radius = radius
    if np.any(system.residual_G0) or np.any(system.residual_G1):
        # the modes taken quasi-statically (dynamics.dynamic_f_max_hz)
        model.static0 = system.residual_G0.astype(complex)
        model.static1 = system.residual_G1.astype(complex)
    return model


def contact_elements(system, states, dt: float) -> list[DiscreteContact]:
    """The linearised discrete step of each contact about its stationary Kalker state."""
    out = []
    for c, st in zip(system.contacts, states, strict=True):
        sc = (c.F3_bar / system.E_star) ** (1.0 / 3.0)
        out.append(linearise_nonsteady(st, F3=c.F3_bar, a=c.alpha_a * sc, b=c.alpha_b * sc,
                                       mu=c.friction, distance=system.speed * dt, dt=dt))
    return out


def contact_law(system, elements):
    """H(s), dH/ds (6 × 6): f = H y per contact, δF3 = k_n δδ, (δF1, δF2) = H_t (δξ1, δξ2,
    k_n δδ)."""
    kn = [1.5 * c.K_H * math.sqrt(c.delta_bar) for c in system.contacts]

    def law(s):
        H = np.zeros((6, 6), complex)
        dH = np.zeros((6, 6), complex)
        for k, e in enumerate(elements):
            o = 3 * k
            H[o + 2, o] = kn[k]
            Ht, dHt = e.transfer_s(s)
            for M_, Mt in ((H, Ht), (dH, dHt)):
                M_[o:o + 2, o] = kn[k] * Mt[:, 2]
                M_[o:o + 2, o + 1:o + 3] = Mt[:, 0:2]
        return H, dH

    cache = {}

    def get(s):
        if s not in cache:
            if len(cache) > 8:
                cache.clear()
            cache[s] = law(s)
        return cache[s]

    return (lambda s: get(s)[0]), (lambda s: get(s)[1])


@dataclass
class Stability:
    """Eigenvalues of one linearised simulation and what carries them."""

    eigenvalues: np.ndarray  #: (k,) Im ≥ 0, sorted by frequency
    rigid: np.ndarray  #: bool (k,): from the wheelset's rigid-body cluster
    start_pole: np.ndarray  #: (k,) open-loop pole each was found from
    wheel_mode: np.ndarray  #: (k,) dominant wheelset mode (index), −1 if none
    wheel_share: np.ndarray  #: (k,) its share of the wheelset's modal energy
    rail_mode: np.ndarray  #: (k,) dominant rail mode (index)
    rail_side: np.ndarray  #: (k,) 0 inner, 1 outer
    wheel_energy_fraction: np.ndarray  #: (k,) wheelset energy / total structural energy
    contact_power: np.ndarray  #: (k, 2) tangential power into the mode per contact (normed)
    open_loop: np.ndarray  #: (n,) open-loop poles of the structure
    elements: list  #: the two DiscreteContact
    info: dict = field(default_factory=dict)

    @property
    def frequency_hz(self):
        return self.eigenvalues.imag / (2.0 * math.pi)

    @property
    def growth_rate(self):
        return self.eigenvalues.real

    @property
    def damping_ratio(self):
        return -self.eigenvalues.real / np.maximum(np.abs(self.eigenvalues), 1e-300)


def _start_poles(model, H, f_max_hz: float, rail_screen: float) -> np.ndarray:
    """Indices of the open-loop poles to start from: every wheelset pole (and the rigid
    cluster) with 0 ≤ Im ≤ 2π f_max, and the rail poles whose first-order shift |r_jᵀ H u_j|
    by the contact (H at the pole's frequency) exceeds ``rail_screen`` × their own decay rate
    |Re λ_j| — the only ones the contact can destabilise."""
    poles = model.all_poles
    wmax = 2.0 * math.pi * f_max_hz
    band = (poles.imag >= 0.0) & (poles.imag <= wmax)
    wheel = model.owner == 0
    rail = band & ~wheel
    keep = band & wheel
    cand = np.nonzero(rail)[0]
    if cand.size:
        # H on a frequency grid along the imaginary axis (smooth on the scale of the contact
        # relaxation), interpolated to each rail pole's frequency
        grid = np.linspace(0.0, wmax, 257)
        Hg = np.array([H(1j * w) for w in grid])
        for j in cand:
            w = poles[j].imag
            t = np.interp(w, grid, np.arange(grid.size))
            i0 = min(int(t), grid.size - 2)
            Hj = Hg[i0] + (t - i0) * (Hg[i0 + 1] - Hg[i0])
            shift = abs(model.R[j] @ Hj @ model.U[:, j]) if j < model.poles.size else np.inf
            if shift > rail_screen * abs(poles[j].real):
                keep[j] = True
    return np.nonzero(keep)[0]


#: the completion's box inside the rigid-body cluster (:func:`analyse`): growth rates above
#: this (1/s; the free wheelset's open-loop poles lie on Re s = 0, and an edge through them
#: would make the count undefined) and frequencies above this (rad/s; the real axis, where the
#: neutral and real rigid-body eigenvalues lie, stays outside)
RIGID_BOX_SIGMA_MIN = 1.0e-2
RIGID_BOX_OMEGA_MIN = 0.5


def complete_search(model, H, dH, found, *, sigma_lo: float, sigma_hi: float,
                    f_max_hz: float, omega_range: tuple[float, float] | None = None):
    """The eigenvalues the search from the poles missed in the box sigma_lo < Re s < sigma_hi,
    1.2 × the rigid-body cluster radius < Im s < 2π f_max (or ``omega_range``)
    (:func:`roots.complete_in_box`: argument principle and subdivision), and what the check
    found: (added eigenvalues, {box, count, found_by_search, added, evaluations}). Box edges
    that pass within 1e-6 relative of a found eigenvalue are moved off it."""
    lo_w = 1.2 * model.cluster_radius if model.cluster_radius > 0 else 1e-3
    w_lo, w_hi = omega_range if omega_range is not None else (lo_w, 2.0 * math.pi * f_max_hz)
    box = [sigma_lo, sigma_hi, w_lo, w_hi]
    found = np.asarray(found, dtype=complex)
    size = np.maximum(np.abs(found), 1.0)
    for k, part in ((0, "real"), (2, "imag"), (3, "imag")):
        vals = getattr(found, part)
        near = np.abs(vals - box[k]) <= 1e-6 * size
        while np.any(near):
            box[k] += (-1.0 if k == 0 else 1.0) * 1e-5 * float(size[near].max())
            near = np.abs(vals - box[k]) <= 1e-6 * size
    added, total, nev = complete_in_box(model, H, tuple(box), found, dH=dH)
    inside = ((found.real > box[0]) & (found.real < box[1]) & (found.imag > box[2])
              & (found.imag < box[3]))
    return added, {"box": [float(b) for b in box], "count": int(total),
                   "found_by_search": int(np.count_nonzero(inside)), "added": int(added.size),
                   "evaluations": int(nev)}


def _mode_content(system, s, f):
    """Wheelset and rail modal amplitudes of the eigenvector with contact forces f at s."""
    q = np.linalg.solve(s * s * np.eye(system.nw) + s * system.C_w + system.K_w,
                        sum(c.phi_w.T @ (c.frame.T @ f[3 * k:3 * k + 3])
                            for k, c in enumerate(system.contacts)))
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    Zr = (s * s * sp.identity(system.nr, format="csc") + s * system.C_r + system.K_r).tocsc()
    rhs = np.stack([-(c.theta_r.T @ (c.frame.T @ f[3 * k:3 * k + 3])).astype(complex)
                    for k, c in enumerate(system.contacts)], axis=1)
    p = spla.splu(Zr, permc_spec="NATURAL").solve(rhs).T  # block-diagonal: no fill-in
    return q, p


def analyse(system, states, dt: float, *, f_max_hz: float, rail_screen: float = 1.0,
            model: ModalModel | None = None, max_iterations: int = 100, describe: int = 50,
            complete_above: float | None = 0.0, growth_bound: float = 1.0e4) -> Stability:
    """Closed-loop eigenvalues of ``system`` linearised about the stationary contact states
    ``states`` (the time loop's start), the contact step at time step ``dt``.

    ``complete_above`` (1/s, None: skipped): the search from the poles is completed by the
    argument principle on the box complete_above < Re s < ``growth_bound``, above the rigid-body
    cluster and below f_max (:func:`complete_search`): every eigenvalue there is found, also one
    no pole leads to; and on the box max(complete_above, RIGID_BOX_SIGMA_MIN) < Re s <
    ``growth_bound``, RIGID_BOX_OMEGA_MIN < Im s < 1.2 × the cluster radius, for the unstable
    slow motions of the free wheelset (``info["completeness"]["rigid_box"]``)."""
    model = model or structure_model(system)
    elements = contact_elements(system, states, dt)
    H, dH = contact_law(system, elements)
    starts = _start_poles(model, H, f_max_hz, rail_screen)
    res = coupled_eigenvalues(model, H, starts, dH=dH, maxit=max_iterations,
                              return_details=True)
    poles = model.all_poles
    rigid = (model.owner[res.start_pole] == 0) & (np.abs(poles[res.start_pole])
                                                  < model.cluster_radius)
    lam, start_pole = res.eigenvalues, res.start_pole
    check = {}
    if complete_above is not None:
        added, check = complete_search(model, H, dH, lam, sigma_lo=float(complete_above),
                                       sigma_hi=float(growth_bound), f_max_hz=f_max_hz)
        if model.cluster_radius > 0:
            # the unstable slow motions of the free wheelset inside the rigid-body cluster
            # (Simulation I at the paper's resolution: 2.82 Hz, +7.70 1/s, which the search
            # from the rigid poles missed and the time loop's drift showed)
            added_r, check["rigid_box"] = complete_search(
                model, H, dH, np.concatenate([lam, added]),
                sigma_lo=max(float(complete_above), RIGID_BOX_SIGMA_MIN),
                sigma_hi=float(growth_bound), f_max_hz=f_max_hz,
                omega_range=(RIGID_BOX_OMEGA_MIN, 1.2 * model.cluster_radius))
            added = np.concatenate([added, added_r])
        if added.size:
            lam = np.concatenate([lam, added])
            start_pole = np.concatenate([start_pole, np.full(added.size, -1)])
            rigid = np.concatenate([rigid, np.zeros(added.size, bool)])
            order = np.lexsort((lam.real, lam.imag))
            lam, start_pole, rigid = lam[order], start_pole[order], rigid[order]
    k = lam.size
    wheel_mode = np.full(k, -1, dtype=np.int64)
    wheel_share = np.full(k, np.nan)
    rail_mode = np.full(k, -1, dtype=np.int64)
    rail_side = np.full(k, -1, dtype=np.int64)
    wfrac = np.full(k, np.nan)
    power = np.full((k, 2), np.nan)
    w2w = np.maximum(system.omega2_w, 0.0)
    # eigenvectors analysed: every unstable one, the rigid ones and the ``describe``
    # least-damped flexible ones (the rest: −1 / NaN; a structural solve each is not free)
    order = np.argsort(-np.where(rigid, -np.inf, lam.real))
    chosen = set(np.nonzero(lam.real > 0)[0]) | set(np.nonzero(rigid)[0]) \
        | set(order[:describe].tolist())
    for i, s in enumerate(lam):
        if i not in chosen:
            continue
        T = np.eye(6) - H(s) @ model.G(s)
        _, _, Vh = np.linalg.svd(T)
        f = Vh[-1].conj()
        y = model.G(s) @ f
        q, p = _mode_content(system, s, f)
        ew = 0.5 * (abs(s) ** 2 + w2w) * np.abs(q) ** 2
        er = 0.5 * (abs(s) ** 2 + system.omega2_r) * np.abs(p) ** 2
        tot = ew.sum() + er.sum()
        wfrac[i] = ew.sum() / tot if tot > 0 else 0.0
        wheel_mode[i] = int(np.argmax(ew))
        wheel_share[i] = ew.max() / max(ew.sum(), 1e-300)
        rs, rm = np.unravel_index(int(np.argmax(er)), er.shape)
        rail_side[i], rail_mode[i] = rs, rm
        for c in range(2):
            Ft = f[3 * c:3 * c + 2]
            xi = y[3 * c + 1:3 * c + 3]
            power[i, c] = 0.5 * float(np.real(np.vdot(Ft, system.speed * xi)))
        nrm = np.abs(power[i]).sum()
        if nrm > 0:
            power[i] /= nrm
    # an eigenvalue the completion added (no start pole) whose energy sits in a rigid-body mode
    # of the wheelset, the rails hardly moving, is the free wheelset's lateral/yaw motion just
    # outside the cluster radius: listed with the rigid-body ones
    for i in np.nonzero((start_pole < 0) & (wheel_mode >= 0))[0]:
        if system.rigid[wheel_mode[i]] and wfrac[i] > 0.9:
            rigid[i] = True
    return Stability(eigenvalues=lam, rigid=rigid, start_pole=start_pole,
                     wheel_mode=wheel_mode, wheel_share=wheel_share, rail_mode=rail_mode,
                     rail_side=rail_side, wheel_energy_fraction=wfrac, contact_power=power,
                     open_loop=poles, elements=elements,
                     info={"evaluations": res.evaluations, "starts": int(starts.size),
                           "completeness": check,
                           "failed_starts": res.failed_starts.tolist(),
                           "n_wheel_poles": int(np.count_nonzero(model.owner == 0)),
                           "n_rail_poles": int(np.count_nonzero(model.owner > 0))})


@dataclass
class EigenState:
    """The closed-loop eigenvector at s as the time loop's state (complex amplitudes)."""

    s: complex
    forces: np.ndarray  #: (6,) δ(F1, F2, F3) per contact
    inputs: np.ndarray  #: (6,) δ(δ, ξ1, ξ2) per contact
    q: np.ndarray  #: (nw,) wheelset modal coordinates at t = 0
    p: np.ndarray  #: (2, nr) rail modal coordinates
    traction: list  #: per contact the (2m,) traction increment of the step before t = 0
    elements: list


def eigen_state(system, model: ModalModel, elements, s: complex) -> EigenState:
    """The null vector f of I − H(s)G(s) (contact forces), the contact inputs y = G f, the
    structural response q = (s²I + sC + K)⁻¹ Φᵀ F (rails likewise) and, per contact, the
    traction δq_{−1} = z⁻¹ (I − M/z)⁻¹ N u of the step before t = 0 (u = (δξ1, δξ2, k_n δδ)):
    with these a time-domain run starts on the mode e^{st} (the cross-check of issue 13)."""
    H, _ = contact_law(system, elements)
    T = np.eye(6) - H(s) @ model.G(s)
    _, _, Vh = np.linalg.svd(T)
    f = Vh[-1].conj()
    y = model.G(s) @ f
    q, p = _mode_content(system, s, f)
    z = np.exp(s * elements[0].dt)
    trac = []
    for k, (c, e) in enumerate(zip(system.contacts, elements, strict=True)):
        kn = 1.5 * c.K_H * math.sqrt(c.delta_bar)
        u = np.array([y[3 * k + 1], y[3 * k + 2], kn * y[3 * k]])
        X = np.linalg.solve(np.eye(e.M.shape[0]) - e.M / z, e.N @ u)
        trac.append(X / z)
    return EigenState(s=s, forces=f, inputs=y, q=q, p=p, traction=trac, elements=elements)
