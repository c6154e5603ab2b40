"""Compiled kernels of the eigenvalue search: the structure's pole–residue sums and the
2 × 2 blocks at one complex frequency.

One evaluation of det(I − H G) at the paper's size sums over ~15 000 poles; in numpy that is
a dozen temporaries per evaluation, here one pass over the data with nothing allocated (the
outputs are the caller's). The contact's series: ``contact.kalker_linear.impulse_series``.
"""

from __future__ import annotations

import numba


@numba.njit(cache=True, fastmath=True)
def pole_sums(s, pole_re, pole_im, res_re, res_im, target, acc, g, dg):
    """g[target[c]] += Σ_j P_jc/(s − λ_j), dg[target[c]] −= Σ_j P_jc/(s − λ_j)²; returns
    Σ_j 1/(s − λ_j).

    ``res_re``/``res_im`` (n, K): the residue entries P_jc = (u_j r_jᵀ)_c of the K channel
    pairs the poles reach (the two rails share one pole set: K = 2 × 3 × 3, one division per
    pole for both), real and imaginary parts apart so the inner loop vectorises; ``target``
    (K,) the flat index of each in ``g``, ``dg`` (m_out·m_in,) complex, accumulated in place;
    ``acc`` (4, K) float work array.
    """
    n = pole_re.shape[0]
    K = res_re.shape[1]
    for c in range(K):
        acc[0, c] = 0.0
        acc[1, c] = 0.0
        acc[2, c] = 0.0
        acc[3, c] = 0.0
    sr = s.real
    si = s.imag
    tr = 0.0
    ti = 0.0
    for j in range(n):
        dr = sr - pole_re[j]
        di = si - pole_im[j]
        w = 1.0 / (dr * dr + di * di)
        rr = dr * w
        ri = -di * w
        qr = rr * rr - ri * ri  # 1/(s − λ)²
        qi = 2.0 * rr * ri
        tr += rr
        ti += ri
        for c in range(K):
            a = res_re[j, c]
            b = res_im[j, c]
            acc[0, c] += a * rr - b * ri
            acc[1, c] += a * ri + b * rr
            acc[2, c] += a * qr - b * qi
            acc[3, c] += a * qi + b * qr
    for c in range(K):
        t = target[c]
        g[t] += complex(acc[0, c], acc[1, c])
        dg[t] -= complex(acc[2, c], acc[3, c])
    return complex(tr, ti)


@numba.njit(cache=True)
def pair_sums(s, T, C, R, g, dg):
    """The 2 × 2 blocks: g += C_b (sI − T_b)⁻¹ R_b, dg −= C_b (sI − T_b)⁻² R_b; returns
    Σ_b tr (sI − T_b)⁻¹ (the blocks' share of Σ 1/(s − λ)). ``T`` (nb, 2, 2),
    ``C`` (nb, m_out, 2), ``R`` (nb, 2, m_in)."""
    nb = T.shape[0]
    m_out = C.shape[1]
    m_in = R.shape[2]
    trace = 0j
    for b in range(nb):
        z00 = s - T[b, 0, 0]
        z01 = -T[b, 0, 1]
        z10 = -T[b, 1, 0]
        z11 = s - T[b, 1, 1]
        det = z00 * z11 - z01 * z10
        # Z⁻¹ and Z⁻² = Z⁻¹ Z⁻¹
        i00 = z11 / det
        i01 = -z01 / det
        i10 = -z10 / det
        i11 = z00 / det
        j00 = i00 * i00 + i01 * i10
        j01 = i00 * i01 + i01 * i11
        j10 = i10 * i00 + i11 * i10
        j11 = i10 * i01 + i11 * i11
        trace += i00 + i11
        for o in range(m_out):
            c0 = C[b, o, 0]
            c1 = C[b, o, 1]
            a0 = c0 * i00 + c1 * i10
            a1 = c0 * i01 + c1 * i11
            d0 = c0 * j00 + c1 * j10
            d1 = c0 * j01 + c1 * j11
            for i in range(m_in):
                g[o, i] += a0 * R[b, 0, i] + a1 * R[b, 1, i]
                dg[o, i] -= d0 * R[b, 0, i] + d1 * R[b, 1, i]
    return trace
