"""Contact-point kinematics of the coupled model: mode shapes at the contacts, frames, creepages.

Shared by the time loop (:mod:`railsqueal.dynamics.loop`), the equilibrium
(:mod:`railsqueal.dynamics.equilibrium`) and the tests. Pure functions over arrays.

Frames (DESIGN.md §4, docs/conventions.md): trajectory frame X_T forward, Y_T towards the curve
centre, Z_T up; inner wheel/rail on +Y_T. Contact frame x1 (rolling), x2 (lateral), x3 (normal
into the wheel).

Wheel shapes at (s, θ_c). The wheelset artifact stores Φ and Φ,θ on the treads at θ = 0 only
(``tread_phi``, ``tread_phi_theta`` [wheel −Y/+Y, s, X/Y/Z, mode]). A harmonic mode of order n is
U(r, y)·(cos nθ, sin nθ, cos nθ) (kind 0) or U(r, y)·(sin nθ, −cos nθ, sin nθ) (kind 1, the same
U rotated by π/2n), so at θ = 0 the cos partner shows (U_r, U_y) as Cartesian (0, U_y, −U_r)
and the sin partner shows U_θ as (U_θ, 0, 0). The meridian amplitudes of each mode at the tread
are recovered from the pair and evaluated at any θ with the harmonic functions of
:mod:`railsqueal.wheelset.rotation` (the same code as :func:`railsqueal.wheelset.modes.
mode_shapes_at`, tested against it). The convective velocity of the wheel material at the
fixed contact point is Ω(Φ,θ − JΦ)q (:func:`spatial_convection`): the −JΦ term makes the rigid
spin mode's convective column vanish identically (its stored Φ,θ is radial) and gives the
rigid yaw its full kinematic effect.

Rail shapes. One modal basis serves both rails; each rail has a right-handed rail frame (X_T,
Y_r, Z_r) with Z_r tilted by δ = atan(1:40) towards the track centre. With sgn = +1 for the
inner and −1 for the outer rail: Y_r = (0, cos δ, sgn sin δ)·… see :func:`rail_frame`; the
contact at profile coordinate η (towards that rail's field side) sits at section coordinate
y_s = sgn·η, z_s = H_rail − ζ(η) (ζ the UIC60 head depth). This is the mirror of DESIGN.md §4
written as a change of section coordinate (the 60E1 section is symmetric).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.interpolate import CubicSpline

from railsqueal.wheelset.rotation import cartesian_from_meridian

__all__ = [
    "SIDES", "SIDE_SIGN", "TREAD_INDEX", "meridian_amplitudes", "wheel_shapes_at",
    "spatial_convection", "check_tread_range", "contact_frame", "rail_frame",
    "rail_section_point",
]

SIDES = ("inner", "outer")
#: +1 for the inner (+Y_T) side, −1 for the outer
SIDE_SIGN = {"inner": 1.0, "outer": -1.0}
#: index of each side in the wheelset artifact's tread arrays ([−Y, +Y])
TREAD_INDEX = {"inner": 1, "outer": 0}


def meridian_amplitudes(phi0: np.ndarray, order_n, kind, partner) -> np.ndarray:
    """(p, 3, m) amplitudes (U_r, U_θ, U_y) from Cartesian shapes at θ = 0 (p, 3, m).

    Cos partner (kind 0) at θ = 0: (0, U_y, −U_r); sin partner (kind 1): (U_θ, 0, 0). Each mode
    takes the components it does not show from its partner (n = 0 modes are their own partner:
    the kind-0 family has U_θ = 0, the torsional kind-1 family U_r = U_y = 0).
    """
    phi0 = np.asarray(phi0, dtype=float)
    kind = np.asarray(kind)
    partner = np.asarray(partner)
    cos_src = np.where(kind == 0, np.arange(kind.size), partner)
    sin_src = np.where(kind == 1, np.arange(kind.size), partner)
    U = np.zeros_like(phi0)
    U[:, 0, :] = -phi0[:, 2, cos_src]
    U[:, 2, :] = phi0[:, 1, cos_src]
    U[:, 1, :] = phi0[:, 0, sin_src]
    n0 = np.asarray(order_n) == 0
    U[:, 1, n0 & (kind == 0)] = 0.0
    U[:, 0, n0 & (kind == 1)] = 0.0
    U[:, 2, n0 & (kind == 1)] = 0.0
    return U


def check_tread_range(tread_s, s: float, side: str = "") -> None:
    """ValueError unless the wheel contact s lies inside the artifact's tread samples."""
    if not (tread_s[0] <= s <= tread_s[-1]):
        raise ValueError(f"{side} wheel contact s = {s * 1e3:.2f} mm: outside the tread data "
                         f"[{tread_s[0] * 1e3:.1f}, {tread_s[-1] * 1e3:.1f}] mm of the wheelset "
                         "modes artifact")


