"""Eigenvalues of a structure closed by a frequency-dependent low-rank feedback.

The structure is linear and time-invariant with m_in force inputs and m_out outputs,

    ż = A z + B f,    y = C z,        G(s) = C (sI − A)⁻¹ B      (m_out × m_in),

and the contacts close the loop with a transfer matrix f = H(s) y (m_in × m_out) that may be
any analytic function of s (here: the linearised discrete contact step at z = e^{sΔt},
:mod:`railsqueal.contact.kalker_linear`). The closed-loop eigenvalues are the zeros of the
small determinant

    d(s) = det(I − H(s) G(s))                                            (m_in × m_in)

(Schur complement of the coupled state-space matrix on the low-rank coupling; the issue's
"zeros of a small determinant of receptances"). G is kept in pole–residue form, so one
evaluation costs O(n·m²) however large the structure:

    G(s) = Σ_j u_j r_jᵀ / (s − λ_j)  +  C₁ (sI − T₁)⁻¹ R₁

where the second term holds a cluster of eigenvalues that must not be split into simple poles
(the rigid-body modes: a free body's first-order matrix has Jordan blocks at 0), represented by
its invariant subspace (subspace iteration with a shifted inverse). The zeros are found by
the Newton–Maehly iteration on the characteristic function p(s) = d(s)·Π_k (s − λ_k), through
its logarithmic derivative, from each open-loop pole, with the zeros already found divided out
(Maehly's deflation; Stoer & Bulirsch, *Introduction to Numerical Analysis*, §5.5), so a
cluster of p poles yields p distinct zeros even when the coupling moves them far.

numpy/scipy, with the pole sums compiled (:mod:`railsqueal.stability._kernels`); no files.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sl

from railsqueal.stability import _kernels

__all__ = ["ModalModel", "coupled_eigenvalues", "RootResult", "count_eigenvalues", "ZeroCount",
           "complete_in_box"]


@dataclass
class ModalModel:
    """G(s) = Σ_j u_j r_jᵀ/(s − λ_j) + Σ_b C_b (sI − T_b)⁻¹ R_b [+ G₀ + s G₁] (see module
    docstring).

    The blocks b hold groups of eigenvalues that must not be split into simple poles: the
    rigid-body cluster at 0 and pairs of (nearly) coincident eigenvalues, whose individual
    eigenvectors are ill-conditioned while the pair's invariant subspace is not. ``owner``
    labels every entry of :attr:`all_poles` with the substructure it came from.
    """

    poles: np.ndarray  #: (n,) complex simple poles
    U: np.ndarray  #: (m_out, n) C v_j
    R: np.ndarray  #: (n, m_in) w_jᴴ B / (w_jᴴ v_j)
    blocks: list = field(default_factory=list)  #: [(T_b, C_b, R_b)]
    owner: np.ndarray | None = None  #: (n + Σ k_b,) int label per entry of all_poles
    cluster_radius: float = 0.0  #: |λ| below which eigenvalues form the rigid-body cluster
    #: the simple poles as evaluated: [(poles, Uᵀ (n, P, mo), R (n, P, mi), out (P, mo),
    #: in (P, mi))] — P parts sharing one pole set (the two rails), each on its own mo × mi
    #: channels; built from U, R when None (one part on every channel); see :meth:`combine`
    groups: list | None = None
    #: quasi-static terms G₀ + s G₁ (m_out × m_in) added to G(s): the residual flexibility of
    #: modes taken quasi-statically (no poles; None: none)
    static0: np.ndarray | None = None
    static1: np.ndarray | None = None

    @property
    def m_out(self) -> int:
        return self.U.shape[0]

    @property
    def m_in(self) -> int:
        return self.R.shape[1]

    @property
    def all_poles(self) -> np.ndarray:
        """Simple poles, then the blocks' eigenvalues in block order."""
        if not self.blocks:
            return self.poles
        return np.concatenate([self.poles] + [np.linalg.eigvals(T) for T, _, _ in self.blocks])

    def G(self, s: complex) -> np.ndarray:
        """Receptance (m_out, m_in) at complex s."""
        return self.G_dG(s)[0]

    def dG(self, s: complex) -> np.ndarray:
        """dG/ds at complex s."""
        return self.G_dG(s)[1]

    def G_dG(self, s: complex) -> tuple[np.ndarray, np.ndarray]:
        """(G, dG/ds) at complex s."""
        g, dg, _ = self.G_dG_trace(s)
        return g, dg

    def G_dG_trace(self, s: complex) -> tuple[np.ndarray, np.ndarray, complex]:
        """(G, dG/ds, Σ_k 1/(s − λ_k)) at complex s, the sum over :attr:`all_poles` (for a
        block, tr (sI − T_b)⁻¹). Simple poles and 2 × 2 blocks in one compiled pass each
        (:mod:`railsqueal.stability._kernels`); larger blocks (the rigid-body cluster) solved
        as a batch per size."""
        s = complex(s)
        g = np.zeros((self.m_out, self.m_in), complex)
        dg = np.zeros_like(g)
        trace = 0j
        gf, dgf = g.reshape(-1), dg.reshape(-1)
        for pr, pi, Pr, Pi, target, acc, parts in self._groups():
            trace += parts * _kernels.pole_sums(s, pr, pi, Pr, Pi, target, acc, gf, dgf)
        for T, Cb, Rb in self._batches():
            k = T.shape[1]
            if k == 2:
                trace += _kernels.pair_sums(s, T, Cb, Rb, g, dg)
                continue
            Z = s * np.eye(k) - T
            X = np.linalg.solve(Z, Rb)
            Y = np.linalg.solve(Z, X)
            g += np.einsum("bok,bki->oi", Cb, X)
            dg -= np.einsum("bok,bki->oi", Cb, Y)
            trace += np.trace(np.linalg.inv(Z), axis1=1, axis2=2).sum()
        if self.static0 is not None:
            g += self.static0 + s * self.static1
            dg += self.static1
        return g, dg, complex(trace)

    def _groups(self):
        """:attr:`groups` as the kernel reads them: pole real/imaginary parts, the residue
        entries u r_jᵀ of every part flattened to (n, K) real/imaginary, their flat index in
        the m_out × m_in result, a work array, the number of parts. One group of every
        channel if :attr:`groups` is None."""
        if self.groups is None:
            self.groups = [(self.poles, self.U.T[:, None, :], self.R[:, None, :],
                            np.arange(self.m_out)[None], np.arange(self.m_in)[None])]
        cache = getattr(self, "_groups_cache", None)
        if cache is None or cache[0] is not self.groups:
            conv = []
            for poles, UT, R, out, inn in self.groups:
                prod = np.einsum("jko,jki->jkoi", UT, R).reshape(len(poles), -1)
                target = (np.asarray(out)[:, :, None] * self.m_in
                          + np.asarray(inn)[:, None, :]).reshape(-1).astype(np.int64)
                poles = np.asarray(poles, dtype=complex)
                conv.append((np.ascontiguousarray(poles.real), np.ascontiguousarray(poles.imag),
                             np.ascontiguousarray(prod.real), np.ascontiguousarray(prod.imag),
                             target, np.zeros((4, target.size)), np.shape(UT)[1]))
            cache = (self.groups, conv)
            self._groups_cache = cache
        return cache[1]

    def _batches(self):
        """The blocks stacked by size: [(T (nb, k, k), C (nb, m_out, k), R (nb, k, m_in))]."""
        key = (len(self.blocks), id(self.blocks[0][0]) if self.blocks else 0,
               id(self.blocks[-1][0]) if self.blocks else 0)
        cache = getattr(self, "_batch_cache", None)
        if cache is None or cache[0] != key:
            sizes = sorted({b[0].shape[0] for b in self.blocks})
            out = []
            for k in sizes:
                sel = [b for b in self.blocks if b[0].shape[0] == k]
                out.append(tuple(np.ascontiguousarray(np.stack([b[i] for b in sel]),
                                                      dtype=complex) for i in range(3)))
            cache = (key, out)
            self._batch_cache = cache
        return cache[1]

    @classmethod
    def combine(cls, parts, out_index, in_index, m_out: int, m_in: int) -> ModalModel:
        """Sum of independent substructures: part i maps its inputs/outputs to the global
        channels ``in_index[i]`` / ``out_index[i]`` (G = Σ_i E_i G_i F_iᵀ). ``owner`` of the
        result: the part index. Parts that share one pole array (the same object: the two
        rails) are evaluated together, each on its own channels, one 1/(s − λ) per pole."""
        poles, Us, Rs, blocks, own_s, own_b = [], [], [], [], [], []
        for i, (p, oi, ii) in enumerate(zip(parts, out_index, in_index, strict=True)):
            oi, ii = np.asarray(oi), np.asarray(ii)
            poles.append(p.poles)
            U = np.zeros((m_out, p.poles.size), complex)
            U[oi] = p.U
            R = np.zeros((p.poles.size, m_in), complex)
            R[:, ii] = p.R
            Us.append(U)
            Rs.append(R)
            own_s.append(np.full(p.poles.size, i))
            for T, Cb, Rb in p.blocks:
                Cg = np.zeros((m_out, T.shape[0]), complex)
                Cg[oi] = Cb
                Rg = np.zeros((T.shape[0], m_in), complex)
                Rg[:, ii] = Rb
                blocks.append((T, Cg, Rg))
                own_b.append(np.full(T.shape[0], i))
        groups = {}
        for p, oi, ii in zip(parts, out_index, in_index, strict=True):
            key = (id(p.poles), p.m_out, p.m_in)
            groups.setdefault(key, []).append((p, np.asarray(oi), np.asarray(ii)))
        plan = [(g[0][0].poles, np.stack([p.U.T for p, _, _ in g], axis=1),
                 np.stack([p.R for p, _, _ in g], axis=1), np.stack([o for _, o, _ in g]),
                 np.stack([i for _, _, i in g])) for g in groups.values()]
        return cls(poles=np.concatenate(poles), U=np.hstack(Us), R=np.vstack(Rs),
                   blocks=blocks, owner=np.concatenate(own_s + own_b).astype(np.int64),
                   groups=plan)

    @classmethod
    def from_first_order(cls, A, B, C, *, cluster_radius: float = 0.0, group_rtol: float = 1e-5,
                         check_points=None, rtol: float = 1e-8) -> ModalModel:
        """Pole–residue form of C (sI − A)⁻¹ B (dense A).

        Eigenvalues with |λ| < ``cluster_radius`` are kept together as an invariant
        subspace (right and left bases from subspace iteration with (A − σI)⁻¹, σ inside the
        cluster disc). Eigenvalues closer than ``group_rtol``·|λ| to each other form a group
        represented by the oblique projection of A on their computed right/left eigenvectors,
        C V_g (s W_gᴴV_g − W_gᴴ A V_g)⁻¹ W_gᴴ B (the full Gram matrix W_gᴴV_g, not its
        diagonal: the cross terms of nearly coincident eigenvalues are what goes wrong with
        simple poles). The decomposition is checked against a direct solve at
        ``check_points`` (default: three points across the spectrum); a relative mismatch
        above ``rtol`` raises.
        """
        A = np.asarray(A, dtype=complex)
        B = np.asarray(B, dtype=complex)
        C = np.asarray(C, dtype=complex)
        n = A.shape[0]
        lam, W, V = sl.eig(A, left=True, right=True, check_finite=False)
        inc = np.abs(lam) < cluster_radius
        group = np.full(n, -1)
        rest = np.nonzero(~inc)[0]
        order = rest[np.lexsort((lam[rest].real, lam[rest].imag))]
        g = 0
        for a, b in zip(order[:-1], order[1:], strict=True):
            if abs(lam[a] - lam[b]) <= group_rtol * max(abs(lam[a]), 1e-300):
                if group[a] < 0:
                    group[a] = g
                    g += 1
                group[b] = group[a]
        simple = ~inc & (group < 0)
        Vk, Wk = V[:, simple], W[:, simple]
        norm = np.einsum("ij,ij->j", Wk.conj(), Vk)
        model = cls(poles=lam[simple], U=C @ Vk, R=(Wk.conj().T @ B) / norm[:, None],
                    cluster_radius=cluster_radius)
        k = int(np.count_nonzero(inc))
        if k:
            Q, Y, T1 = _cluster_subspace(A, k, cluster_radius)
            model.blocks.append((T1, C @ Q, Y.conj().T @ B))
        for gi in range(g):
            sel = np.nonzero(group == gi)[0]
            Vg, Wg = V[:, sel], W[:, sel]
            Gm = Wg.conj().T @ Vg
            T = np.linalg.solve(Gm, Wg.conj().T @ A @ Vg)
            model.blocks.append((T, C @ Vg, np.linalg.solve(Gm, Wg.conj().T @ B)))
        if check_points is None:
            w = max(float(np.abs(lam.imag).max()), 1.0)
            check_points = 1j * np.array([0.37, 0.61, 0.93]) * w + 0.05 * w
        for s in np.atleast_1d(check_points):
            direct = C @ np.linalg.solve(s * np.eye(n) - A, B)
            err = np.max(np.abs(model.G(s) - direct)) / max(np.max(np.abs(direct)), 1e-300)
            if not err <= rtol:
                raise np.linalg.LinAlgError(
                    f"pole-residue form of the {n}-state system does not reproduce the direct "
                    f"receptance at s = {s:.4g}: relative error {err:.2e} > {rtol:g} "
                    "(ill-conditioned or defective eigenvectors)")
        return model

    @classmethod
    def from_second_order(cls, M, C, K, B_in, C_disp, C_vel=None, **kw) -> ModalModel:
        """M ẍ + C ẋ + K x = B_in f, y = C_disp x + C_vel ẋ (dense, M invertible)."""
        M = np.asarray(M, float)
        n = M.shape[0]
        Minv = np.linalg.inv(M)
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
        B = np.vstack([np.zeros((n, np.shape(B_in)[1])), Minv @ B_in])
        Cv = np.zeros_like(C_disp) if C_vel is None else C_vel
        return cls.from_first_order(A, B, np.hstack([C_disp, Cv]), **kw)


