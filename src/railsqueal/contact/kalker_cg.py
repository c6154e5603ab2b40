"""Active-set Newton iteration with preconditioned conjugate gradients on FFT products for the
transient (shift and non-steady) tangential step of Kalker's theory (issue 15, item 2).

The step's discrete problem (docs/theory/contact_kalker.md, "Newton–CG") is the minimisation of
the complementary energy

    f(q) = ½ qᵀ A q + (w − h)ᵀ q   subject to |q_I| ≤ g_I for every element I,

with A the influence matrix of the elements in contact (symmetric positive definite), w the
rigid slip distance and h the previous displacement of the same particles; its gradient is the
slip distance S = A q + w − h and its KKT conditions are Coulomb's law (S_I = 0 where
|q_I| < g_I, S_I = −λ_I q_I/g_I with λ_I = |S_I| ≥ 0 on the bound). The Gauss–Seidel solvers of
:mod:`railsqueal.contact.kalker` descend f one element at a time, each sweep one dense product;
this iteration descends it by Newton steps on the current stick/slip partition:

* stick elements (|q_I| < g_I, or on the bound with λ_I < 0) keep both traction components as
  unknowns, equation S_I = 0;
* slip elements (on the bound, λ_I = −n_I·S_I ≥ 0, n_I = q_I/g_I) keep the angle of the traction,
  q_I = g_I (cos θ_I, sin θ_I), equation t_I·S_I = 0 (t_I = n_I rotated by +90°), whose
  derivative with respect to the arc length τ_I = g_I δθ_I is t_I·(A δq)_I + (λ_I/g_I) τ_I.

The Newton matrix is H = Tᵀ A T + diag(λ/g) with T the tangent basis (identity on stick, t_I on
slip): the reduced Hessian of f on the bound, symmetric positive definite, solved by conjugate
gradients with its diagonal as the preconditioner; each CG iteration is one influence product,
by FFT (:mod:`railsqueal.contact.kalker_fft`). The step moves stick elements by δq (projected
back onto the disc where it leaves it) and rotates slip elements by τ/g (exactly on the bound);
it is accepted when f does not increase (else halved). The stopping test is the Gauss–Seidel
solvers': no element's exact best response (the local problem, :mod:`kalker_local`) differs
from its traction by more than the fast path's bound. When the Newton iteration does not meet
it within its budget the caller falls back to the Gauss–Seidel sweeps, which converge from any
start.

Everything is ``@numba.njit(cache=True)`` on preallocated arrays (no allocation).
"""

from __future__ import annotations

import math

import numba

from railsqueal.contact.kalker_fft import fft_product
from railsqueal.contact.kalker_local import local_solve
from railsqueal.contact.types import ADHESION, SLIP

#: slots of the (CG_SLOTS, n1, n2) work array
_TYP, _N1, _N2, _LAM, _X1, _X2, _R1, _R2, _Z1, _Z2, _P1, _P2, _H1, _H2, _T1, _T2, _A1, _A2, \
    _QB1, _QB2, _UB1, _UB2, _RAD, _GRAD = range(24)
CG_SLOTS = 24
#: element types in the work array
_OUT, _STICK, _SLIPT = 0.0, 1.0, 2.0
#: an element is ε-active (its radius moved by a scaled gradient step, its angle by Newton)
#: when |q| ≥ (1 − EPS_ACTIVE)·g and −∂f/∂|q| > 0 (Bertsekas 1982, projected Newton)
EPS_ACTIVE = 1e-2
#: CG stops when the reduced residual is below CG_RTOL of the Newton right-hand side ...
CG_RTOL = 1e-3
#: ... or below CG_ATOL × diag × the outer stopping bound (traction units)
CG_ATOL = 1e-2
#: largest rotation of a slip element's traction in one Newton step (rad)
_MAX_TURN = 0.5
#: halvings of the Newton step before the iteration gives up (fall back)
_MAX_HALVINGS = 6