def wheel_shapes_at(tread_s, tread_phi_side, order_n, kind, partner, s, theta):
    """Φ and Φ,θ (3, m) of every wheelset mode at the tread point (s, θ) of one wheel.

    ``tread_phi_side``: the artifact's ``tread_phi[TREAD_INDEX[side]]`` (n_s, 3, m), θ = 0.
    Cubic interpolation in s (the samples are 1 mm apart), then rotation to θ with the
    cos/sin partners. Φ,θ is the derivative of the Cartesian components along the
    circumference (the wheelset stage's definition); the convective velocity at a fixed
    spatial point is :func:`spatial_convection` of it.
    """
    tread_s = np.asarray(tread_s, dtype=float)
    check_tread_range(tread_s, s)
    phi0 = CubicSpline(tread_s, np.asarray(tread_phi_side, dtype=float), axis=0)(s)[None]
    U = meridian_amplitudes(phi0, order_n, kind, partner)
    phi, dphi = cartesian_from_meridian(U, np.asarray(order_n), np.asarray(kind),
                                        np.array([float(theta)]))
    return phi[0], dphi[0]


def spatial_convection(phi: np.ndarray, dphi: np.ndarray) -> np.ndarray:
    """(3, m) convective velocity per unit Ω of the wheel material at a FIXED spatial point.

    The particle at the spatial point X has the reference position x = X − u, so its velocity
    is ΩJ(X − u) + u̇ + Ω u,θ (J = skew(e_Y), u,θ the circumferential derivative of the
    Cartesian components, as in Eq. 2): relative to the rigid rolling velocity ΩJX (which the
    quasi-static creepages contain) the increment is Φq̇ + Ω(Φ,θ − JΦ)q. The −JΦ term is the
    spin acting on the displaced material: for a rigid yaw ψ it is the vertical velocity
    −Ωψy at the contact (the axle's rotation vector tilts), and it cancels the radial Φ,θ of the
    rigid spin mode exactly (a rigid rotation about the axle does not change the material
    velocity at a fixed point). Tested against the curving stage's rigid kinematics.
    """
    ey = np.array([0.0, 1.0, 0.0])
    return np.asarray(dphi) - np.cross(ey, np.asarray(phi), axisc=0, axisb=0, axis=0)


def contact_frame(normal) -> np.ndarray:
    """(3, 3) rows x1, x2, x3: x3 the unit normal into the wheel, x1 = X_T projected on the
    tangent plane, x2 = x3 × x1 (the curving stage's definition)."""
    x3 = np.asarray(normal, dtype=float)
    x3 = x3 / np.linalg.norm(x3)
    ex = np.array([1.0, 0.0, 0.0])
    x1 = ex - np.dot(ex, x3) * x3
    x1 /= np.linalg.norm(x1)
    x2 = np.cross(x3, x1)
    return np.stack([x1, x2, x3])


def rail_frame(side: str, inclination: float) -> np.ndarray:
    """(3, 3) columns X_r, Y_r, Z_r of the right-handed rail frame in trajectory components.

    Z_r is tilted by δ = atan(inclination) towards the track centre (−Y_T for the inner rail,
    +Y_T for the outer); Y_r = Z_r × X_r points to +Y_T on both rails.
    """
    sgn = SIDE_SIGN[side]
    d = math.atan(inclination)
    c, s = math.cos(d), math.sin(d)
    X = np.array([1.0, 0.0, 0.0])
    Z = np.array([0.0, -sgn * s, c])
    Y = np.cross(Z, X)
    return np.column_stack([X, Y, Z])


def rail_section_point(side: str, eta: float, rail_height: float) -> tuple[float, float]:
    """Section coordinates (y_s, z_s) of the rail contact at profile coordinate η (m, towards
    the field side), for the rail modal basis: y_s = sgn·η (the mirror), z_s = height − ζ(η)."""
    from railsqueal.geometry.profiles import uic60_head

    return SIDE_SIGN[side] * float(eta), float(rail_height) - float(uic60_head(float(eta)))

