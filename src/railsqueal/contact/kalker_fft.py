"""FFT evaluation of the Toeplitz influence products of the tangential solvers (issue 15).

u_I = Σ_J K(I − J) q_J is a 2D linear convolution of the compact kernel K (2n1−1 × 2n2−1,
offset n − 1) with q (n1 × n2). With both zero-padded to L1 × L2, L ≥ 2n − 1, the circular
convolution equals the linear one on the entries u_I = conv[i + n1 − 1, j + n2 − 1]: the
linear convolution spans indices 0 … 3n − 3, and for an entry k ∈ [n − 1, 2n − 2] the aliases
k ± L fall outside it (k + L ≥ 3n − 2, k − L ≤ −1). L is the smallest 2-3-5-smooth length
(``scipy.fft.next_fast_len``): 53 × 10 elements transform on 108 × 20 points, not on the prime
factor 53 of 2n.

Two implementations:

* ``kernel_fft`` / ``fft_matvec`` — scipy.fft outside numba, an independent check of the
  products in the tests (tests/contact/test_kalker_fast.py, test_kalker_fft.py);
* ``kernel_fft_into`` / ``fft_tproduct`` / ``fft_product`` — inside numba with rocket-fft's
  low-level DUCC0 transforms into preallocated arrays (no numba allocation; DUCC0 may use
  scratch memory of its own; one thread), used by the solvers' fast paths when the size rule of
  :mod:`railsqueal.contact.kalker` takes them.
"""

from __future__ import annotations

import numba
import numpy as np
import scipy.fft
from rocket_fft import lowlevel as _fft

_AXES = np.array([0, 1], dtype=np.int64)


def kernel_fft(K: np.ndarray) -> np.ndarray:
    """rfft2 of the compact tangential kernel (3, 2n1−1, 2n2−1), padded to (2n1, 2n2)."""
    _, m1, m2 = K.shape
    n1, n2 = (m1 + 1) // 2, (m2 + 1) // 2
    pad = np.zeros((3, 2 * n1, 2 * n2))
    pad[:, :m1, :m2] = K
    return scipy.fft.rfft2(pad, axes=(1, 2))


def fft_matvec(Kf: np.ndarray, q1: np.ndarray, q2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(u1, u2) = K q on the whole grid with scipy.fft (Kf from :func:`kernel_fft`)."""
    n1, n2 = q1.shape
    shape = (2 * n1, 2 * n2)
    f1 = scipy.fft.rfft2(q1, s=shape)
    f2 = scipy.fft.rfft2(q2, s=shape)
    u1 = scipy.fft.irfft2(Kf[0] * f1 + Kf[1] * f2, s=shape)
    u2 = scipy.fft.irfft2(Kf[1] * f1 + Kf[2] * f2, s=shape)
    return u1[n1 - 1:2 * n1 - 1, n2 - 1:2 * n2 - 1], u2[n1 - 1:2 * n1 - 1, n2 - 1:2 * n2 - 1]


def fft_shape(n1: int, n2: int) -> tuple[int, int]:
    """Transform size (L1, L2) of the numba FFT products on an n1 × n2 grid: the smallest fast
    lengths ≥ 2n − 1."""
    return (scipy.fft.next_fast_len(2 * n1 - 1, real=True),
            scipy.fft.next_fast_len(2 * n2 - 1, real=True))


#: eigenvalues of the kernel's symbol below this fraction of the largest are raised to it in
#: the inverse (the symbol of the zero-padded compact kernel dips to ≈ −1e-15 of its maximum at
#: a few frequencies; the clipped inverse is symmetric positive definite)
INVERSE_CLIP = 1e-3


def inverse_symbol(K: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """The transform (as ``kernel_fft_into`` lays it out, for :func:`fft_product`) of the inverse
    of the circulant operator whose kernel is K zero-padded to ``shape``: per frequency the
    inverse of the real symmetric 2 × 2 symbol, its eigenvalues clipped below INVERSE_CLIP of
    the largest. ``fft_product`` with it applies C⁻¹ on the periodic L1 × L2 grid to the
    sources: the preconditioner of the Newton–CG solver (:mod:`railsqueal.contact.kalker_cg`),
    after Vollebregt's FFT-based preconditioner of the normal problem (2014, J. Comput. Phys.
    257, 333–351), here for the tangential 2 × 2 kernel."""
    _, m1, m2 = K.shape
    n1, n2 = (m1 + 1) // 2, (m2 + 1) // 2
    L1, L2 = shape
    pad = np.zeros((3, L1, L2))
    pad[:, :m1, :m2] = K
    # centred at offset 0: the symbol of an even (K11, K22) / odd-odd (K12) kernel is real
    centred = np.roll(pad, (-(n1 - 1), -(n2 - 1)), axis=(1, 2))
    S = scipy.fft.rfft2(centred, axes=(1, 2)).real
    s11, s12, s22 = S
    half = 0.5 * (s11 - s22)
    rad = np.hypot(half, s12)
    lmax = 0.5 * (s11 + s22) + rad
    lmin = 0.5 * (s11 + s22) - rad
    floor = INVERSE_CLIP * lmax.max()
    lmax = np.maximum(lmax, floor)
    lmin = np.maximum(lmin, floor)
    theta = 0.5 * np.arctan2(s12, half)  # eigenvector (cos θ, sin θ) of lmax
    c, s = np.cos(theta), np.sin(theta)
    inv = np.stack([c * c / lmax + s * s / lmin, c * s * (1 / lmax - 1 / lmin),
                    s * s / lmax + c * c / lmin])
    # the layout of kernel_fft_into: the kernel's origin at index n − 1, read back there
    k1 = np.arange(L1)[:, None]
    k2 = np.arange(L2 // 2 + 1)[None, :]
    phase = np.exp(-2j * np.pi * (k1 * (n1 - 1) / L1 + k2 * (n2 - 1) / L2))
    return inv * phase


@numba.njit(cache=True)
def kernel_fft_into(K, fw, Kf):
    """Kf[c] = rfft2 of K[c] (3, 2n1 − 1, 2n2 − 1) zero-padded to fw's shape (L1, L2)."""
    m1 = K.shape[1]
    m2 = K.shape[2]
    for c in range(3):
        fw[:, :] = 0.0
        fw[:m1, :m2] = K[c]
        _fft.r2c(fw, Kf[c], _AXES, True, 1.0, 1)


