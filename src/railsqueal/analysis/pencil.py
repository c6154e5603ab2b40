"""Matrix-pencil fit of damped exponentials (Hua & Sarkar 1990, "Matrix pencil method for
estimating parameters of exponentially damped/undamped sinusoids in noise", IEEE Trans. ASSP
38(5)): x_k = Σ_i a_i z_i^k, z_i = e^{s_i Δt}, from the SVD of the Hankel matrix of the
samples. Used to read the growth rate and frequency of the onset of a time-domain run
(issue 13's cross-check of the stability analysis)."""

from __future__ import annotations

import numpy as np

__all__ = ["matrix_pencil"]


def matrix_pencil(x, dt: float, order: int, pencil: int | None = None):
    """(s (order,), amplitudes (order,)) of x_k ≈ Σ a_i e^{s_i k Δt}.

    ``pencil``: the pencil parameter L (default N/3, the noise-robust choice of Hua & Sarkar).
    """
    x = np.asarray(x, dtype=float)
    n = x.size
    L = pencil or n // 3
    if not (order < L < n - order):
        raise ValueError(f"matrix_pencil: order={order}, pencil={L} with {n} samples; expected "
                         "order < pencil < samples − order")
    Y = np.lib.stride_tricks.sliding_window_view(x, L + 1)  # (n − L, L + 1) Hankel
    _, sv, Vh = np.linalg.svd(Y, full_matrices=False)
    V = Vh[:order].conj().T  # (L + 1, order)
    V1, V2 = V[:-1], V[1:]
    z = np.linalg.eigvals(np.linalg.pinv(V1) @ V2)
    s = np.log(z.astype(complex)) / dt
    Z = z[None, :] ** np.arange(n)[:, None]
    amp, *_ = np.linalg.lstsq(Z, x.astype(complex), rcond=None)
    return s, amp