def _cluster_subspace(A: np.ndarray, k: int, radius: float, iters: int = 60):
    """Right (Q) and left (Y, Yᴴ Q = I) invariant subspaces of the k eigenvalues of A inside
    |λ| < radius, and T₁ = Yᴴ A Q, by subspace iteration with (A − σI)⁻¹ and (A − σI)⁻ᴴ."""
    n = A.shape[0]
    sigma = 0.31 * radius * (1.0 + 0.7j)
    lu = sl.lu_factor(A - sigma * np.eye(n), check_finite=False)
    rng = np.random.default_rng(1)
    Q = rng.standard_normal((n, k)) + 0j
    Y = rng.standard_normal((n, k)) + 0j
    for _ in range(iters):
        Q, _ = np.linalg.qr(sl.lu_solve(lu, Q, check_finite=False))
        Y, _ = np.linalg.qr(sl.lu_solve(lu, Y, trans=2, check_finite=False))
    # biorthogonalise: Y ← Y (Qᴴ Y)⁻¹ᴴ so that Yᴴ Q = I
    Y = Y @ np.linalg.inv(Y.conj().T @ Q).conj().T
    T1 = Y.conj().T @ A @ Q
    res = np.linalg.norm(A @ Q - Q @ T1) / max(np.linalg.norm(A @ Q), 1e-300)
    if not res < 1e-8:
        raise np.linalg.LinAlgError(f"cluster subspace of {k} eigenvalues within {radius:g} "
                                    f"not converged (residual {res:.1e})")
    return Q, Y, T1