@numba.njit(cache=True)
def _check(a11, a22, ilo, ihi, jlo, jhi, w1, w2, h1, h2, u1, u2, q1, q2, g, qp1, qp2, s1, s2,
           status):
    """Every element's exact best response with the others fixed (one Jacobi pass, no
    product): returns (max-norm of its change, max|q|, max|q − q'|, max g); the slip and the
    adhesion/slip status of the best responses go to s and status."""
    dmax = 0.0
    qmax = 0.0
    inc = 0.0
    gmax = 0.0
    for i in range(ilo, ihi):
        for j in range(jlo[i], jhi[i]):
            r1 = w1[i, j] - h1[i, j] + u1[i, j] - a11 * q1[i, j]
            r2 = w2[i, j] - h2[i, j] + u2[i, j] - a22 * q2[i, j]
            n1v, n2v, sa, sb, slip = local_solve(r1, r2, a11, a22, g[i, j])
            dmax = max(dmax, abs(n1v - q1[i, j]), abs(n2v - q2[i, j]))
            qmax = max(qmax, abs(q1[i, j]), abs(q2[i, j]))
            inc = max(inc, abs(q1[i, j] - qp1[i, j]), abs(q2[i, j] - qp2[i, j]))
            gmax = max(gmax, g[i, j])
            s1[i, j] = sa
            s2[i, j] = sb
            status[i, j] = SLIP if slip else ADHESION
    return dmax, qmax, inc, gmax


@numba.njit(cache=True)
def _predict(a11, a22, ilo, ihi, jlo, jhi, w1, w2, h1, h2, u1, u2, q1, q2, g, cw):
    """Put the elements whose best response slips but which are not yet near their bound
    (|q| < (1 − EPS_ACTIVE) g) at that best response, on the bound (the partition the Newton
    step would otherwise find one iteration later); q and u before it are kept in the QB/UB
    slots. Returns the number of elements moved."""
    moved = 0
    for i in range(ilo, ihi):
        for j in range(jlo[i], jhi[i]):
            cw[_QB1, i, j] = q1[i, j]
            cw[_QB2, i, j] = q2[i, j]
            cw[_UB1, i, j] = u1[i, j]
            cw[_UB2, i, j] = u2[i, j]
            gg = g[i, j]
            if gg <= 0.0:
                continue
            qn = math.sqrt(q1[i, j] * q1[i, j] + q2[i, j] * q2[i, j])
            if qn >= (1.0 - EPS_ACTIVE) * gg:
                continue
            r1 = w1[i, j] - h1[i, j] + u1[i, j] - a11 * q1[i, j]
            r2 = w2[i, j] - h2[i, j] + u2[i, j] - a22 * q2[i, j]
            n1v, n2v, sa, sb, slip = local_solve(r1, r2, a11, a22, gg)
            if slip:
                q1[i, j] = n1v
                q2[i, j] = n2v
                moved += 1
    return moved


@numba.njit(cache=True)
def _objective(ilo, ihi, jlo, jhi, w1, w2, h1, h2, u1, u2, q1, q2):
    """f(q) = ½ q·A q + (w − h)·q with u = A q."""
    f = 0.0
    for i in range(ilo, ihi):
        for j in range(jlo[i], jhi[i]):
            f += q1[i, j] * (0.5 * u1[i, j] + w1[i, j] - h1[i, j])
            f += q2[i, j] * (0.5 * u2[i, j] + w2[i, j] - h2[i, j])
    return f


