"""FFT evaluation of the Toeplitz influence products (alternative to the dense restricted one).

u_I = Σ_J K(I − J) q_J is a 2D linear convolution of the compact kernel K (2n1−1 × 2n2−1) with
q (n1 × n2); with both zero-padded to (2n1, 2n2) the circular convolution equals the linear one
on the entries u_I = conv[i + n1 − 1, j + n2 − 1] (no wrap-around since 2n1 ≥ (2n1−1)+n1−1−(n1−1)).
Used by ``benchmarks/bench_contact.py`` to decide between FFT and the dense product restricted
to the elements in contact (kalker._matvec). ``scipy.fft`` outside numba; inside numba only
with the optional ``rocket-fft`` package (``fft_matvec_numba`` is ``None`` without it).
"""

from __future__ import annotations

import numpy as np
import scipy.fft


def kernel_fft(K: np.ndarray) -> np.ndarray:
    """rfft2 of the compact tangential kernel (3, 2n1−1, 2n2−1), padded to (2n1, 2n2)."""
    _, m1, m2 = K.shape
    n1, n2 = (m1 + 1) // 2, (m2 + 1) // 2
    pad = np.zeros((3, 2 * n1, 2 * n2))
    pad[:, :m1, :m2] = K
    return scipy.fft.rfft2(pad, axes=(1, 2))


def fft_matvec(Kf: np.ndarray, q1: np.ndarray, q2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(u1, u2) = K q on the whole grid with scipy.fft."""
    n1, n2 = q1.shape
    shape = (2 * n1, 2 * n2)
    f1 = scipy.fft.rfft2(q1, s=shape)
    f2 = scipy.fft.rfft2(q2, s=shape)
    u1 = scipy.fft.irfft2(Kf[0] * f1 + Kf[1] * f2, s=shape)
    u2 = scipy.fft.irfft2(Kf[1] * f1 + Kf[2] * f2, s=shape)
    return u1[n1 - 1:2 * n1 - 1, n2 - 1:2 * n2 - 1], u2[n1 - 1:2 * n1 - 1, n2 - 1:2 * n2 - 1]


try:  # pragma: no cover - optional dependency
    import numba
    import rocket_fft  # noqa: F401  (registers numpy.fft for numba)

    @numba.njit(cache=False)
    def fft_matvec_numba(Kf, q1, q2, work, out1, out2):
        """In-numba version (rocket-fft); ``work`` is a (2n1, 2n2) float buffer."""
        n1, n2 = q1.shape
        work[:, :] = 0.0
        work[:n1, :n2] = q1
        f1 = np.fft.rfft2(work)
        work[:n1, :n2] = q2
        f2 = np.fft.rfft2(work)
        u1 = np.fft.irfft2(Kf[0] * f1 + Kf[1] * f2, s=work.shape)
        u2 = np.fft.irfft2(Kf[1] * f1 + Kf[2] * f2, s=work.shape)
        out1[:, :] = u1[n1 - 1:2 * n1 - 1, n2 - 1:2 * n2 - 1]
        out2[:, :] = u2[n1 - 1:2 * n1 - 1, n2 - 1:2 * n2 - 1]

    from rocket_fft import lowlevel as _ll

    _AXES = np.array([0, 1], dtype=np.int64)

    @numba.njit(cache=False)
    def fft_matvec_numba_noalloc(Kf, q1, q2, work, f1, f2, out1, out2):
        """Allocation-free variant (rocket-fft's low-level r2c/c2r into caller arrays, one
        thread): ``work`` (2n1, 2n2) float, ``f1``/``f2`` (2n1, n2 + 1) complex buffers.

        No numba (NRT) allocation; the FFT library may still use its own scratch memory.
        Measured slower than the transposed direct product of kalker.py on the paper grid
        (benchmarks/bench_nonsteady.py --products)."""
        n1, n2 = q1.shape
        m = work.shape[0] * work.shape[1]
        work[:, :] = 0.0
        work[:n1, :n2] = q1
        _ll.r2c(work, f1, _AXES, True, 1.0, 1)
        work[:n1, :n2] = q2
        _ll.r2c(work, f2, _AXES, True, 1.0, 1)
        for a in range(f1.shape[0]):
            for b in range(f1.shape[1]):
                x1 = f1[a, b]
                x2 = f2[a, b]
                f1[a, b] = Kf[0, a, b] * x1 + Kf[1, a, b] * x2
                f2[a, b] = Kf[1, a, b] * x1 + Kf[2, a, b] * x2
        _ll.c2r(f1, work, _AXES, False, 1.0 / m, 1)
        out1[:, :] = work[n1 - 1:2 * n1 - 1, n2 - 1:2 * n2 - 1]
        _ll.c2r(f2, work, _AXES, False, 1.0 / m, 1)
        out2[:, :] = work[n1 - 1:2 * n1 - 1, n2 - 1:2 * n2 - 1]

except ImportError:  # pragma: no cover
    fft_matvec_numba = None
    fft_matvec_numba_noalloc = None