def _return_difference(model: ModalModel, H, dH, s: complex):
    """T = I − H(s) G(s), d log det T/ds = tr(T⁻¹ T′) and Σ_k 1/(s − λ_k) over every pole, at
    s. ``dH``: derivative of H (None: a central difference of H, which is smooth)."""
    Hs = H(s)
    g, dg, pole_trace = model.G_dG_trace(s)
    if dH is not None:
        dHs = dH(s)
    else:
        h = 1e-6 * max(abs(s), 1.0)
        dHs = (H(s + h) - H(s - h)) / (2.0 * h)
    T = np.eye(model.m_in) - Hs @ g
    rate = np.trace(np.linalg.solve(T, -(dHs @ g + Hs @ dg)))
    return T, complex(rate), pole_trace


@dataclass
class RootResult:
    eigenvalues: np.ndarray  #: (k,) closed-loop eigenvalues, Im ≥ 0
    start_pole: np.ndarray  #: (k,) index into model.all_poles of the start of each
    iterations: np.ndarray
    failed_starts: np.ndarray  #: start poles from which Muller did not converge
    evaluations: int


def coupled_eigenvalues(model: ModalModel, H, starts=None, *, dH=None, tol: float = 1e-12,
                        maxit: int = 100, passes: int = 1, multiply: str = "starts",
                        known=(), return_details: bool = False):
    """Closed-loop eigenvalues (Im s ≥ 0) of ``model`` with the feedback f = H(s) y.

    Newton–Maehly iteration on the characteristic function p(s) = det(I − H G)·Π_k (s − λ_k)
    (open-loop poles multiplied out, so p is analytic at them), through its logarithmic
    derivative

        p'/p = tr((I − HG)⁻¹ (I − HG)') + Σ_k 1/(s − λ_k).

    ``multiply`` = "starts": the product runs over the start poles, every pole equal to one of
    them (the two rails share their poles) and their conjugates; "all": every pole (also
    when ``starts`` are points); "none": p = det(I − HG) (points only: the iteration then
    cannot land on an open-loop pole the contact does not reach). A pole the search does not
    start from has a closed-loop zero next to it that nearly cancels it in det(I − HG);
    multiplying it out would turn that dipole into a zero of p that attracts the iteration.
    A twin of a start pole left as a pole of p would repel it: from 1e-6 off, Newton's step
    doubles the distance each time (≈ 20 wasted steps). The zeros are those of det(I − HG)
    either way.

    Each iteration divides out the zeros already found (and their conjugates): Δs = −1/(p'/p −
    Σ_r 1/(s − r)). Started next to each of ``starts``; a zero that comes out real uses up
    only half of a conjugate pair, so the search is repeated from the conjugate pole.
    ``dH``: derivative of H (default: central difference of H, which is smooth). ``passes``
    > 1 repeats the search from every start with all zeros found divided out (zeros that no
    pole leads to in the first pass, e.g. a mode pushed far by a stiff contact). Returns the
    zeros sorted by (Im, Re); with ``return_details`` a :class:`RootResult`. ``known``: zeros
    found before (Im ≥ 0), divided out from the start and not returned again.
    """
    poles = model.all_poles
    m = model.m_in
    eye = np.eye(m)
    nev = [0]
    if starts is None:
        starts = np.nonzero(poles.imag >= 0.0)[0]
    starts = np.asarray(starts)
    if multiply not in ("starts", "all", "none"):
        raise ValueError(f"multiply: value {multiply!r}; expected 'starts', 'all' or 'none'")
    if multiply == "none":
        multiplied = np.zeros(0, complex)
    elif multiply == "all" or np.iscomplexobj(starts):
        multiplied = None  # every pole: the kernel's trace
    else:
        sp_ = poles[starts.astype(np.int64)]
        twin = np.zeros(poles.size, bool)
        for x in np.unique(sp_):
            twin |= np.abs(poles - x) <= 1e-12 * max(abs(x), 1.0)
        sp_ = poles[twin]
        multiplied = np.concatenate([sp_, sp_[sp_.imag > 0.0].conj()])

    def logder(s, found):
        nev[0] += 1
        _, rate, pole_trace = _return_difference(model, H, dH, s)
        if multiplied is not None:
            pole_trace = np.sum(1.0 / (s - multiplied))
        val = rate + pole_trace
        if found:
            r = np.asarray(found)
            val -= np.sum(1.0 / (s - r))
            cj = r[np.abs(r.imag) > 1e-9 * np.maximum(np.abs(r), 1.0)].conjugate()
            val -= np.sum(1.0 / (s - cj))
        return val

    def newton(s0, found):
        s = s0
        for it in range(1, maxit + 1):
            if np.any(s == poles):
                # landed exactly on an open-loop pole: a mode the feedback does not reach
                # (e.g. H = 0) is a closed-loop eigenvalue there
                return s, it, True
            with np.errstate(divide="ignore", invalid="ignore"):
                try:
                    d = logder(s, found)
                except np.linalg.LinAlgError:  # I − HG exactly singular: s is a zero
                    return s, it, True
            if not np.isfinite(d) or d == 0:
                return s, it, False
            step = -1.0 / d
            s = s + step
            if abs(step) <= tol * max(abs(s), 1.0):
                return s, it, True
        return s, maxit, False

    points = starts.astype(complex) if np.iscomplexobj(starts) else poles[starts.astype(np.int64)]
    labels = np.arange(points.size) if np.iscomplexobj(starts) else starts.astype(np.int64)
    order = np.argsort(points.imag, kind="stable")
    found: list[complex] = [complex(x) for x in np.atleast_1d(known)]
    n_known = len(found)
    origin, its, failed = [], [], []
    nsimple = model.poles.size

    def is_new(x):
        """x is not a zero found already — or it is a multiple one: as many copies are kept as
        there are open-loop poles there (a semisimple double eigenvalue the feedback does not
        split, e.g. a mode pair the contact does not reach)."""
        tol = 1e-10 * max(abs(x), 1.0)
        n_found = sum(abs(x - r) <= tol for r in found)
        if n_found == 0:
            return True
        return n_found < int(np.count_nonzero(np.abs(poles - x) <= 1e-8 * max(abs(x), 1.0)))

    def first_order(j, lj):
        """λ_j + R_jᵀ (I − H G_rest)⁻¹ H U_j at s = λ_j (the det lemma with the pole's own
        term split off: exact for an isolated pole, a good start otherwise)."""
        if np.iscomplexobj(starts) or j >= nsimple:
            return None
        same = model.poles == lj  # the pole itself (and an identical twin elsewhere)
        r = 1.0 / np.where(same, 1.0, lj - model.poles)
        r[same] = 0.0
        g = (model.U * r) @ model.R
        for T, Cb, Rb in model._batches():
            g = g + np.einsum("bok,bki->oi", Cb, np.linalg.solve(lj * np.eye(T.shape[1]) - T, Rb))
        Hs = H(lj)
        try:
            d = model.R[j] @ np.linalg.solve(eye - Hs @ g, Hs @ model.U[:, j])
        except np.linalg.LinAlgError:
            return None
        return lj + d if np.isfinite(d) else None

    for j, lj in zip(labels[order], points[order], strict=True):
        off = 1e-6 * max(abs(lj), 1.0) * (1.0 + 1.0j)
        s1 = first_order(j, lj)
        first = s1 + off if s1 is not None else lj + off
        for s0 in (first, lj.conjugate() + off.conjugate()):
            x, it, ok = newton(s0, found)
            if not ok:
                failed.append(int(j))
                break
            if abs(x.imag) <= 1e-9 * max(abs(x), 1.0):
                x = complex(x.real, 0.0)
            elif x.imag < 0.0:
                x = x.conjugate()
            if is_new(x):
                found.append(complex(x))
                origin.append(int(j))
                its.append(it)
            # a real zero uses up only half of a conjugate pole pair: look for its partner
            if x.imag != 0.0 or lj.imag == 0.0:
                break
    if passes > 1:
        # further passes: every start again with all zeros found so far divided out; any new
        # zero is a closed-loop eigenvalue the first pass reached from no pole
        for _ in range(passes - 1):
            for j, lj in zip(labels[order], points[order], strict=True):
                off = 1e-6 * max(abs(lj), 1.0) * (1.0 + 1.0j)
                x, it, ok = newton(lj + off, found)
                if not ok:
                    continue
                x = complex(x.real, 0.0) if abs(x.imag) <= 1e-9 * max(abs(x), 1.0) else x
                x = x.conjugate() if x.imag < 0.0 else x
                if is_new(x):
                    found.append(complex(x))
                    origin.append(int(j))
                    its.append(it)
    lam = np.asarray(found[n_known:], dtype=complex)
    idx = np.lexsort((lam.real, lam.imag))
    if return_details:
        return RootResult(eigenvalues=lam[idx], start_pole=np.asarray(origin, dtype=np.int64)[idx],
                          iterations=np.asarray(its, dtype=np.int64)[idx],
                          failed_starts=np.asarray(failed, dtype=np.int64), evaluations=nev[0])
    return lam[idx]