@numba.njit(cache=True)
def _partition(a11, a22, ilo, ihi, jlo, jhi, w1, w2, h1, h2, u1, u2, q1, q2, g, cw):
    """Free/ε-active partition at q and the Newton right-hand side (minus the reduced
    gradient) into the R slots; returns its max-norm.

    ε-active ("slip") elements, |q_I| ≥ (1 − EPS_ACTIVE) g_I with λ_I = −n_I·S_I > 0
    (n_I = q_I/|q_I|: the energy decreases outward), keep their angle as the Newton unknown,
    with the curvature term λ_I/|q_I|, and take a scaled gradient step λ_I/(nᵀ diag(a) n) in
    their radius, projected onto the bound (slots N, LAM = λ/|q|, RAD = |q|, GRAD = the radial
    step); the others ("stick") keep both components, equation S_I = 0."""
    rmax = 0.0
    for i in range(ilo, ihi):
        for j in range(jlo[i], jhi[i]):
            S1 = w1[i, j] - h1[i, j] + u1[i, j]
            S2 = w2[i, j] - h2[i, j] + u2[i, j]
            gg = g[i, j]
            typ = _STICK
            if gg <= 0.0:
                typ = _OUT
                cw[_R1, i, j] = 0.0
                cw[_R2, i, j] = 0.0
            else:
                qn = math.sqrt(q1[i, j] * q1[i, j] + q2[i, j] * q2[i, j])
                if qn >= (1.0 - EPS_ACTIVE) * gg:
                    e1 = q1[i, j] / qn
                    e2 = q2[i, j] / qn
                    lam = -(e1 * S1 + e2 * S2)
                    if lam > 0.0:
                        typ = _SLIPT
                        cw[_N1, i, j] = e1
                        cw[_N2, i, j] = e2
                        cw[_LAM, i, j] = lam / qn
                        cw[_RAD, i, j] = qn
                        cw[_GRAD, i, j] = lam / (a11 * e1 * e1 + a22 * e2 * e2)
                        # t = (−e2, e1)
                        cw[_R1, i, j] = -(-e2 * S1 + e1 * S2)
                        cw[_R2, i, j] = 0.0
                if typ == _STICK:
                    cw[_R1, i, j] = -S1
                    cw[_R2, i, j] = -S2
            cw[_TYP, i, j] = typ
            rmax = max(rmax, abs(cw[_R1, i, j]), abs(cw[_R2, i, j]))
    return rmax


@numba.njit(cache=True)
def _slip_scale(a11, a22, cw, i, j):
    """√(tᵀDt/(tᵀDt + λ/|q|)) of a slip element: the influence's share of its diagonal."""
    e1 = cw[_N1, i, j]
    e2 = cw[_N2, i, j]
    dA = a11 * e2 * e2 + a22 * e1 * e1
    return math.sqrt(dA / (dA + cw[_LAM, i, j]))


@numba.njit(cache=True)
def _expand(a11, a22, ilo, ihi, jlo, jhi, cw, src1, src2, scaled):
    """T slots = T·v for the reduced vector v in slots (src1, src2): v on stick elements,
    v1·t on slip elements (times :func:`_slip_scale` if ``scaled``), 0 elsewhere."""
    for i in range(ilo, ihi):
        for j in range(jlo[i], jhi[i]):
            typ = cw[_TYP, i, j]
            if typ == _STICK:
                cw[_T1, i, j] = cw[src1, i, j]
                cw[_T2, i, j] = cw[src2, i, j]
            elif typ == _SLIPT:
                v = cw[src1, i, j]
                if scaled:
                    v *= _slip_scale(a11, a22, cw, i, j)
                cw[_T1, i, j] = -cw[_N2, i, j] * v
                cw[_T2, i, j] = cw[_N1, i, j] * v
            else:
                cw[_T1, i, j] = 0.0
                cw[_T2, i, j] = 0.0


@numba.njit(cache=True)
def _reduce(a11, a22, ilo, ihi, jlo, jhi, cw, dst1, dst2, scaled):
    """Slots (dst1, dst2) = Tᵀ·y for the full vector y in the A slots: y on stick elements,
    t·y in the first slot on slip elements (times :func:`_slip_scale` if ``scaled``), 0
    elsewhere — the transpose of :func:`_expand`."""
    for i in range(ilo, ihi):
        for j in range(jlo[i], jhi[i]):
            typ = cw[_TYP, i, j]
            if typ == _STICK:
                cw[dst1, i, j] = cw[_A1, i, j]
                cw[dst2, i, j] = cw[_A2, i, j]
            elif typ == _SLIPT:
                v = -cw[_N2, i, j] * cw[_A1, i, j] + cw[_N1, i, j] * cw[_A2, i, j]
                if scaled:
                    v *= _slip_scale(a11, a22, cw, i, j)
                cw[dst1, i, j] = v
                cw[dst2, i, j] = 0.0
            else:
                cw[dst1, i, j] = 0.0
                cw[dst2, i, j] = 0.0


