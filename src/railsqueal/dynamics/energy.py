"""Energy balance of a time-domain run, from the loop's energy audit (datasets ``energy/*``).

The loop (:func:`railsqueal.dynamics.loop.run_chunk`, ``dynamics.energy_audit``) records at
every step the energies and the accumulated works; this module closes the ledgers
(docs/theory/dynamics.md, "Energy balance"). With y = x − x̄ the motion about the equilibrium,
v̄ = (v_{k+½} + v_{k−½})/2 and dF = F − F̄ the contact force increments:

* **structure**: E_{k+½} − E_{−½} = W_contact − D_modal − D_bedding − W_circulatory, with
  E_{k+½} = ½|v_{k+½}|² + ½ y_{k+1}ᵀ K_s y_k the scheme's discrete energy. An identity of the
  central-difference/trapezoidal scheme for the parts taken implicitly; the wheelset's
  cross-order terms (B, ΩE), taken explicitly with extrapolated velocities, leave O(Δt²).
* **hertz**: the normal part of the contact work is minus the change of Hertz's potential,
  evaluated as Ū_{k+½} = (U_k + U_{k+1})/2 (the work Σ F3_j (Δ_{j+1} − Δ_{j−1})/2 telescopes
  onto it); O(Δt²).
* **coupling**: the tangential part of the contact work equals the creep work
  V Δt dF·dξ less the convective work (the creepages see the material velocity, the modal
  equations the modal one), but for the creepage's extrapolated velocity: O(Δt²).
* **patch**: the rigid-slip work −V Δt (F·ξ + φ M_z) of the rolling into both patches equals
  the frictional dissipation −Σ q·s dA plus the change of the patches' elastic energy, but for
  the transport error of the non-steady discretisation (the previous displacement taken at the
  particles' shifted positions, a backward difference in time): a numerical dissipation of
  order V Δt, positive (like upwinding), **first order** in Δt.
* **total**: the rolling's input equals the change of every energy plus every dissipation and
  the circulatory and convective works; its residual is the sum of the above.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

__all__ = ["LEDGERS", "AT_REST_FRACTION", "energy_balance", "balance_summary"]

#: the ledgers :func:`energy_balance` closes (their residuals)
LEDGERS = ("structure", "hertz", "coupling", "patch", "total")


def energy_balance(energy: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Residuals of the ledgers over the steps k = 0 … N−2 (J), and their scales.

    ``energy``: the artifact's ``energy/*`` datasets without the prefix (each of length N,
    and the scalars ``structure_energy_start``, ``patch_energy_start``,
    ``hertz_energy_before_start``). Returns {ledger: residual} for :data:`LEDGERS` and
    ``contact_work_abs`` (Σ |per-step contact work|, the structure's scale), ``rolling_input``
    (the total's scale) and ``patch_transport`` (the patch residual: the non-steady
    discretisation's numerical dissipation). With modes taken quasi-statically
    (``quasi_static_modes`` > 0, dynamics.dynamic_f_max_hz) the Hertz, coupling and total
    ledgers are NaN: the residual compliance's energy is not recorded.
    """
    try:
        g = {k: np.asarray(energy[k], dtype=float) for k in (
            "structure_energy", "hertz_energy", "patch_energy", "contact_work",
            "normal_contact_work", "modal_damping", "bedding_damping", "circulatory_work",
            "convective_work", "creep_work", "rolling_input", "friction_dissipation",
            "rigid_slip_work")}
        e0 = float(energy["structure_energy_start"])
        up0 = float(energy["patch_energy_start"])
        uh_m1 = float(energy["hertz_energy_before_start"])
    except KeyError as exc:
        raise ValueError(f"energy audit: dataset energy/{exc.args[0]} missing (run with "
                         "dynamics.energy_audit: true)") from None
    n = g["structure_energy"].size
    if n < 2:
        raise ValueError(f"energy audit: {n} recorded steps; the balance needs at least 2")
    k = slice(0, n - 1)
    uh = g["hertz_energy"]
    uh_bar = 0.5 * (uh[:-1] + uh[1:])  # Ū_{k+½}
    uh_bar0 = 0.5 * (uh_m1 + uh[0])  # Ū_{−½}
    d_struct = g["structure_energy"][k] - e0
    d_hertz = uh_bar - uh_bar0
    d_patch = g["patch_energy"][k] - up0
    wc, wn = g["contact_work"][k], g["normal_contact_work"][k]
    out = {
        "structure": d_struct - (wc - g["modal_damping"][k] - g["bedding_damping"][k]
                                 - g["circulatory_work"][k]),
        "hertz": d_hertz + wn,
        "coupling": (wc - wn) - (g["creep_work"][k] - g["convective_work"][k]),
        "patch": g["rigid_slip_work"][k] - g["friction_dissipation"][k] - d_patch,
    }
    if float(energy.get("quasi_static_modes", 0)) > 0:
        # the residual flexibility's series compliance (dynamics.dynamic_f_max_hz) stores and
        # passes energy between the contacts and the dynamic structure that these ledgers do not
        # record: only the structure's and the patches' are closed
        for name in ("hertz", "coupling"):
            out[name] = np.full(n - 1, np.nan)
        out["total"] = np.full(n - 1, np.nan)
        out["contact_work_abs"] = np.cumsum(np.abs(np.diff(g["contact_work"], prepend=0.0)))[k]
        out["rolling_input"] = g["rolling_input"][k]
        out["patch_transport"] = out["patch"]
        return out
    out["total"] = g["rolling_input"][k] - (
        d_struct + d_hertz + d_patch + g["modal_damping"][k] + g["bedding_damping"][k]
        + g["friction_dissipation"][k] + g["circulatory_work"][k] + g["convective_work"][k])
    out["contact_work_abs"] = np.cumsum(np.abs(np.diff(g["contact_work"], prepend=0.0)))[k]
    out["rolling_input"] = g["rolling_input"][k]
    out["patch_transport"] = out["patch"]
    return out


#: below this fraction of the rolling input the structure's contact work is round-off (the
#: run stays at its equilibrium): the structural ledgers are then scaled by it instead
AT_REST_FRACTION = 1e-12


def balance_summary(energy: Mapping[str, np.ndarray]) -> dict[str, float]:
    """End-of-run figures of :func:`energy_balance`: each residual relative to its scale (the
    structure's, Hertz's and the coupling's to the accumulated |contact work|, or to
    AT_REST_FRACTION × the rolling input when that is larger — ``at_rest`` 1.0 —, the
    patch's and the total's to the rolling input)."""
    b = energy_balance(energy)
    cw = float(b["contact_work_abs"][-1])
    win = float(b["rolling_input"][-1])
    floor = AT_REST_FRACTION * abs(win) if np.isfinite(win) else 0.0
    scale = max(cw, floor)
    rel = {}
    for name in ("structure", "hertz", "coupling"):
        rel[name] = float(np.max(np.abs(b[name]))) / scale if scale > 0.0 else float("nan")
    for name in ("patch", "total"):
        rel[name] = float(b[name][-1]) / win if win != 0.0 else float("nan")
    rel["contact_work_abs_J"] = cw
    rel["rolling_input_J"] = win
    rel["at_rest"] = float(cw < floor)
    return rel