@dataclass
class ZeroCount:
    """The argument principle on a rectangle of the s plane (:func:`count_eigenvalues`)."""

    corners: tuple  #: (σ_lo, σ_hi, ω_lo, ω_hi): Re s in 1/s, Im s in rad/s
    winding: int  #: change of arg det(I − H G) around the boundary / 2π (zeros − poles of d)
    open_loop: int  #: open-loop poles inside
    evaluations: int
    #: (1/2πi)∮ s d log p: the sum of the closed-loop eigenvalues inside (Hermite rule on the
    #: boundary samples, fourth order in the step: a start for Newton, not a result)
    moment: complex = 0j

    @property
    def eigenvalues(self) -> int:
        """Closed-loop eigenvalues inside: winding + open-loop poles (the zeros of
        p = d·Π(s − λ_k))."""
        return self.winding + self.open_loop


def count_eigenvalues(model: ModalModel, H, corners, *, dH=None, max_phase: float = 0.4,
                      max_evaluations: int = 200_000) -> ZeroCount:
    """Number of closed-loop eigenvalues inside the rectangle ``corners`` = (σ_lo, σ_hi,
    ω_lo, ω_hi) by the argument principle, independent of the search: the change of
    arg d(s), d = det(I − H G), along the boundary (counter-clockwise) is 2π × (zeros − poles
    of d inside), and the closed-loop eigenvalues are the zeros of d·Π_k (s − λ_k), so their
    number is the winding number plus the open-loop poles inside (H must be analytic in the
    rectangle: for the discrete contact, Re s > ln ρ/Δt).

    The phase is followed in steps whose change of log d, predicted by the trapezoidal rule on
    d'/d = tr((I − HG)⁻¹ (I − HG)') (``dH``: derivative of H; default a central difference),
    stays below ``max_phase`` rad and agrees with the change of the computed arg d to 1/4 of
    it; a step that fails is halved. The derivative rules out a whole turn of the phase hidden
    between two samples (the wrapped difference alone cannot see it). A zero or pole on the
    boundary makes the count undefined: the boundary must keep clear of them (the caller
    chooses it between the eigenvalues it knows). ``max_evaluations`` bounds the cost.
    """
    s_lo, s_hi, w_lo, w_hi = (float(c) for c in corners)
    if not (s_hi > s_lo and w_hi > w_lo):
        raise ValueError(f"corners: value {corners!r}; expected σ_lo < σ_hi and ω_lo < ω_hi")
    nev = [0]

    def log_det(s):
        """(log d, d'/d) at s."""
        nev[0] += 1
        if nev[0] > max_evaluations:
            raise RuntimeError(f"count_eigenvalues: more than {max_evaluations} evaluations on "
                               f"the boundary of {corners!r} (a zero or pole on it?)")
        T, rate, _ = _return_difference(model, H, dH, s)
        sign, logabs = np.linalg.slogdet(T)
        if sign == 0 or not np.isfinite(logabs):
            raise ZeroDivisionError(f"det(I − HG) = 0 at s = {s:.6g} on the boundary")
        return complex(logabs, np.angle(sign)), rate

    path = [complex(s_lo, w_lo), complex(s_hi, w_lo), complex(s_hi, w_hi), complex(s_lo, w_hi)]
    total = 0.0
    moment = 0j
    for a, b in zip(path, path[1:] + path[:1], strict=True):
        length = abs(b - a)
        t, h = 0.0, 1.0 / 64.0
        La, Ra = log_det(a)
        while t < 1.0:
            h = min(h, 1.0 - t, 0.7 * max_phase / max(abs(Ra) * length, 1e-300))
            while True:
                Lb, Rb = log_det(a + (t + h) * (b - a))
                pred = 0.5 * (Ra + Rb) * h * (b - a)
                dphi = (Lb.imag - La.imag + math.pi) % (2.0 * math.pi) - math.pi
                if (abs(pred) <= max_phase and abs(dphi - pred.imag) <= 0.25 * max_phase
                        and abs(Lb.real - La.real) <= 4.0):
                    break
                h *= 0.5
                if h * length < 1e-13 * max(abs(a), abs(b), 1.0):
                    raise ZeroDivisionError(f"count_eigenvalues: det(I − HG) varies too fast "
                                            f"near s = {a + t * (b - a):.6g} (a zero or pole on "
                                            "the boundary?)")
            total += dphi
            # ∫ s dL over the step, L = log d continued: [s L] − ∫ L ds with L Hermite-cubic
            # between the two samples (values and d'/d): fourth order in the step
            ds = h * (b - a)
            sa = a + t * (b - a)
            l_a = complex(La.real, 0.0)
            l_b = complex(Lb.real, dphi)
            moment += ((sa + ds) * l_b - sa * l_a - 0.5 * ds * (l_a + l_b)
                       - ds * ds * (Ra - Rb) / 12.0)
            t += h
            La, Ra = Lb, Rb
            h *= 2.0
    winding = total / (2.0 * math.pi)
    n = int(round(winding))
    if abs(winding - n) > 1e-6:
        raise ArithmeticError(f"count_eigenvalues: winding {winding!r} is not an integer")
    poles = model.all_poles
    inside = (poles.real > s_lo) & (poles.real < s_hi) & (poles.imag > w_lo) & (poles.imag < w_hi)
    return ZeroCount(corners=(s_lo, s_hi, w_lo, w_hi), winding=n,
                     open_loop=int(np.count_nonzero(inside)), evaluations=nev[0],
                     moment=moment / (2j * math.pi) + complex(np.sum(poles[inside])))