@numba.njit(cache=True)
def _dot(ilo, ihi, jlo, jhi, cw, a1, a2, b1, b2):
    """Σ a·b over the contact for the slot pairs (a1, a2), (b1, b2)."""
    d = 0.0
    for i in range(ilo, ihi):
        for j in range(jlo[i], jhi[i]):
            d += cw[a1, i, j] * cw[b1, i, j] + cw[a2, i, j] * cw[b2, i, j]
    return d


@numba.njit(cache=True)
def _hprod(Kf, a11, a22, ilo, ihi, jlo, jhi, fw, f1, f2, cw):
    """H·p (P slots) into the H slots: expand T p, one influence product, reduce, plus the
    slip elements' curvature λ/|q|; returns p·Hp."""
    _expand(a11, a22, ilo, ihi, jlo, jhi, cw, _P1, _P2, False)
    fft_product(Kf, cw[_T1], cw[_T2], ilo, ihi, jlo, jhi, ilo, ihi, jlo, jhi, fw, f1, f2,
                cw[_A1], cw[_A2])
    _reduce(a11, a22, ilo, ihi, jlo, jhi, cw, _H1, _H2, False)
    for i in range(ilo, ihi):
        for j in range(jlo[i], jhi[i]):
            if cw[_TYP, i, j] == _SLIPT:
                cw[_H1, i, j] += cw[_LAM, i, j] * cw[_P1, i, j]
    return _dot(ilo, ihi, jlo, jhi, cw, _P1, _P2, _H1, _H2)


@numba.njit(cache=True)
def _precondition(Kinv, fft_pre, a11, a22, ilo, ihi, jlo, jhi, fw, f1, f2, cw):
    """z = M⁻¹ r (R → Z slots); returns r·z.

    ``fft_pre``: M⁻¹ = Σ Tᵀ C⁻¹ T Σ, C the kernel's circulant on the transform grid (its
    clipped inverse symbol ``Kinv``, kalker_fft.inverse_symbol), one FFT product; Σ scales the
    slip elements by √(tᵀDt/(tᵀDt + λ/|q|)) (D = diag(a11, a22)), the share of the influence
    in their diagonal, on both sides (symmetric). Else the diagonal of H."""
    if fft_pre:
        _expand(a11, a22, ilo, ihi, jlo, jhi, cw, _R1, _R2, True)
        fft_product(Kinv, cw[_T1], cw[_T2], ilo, ihi, jlo, jhi, ilo, ihi, jlo, jhi, fw, f1, f2,
                    cw[_A1], cw[_A2])
        _reduce(a11, a22, ilo, ihi, jlo, jhi, cw, _Z1, _Z2, True)
    else:
        for i in range(ilo, ihi):
            for j in range(jlo[i], jhi[i]):
                typ = cw[_TYP, i, j]
                if typ == _STICK:
                    cw[_Z1, i, j] = cw[_R1, i, j] / a11
                    cw[_Z2, i, j] = cw[_R2, i, j] / a22
                elif typ == _SLIPT:
                    e1 = cw[_N1, i, j]
                    e2 = cw[_N2, i, j]
                    d = a11 * e2 * e2 + a22 * e1 * e1 + cw[_LAM, i, j]
                    cw[_Z1, i, j] = cw[_R1, i, j] / d
                    cw[_Z2, i, j] = 0.0
                else:
                    cw[_Z1, i, j] = 0.0
                    cw[_Z2, i, j] = 0.0
    return _dot(ilo, ihi, jlo, jhi, cw, _R1, _R2, _Z1, _Z2)