@numba.njit(cache=True)
def _forward(Kf, q1, q2, silo, sihi, sjlo, sjhi, fw, f1, f2):
    """f = K̂ · FFT(q on the sources [silo, sihi) × [sjlo, sjhi)), both components."""
    fw[:, :] = 0.0
    for i in range(silo, sihi):
        for j in range(sjlo[i], sjhi[i]):
            fw[i, j] = q1[i, j]
    _fft.r2c(fw, f1, _AXES, True, 1.0, 1)
    for i in range(silo, sihi):
        for j in range(sjlo[i], sjhi[i]):
            fw[i, j] = q2[i, j]
    _fft.r2c(fw, f2, _AXES, True, 1.0, 1)
    for a in range(f1.shape[0]):
        for b in range(f1.shape[1]):
            x1 = f1[a, b]
            x2 = f2[a, b]
            f1[a, b] = Kf[0, a, b] * x1 + Kf[1, a, b] * x2
            f2[a, b] = Kf[1, a, b] * x1 + Kf[2, a, b] * x2


@numba.njit(cache=True)
def fft_tproduct(Kf, q1, q2, silo, sihi, sjlo, sjhi, jmin, jmax, cilo, cihi, fw, f1, f2, tu1,
                 tu2):
    """tu = K q on the observation columns [jmin, jmax) × rows [cilo, cihi) in the transposed
    layout tu[j, i] (as ``kalker._tproduct``), q (row layout) on the sources."""
    n1 = q1.shape[0]
    n2 = q1.shape[1]
    _forward(Kf, q1, q2, silo, sihi, sjlo, sjhi, fw, f1, f2)
    scale = 1.0 / (fw.shape[0] * fw.shape[1])
    _fft.c2r(f1, fw, _AXES, False, scale, 1)
    for j in range(jmin, jmax):
        for i in range(cilo[j], cihi[j]):
            tu1[j, i] = fw[i + n1 - 1, j + n2 - 1]
    _fft.c2r(f2, fw, _AXES, False, scale, 1)
    for j in range(jmin, jmax):
        for i in range(cilo[j], cihi[j]):
            tu2[j, i] = fw[i + n1 - 1, j + n2 - 1]


@numba.njit(cache=True)
def fft_product(Kf, q1, q2, silo, sihi, sjlo, sjhi, oilo, oihi, ojlo, ojhi, fw, f1, f2, out1,
                out2):
    """out = K q on the observation rows [oilo, oihi) × [ojlo, ojhi) in the row layout (as
    ``kalker._matvec``), q on the sources."""
    n1 = q1.shape[0]
    n2 = q1.shape[1]
    _forward(Kf, q1, q2, silo, sihi, sjlo, sjhi, fw, f1, f2)
    scale = 1.0 / (fw.shape[0] * fw.shape[1])
    _fft.c2r(f1, fw, _AXES, False, scale, 1)
    for i in range(oilo, oihi):
        for j in range(ojlo[i], ojhi[i]):
            out1[i, j] = fw[i + n1 - 1, j + n2 - 1]
    _fft.c2r(f2, fw, _AXES, False, scale, 1)
    for i in range(oilo, oihi):
        for j in range(ojlo[i], ojhi[i]):
            out2[i, j] = fw[i + n1 - 1, j + n2 - 1]
