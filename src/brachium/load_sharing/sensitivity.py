"""First-order sensitivity of the optimal forces to the bounds (and so to the EMG), through the
QP's optimality (KKT) conditions on its active set.

At a solution, unknowns at a bound (B) follow their bound; the free ones (F) satisfy
W_F x_F = A_Fᵀ λ and A_F x_F = b − A_B x_B, so for bound changes Δx_B

    Δx_F = −W_F⁻¹ A_Fᵀ (A_F W_F⁻¹ A_Fᵀ)⁻¹ A_B Δx_B.

Exact for changes that keep the active set. The EMG enters through the bounds
(1 ± ε) F^EMG of the EMG muscles: ±1σ of the normalised EMG moves F^EMG (the EMG-driven model is
re-run at e ± σ) and so the bounds that are active.
"""

from __future__ import annotations

import numpy as np

ACTIVE = 1e-9


def bound_sensitivity(A, x, lower, upper, d_lower, d_upper, weights=None) -> np.ndarray:
    """Δx (N, n) for bound changes ``d_lower``, ``d_upper`` (N, n) at solutions ``x`` (N, n) of
    min ½ Σ w x², A x = b, lower <= x <= upper (A: (N, C, n)); NaN where x is NaN."""
    N, C, n = A.shape
    w = np.ones((N, n)) if weights is None else np.broadcast_to(weights, (N, n))
    dx = np.full((N, n), np.nan)
    at_lower = np.abs(x - lower) <= ACTIVE * (1 + np.abs(lower))
    at_upper = np.abs(x - upper) <= ACTIVE * (1 + np.abs(upper))
    for k in np.flatnonzero(np.isfinite(x).all(axis=1)):
        step = np.where(at_lower[k], d_lower[k], np.where(at_upper[k], d_upper[k], 0.0))
        free = ~(at_lower[k] | at_upper[k])
        Af, wf = A[k][:, free], w[k, free]
        G = (Af / wf) @ Af.T
        multiplier = np.linalg.lstsq(G, A[k][:, ~free] @ step[~free], rcond=None)[0]
        step[free] = -(Af.T @ multiplier) / wf
        dx[k] = step
    return dx