@numba.njit(cache=True)
def _pcg(Kf, Kinv, fft_pre, a11, a22, ilo, ihi, jlo, jhi, fw, f1, f2, cw, rhs_max, atol,
         maxcg):
    """H x = rhs (the R slots on entry) by preconditioned CG from x = 0 into the X slots;
    returns the iterations (each one influence product, and one more for the FFT
    preconditioner)."""
    for i in range(ilo, ihi):
        for j in range(jlo[i], jhi[i]):
            cw[_X1, i, j] = 0.0
            cw[_X2, i, j] = 0.0
    rz = _precondition(Kinv, fft_pre, a11, a22, ilo, ihi, jlo, jhi, fw, f1, f2, cw)
    for i in range(ilo, ihi):
        for j in range(jlo[i], jhi[i]):
            cw[_P1, i, j] = cw[_Z1, i, j]
            cw[_P2, i, j] = cw[_Z2, i, j]
    stop = max(CG_RTOL * rhs_max, atol)
    k = 0
    while k < maxcg:
        k += 1
        pHp = _hprod(Kf, a11, a22, ilo, ihi, jlo, jhi, fw, f1, f2, cw)
        if not pHp > 0.0:
            break
        alpha = rz / pHp
        rmax = 0.0
        for i in range(ilo, ihi):
            for j in range(jlo[i], jhi[i]):
                cw[_X1, i, j] += alpha * cw[_P1, i, j]
                cw[_X2, i, j] += alpha * cw[_P2, i, j]
                cw[_R1, i, j] -= alpha * cw[_H1, i, j]
                cw[_R2, i, j] -= alpha * cw[_H2, i, j]
                rmax = max(rmax, abs(cw[_R1, i, j]), abs(cw[_R2, i, j]))
        if rmax <= stop:
            break
        rz_new = _precondition(Kinv, fft_pre, a11, a22, ilo, ihi, jlo, jhi, fw, f1, f2, cw)
        beta = rz_new / rz
        rz = rz_new
        for i in range(ilo, ihi):
            for j in range(jlo[i], jhi[i]):
                cw[_P1, i, j] = cw[_Z1, i, j] + beta * cw[_P1, i, j]
                cw[_P2, i, j] = cw[_Z2, i, j] + beta * cw[_P2, i, j]
    return k


@numba.njit(cache=True)
def _apply_step(ilo, ihi, jlo, jhi, g, q1, q2, cw, step):
    """q = the base traction (QB slots) moved by step·x: free elements by step·x, projected
    onto their disc; ε-active elements rotated by step·x/|q| (at most _MAX_TURN) and their
    radius moved by step × the radial gradient step, projected onto the bound."""
    for i in range(ilo, ihi):
        for j in range(jlo[i], jhi[i]):
            typ = cw[_TYP, i, j]
            gg = g[i, j]
            if typ == _STICK:
                t1 = cw[_QB1, i, j] + step * cw[_X1, i, j]
                t2 = cw[_QB2, i, j] + step * cw[_X2, i, j]
                tn = math.sqrt(t1 * t1 + t2 * t2)
                if tn > gg:
                    t1 *= gg / tn
                    t2 *= gg / tn
                q1[i, j] = t1
                q2[i, j] = t2
            elif typ == _SLIPT:
                rad = cw[_RAD, i, j]
                ang = step * cw[_X1, i, j] / rad
                ang = min(_MAX_TURN, max(-_MAX_TURN, ang))
                rad = min(gg, rad + step * cw[_GRAD, i, j])
                c = math.cos(ang)
                s = math.sin(ang)
                e1 = cw[_N1, i, j]
                e2 = cw[_N2, i, j]
                q1[i, j] = rad * (c * e1 - s * e2)
                q2[i, j] = rad * (c * e2 + s * e1)
            else:
                q1[i, j] = 0.0
                q2[i, j] = 0.0