def complete_in_box(model: ModalModel, H, corners, found, *, dH=None, depth: int = 16,
                    ways: int = 8, max_evaluations: int = 200_000):
    """Every closed-loop eigenvalue inside the rectangle ``corners`` that ``found`` misses,
    by the argument principle and subdivision: where :func:`count_eigenvalues` counts more
    eigenvalues than ``found`` has inside, the box is split along its longer side into
    ``ways`` parts (each counted again) until a box holds one missing eigenvalue and
    Newton–Maehly from the box's moment (then its centre), with every known zero divided out,
    converges inside it. Returns (the missing eigenvalues,
    the count of the whole box, evaluations). A count below the found number raises (a
    duplicate, or a zero outside its box)."""
    found = [complex(x) for x in np.atleast_1d(found)]
    missing: list[complex] = []
    nev = [0]

    def inside(x, b):
        return b[0] < x.real < b[1] and b[2] < x.imag < b[3]

    moments = {}

    def count(b):
        c = count_eigenvalues(model, H, b, dH=dH, max_evaluations=max_evaluations)
        nev[0] += c.evaluations
        moments[b] = c.moment
        return c.eigenvalues

    def search(b, n_box, level):
        have = [x for x in found + missing if inside(x, b)]
        if n_box <= len(have):
            if n_box < len(have):
                raise ArithmeticError(f"argument principle: {n_box} eigenvalues in {b!r}, "
                                      f"{len(have)} found there")
            return
        if n_box - len(have) == 1:
            # start where the box's moment puts the one missing eigenvalue, else its centre
            guess = [complex(0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]))]
            if b in moments:
                guess.insert(0, moments[b] - sum(have))
            # d alone from the moment (the unstarted poles multiplied out would attract it to
            # their dipoles), then with every pole multiplied out (a mode the contact does not
            # reach is a zero of p only)
            tries = [(g, m) for g in guess for m in ("none", "all")]
            for s0, mult in tries:
                res = coupled_eigenvalues(model, H, np.array([s0]), dH=dH, multiply=mult,
                                          known=found + missing, return_details=True)
                nev[0] += res.evaluations
                for x in res.eigenvalues:
                    if inside(x, b):
                        missing.append(complex(x))
                        return
        if level >= depth:
            raise ArithmeticError(f"argument principle: {n_box - len(have)} eigenvalue(s) in "
                                  f"{b!r} not located after {depth} subdivisions")
        # split the longer side into ``ways`` parts, a little off equal spacing (a zero on a
        # cut would make the count undefined); the last part's count is the remainder
        k = 0 if (b[1] - b[0]) > (b[3] - b[2]) else 2
        cuts = b[k] + (b[k + 1] - b[k]) * (np.arange(1, ways) + 0.0137) / ways
        edges = [b[k], *cuts, b[k + 1]]
        parts = []
        for lo, hi in zip(edges[:-1], edges[1:], strict=True):
            part = list(b)
            part[k], part[k + 1] = lo, hi
            parts.append(tuple(part))
        left = n_box
        for i, part in enumerate(parts):
            n_part = count(part) if i < len(parts) - 1 else left
            left -= n_part
            search(part, n_part, level + 1)

    total = count(tuple(float(c) for c in corners))
    search(tuple(float(c) for c in corners), total, 0)
    return np.asarray(missing, dtype=complex), total, nev[0]