@numba.njit(cache=True)
def newton_cg(Kf, Kinv, fft_pre, a11, a22, ilo, ihi, jlo, jhi, fw, f1, f2, w1, w2, h1, h2, g,
              q1, q2, u1, u2, qp1, qp2, s1, s2, status, cw, tol, tol_inc, floor, maxnewton,
              maxcg, predict, stats):
    """The transient step's traction by the active-set Newton–CG iteration (module docstring).

    On entry q (row layout, zero outside the contact) is the start, within the bounds; on exit
    q is the solution, u = A q on the contact, s and status those of the best responses at q
    (when converged).
    The stopping bound is the fast Gauss–Seidel path's: ref = min(tol·Q, max(tol_inc·Δ,
    floor·Q)), Q = max(max|q|, 1e-6 max g), Δ = max|q − q'| (q' = ``qp``, the previous
    step's traction). ``stats`` receives (Newton iterations, CG iterations, influence products,
    last max change of a best response). Returns True when converged within ``maxnewton``."""
    fft_product(Kf, q1, q2, ilo, ihi, jlo, jhi, ilo, ihi, jlo, jhi, fw, f1, f2, u1, u2)
    nprod = 1
    ncg = 0
    it = 0
    converged = False
    dmax = 0.0
    while True:
        # the best responses' slip and status are written at every check: when the loop
        # stops converged they are those at the final q (otherwise the caller falls back to
        # the sweeps, which write their own)
        dmax, qmax, inc, gmax = _check(a11, a22, ilo, ihi, jlo, jhi, w1, w2, h1, h2, u1, u2,
                                       q1, q2, g, qp1, qp2, s1, s2, status)
        qref = max(qmax, 1e-6 * gmax)
        ref = min(tol * qref, max(tol_inc * inc, floor * qref))
        if dmax <= ref:
            converged = True
            break
        if it >= maxnewton:
            break
        it += 1
        if predict:
            f_old = _objective(ilo, ihi, jlo, jhi, w1, w2, h1, h2, u1, u2, q1, q2)
            if _predict(a11, a22, ilo, ihi, jlo, jhi, w1, w2, h1, h2, u1, u2, q1, q2, g,
                        cw) > 0:
                fft_product(Kf, q1, q2, ilo, ihi, jlo, jhi, ilo, ihi, jlo, jhi, fw, f1, f2,
                            u1, u2)
                nprod += 1
                if _objective(ilo, ihi, jlo, jhi, w1, w2, h1, h2, u1, u2, q1, q2) > f_old:
                    for i in range(ilo, ihi):
                        for j in range(jlo[i], jhi[i]):
                            q1[i, j] = cw[_QB1, i, j]
                            q2[i, j] = cw[_QB2, i, j]
                            u1[i, j] = cw[_UB1, i, j]
                            u2[i, j] = cw[_UB2, i, j]
        rhs_max = _partition(a11, a22, ilo, ihi, jlo, jhi, w1, w2, h1, h2, u1, u2, q1, q2, g,
                             cw)
        k = _pcg(Kf, Kinv, fft_pre, a11, a22, ilo, ihi, jlo, jhi, fw, f1, f2, cw, rhs_max,
                 CG_ATOL * min(a11, a22) * ref, maxcg)
        ncg += k
        nprod += 2 * k if fft_pre else k
        f0 = _objective(ilo, ihi, jlo, jhi, w1, w2, h1, h2, u1, u2, q1, q2)
        for i in range(ilo, ihi):
            for j in range(jlo[i], jhi[i]):
                cw[_QB1, i, j] = q1[i, j]
                cw[_QB2, i, j] = q2[i, j]
                cw[_UB1, i, j] = u1[i, j]
                cw[_UB2, i, j] = u2[i, j]
        step = 1.0
        accepted = False
        for _ in range(_MAX_HALVINGS + 1):
            _apply_step(ilo, ihi, jlo, jhi, g, q1, q2, cw, step)
            fft_product(Kf, q1, q2, ilo, ihi, jlo, jhi, ilo, ihi, jlo, jhi, fw, f1, f2, u1,
                        u2)
            nprod += 1
            f = _objective(ilo, ihi, jlo, jhi, w1, w2, h1, h2, u1, u2, q1, q2)
            if f <= f0 + 1e-13 * abs(f0):
                accepted = True
                break
            step *= 0.5
        if not accepted:
            for i in range(ilo, ihi):
                for j in range(jlo[i], jhi[i]):
                    q1[i, j] = cw[_QB1, i, j]
                    q2[i, j] = cw[_QB2, i, j]
                    u1[i, j] = cw[_UB1, i, j]
                    u2[i, j] = cw[_UB2, i, j]
            break
    stats[0] = it
    stats[1] = ncg
    stats[2] = nprod
    stats[3] = dmax
    return converged
