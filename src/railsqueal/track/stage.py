"""The `rail-modes` stage: config -> datasets of rail_modes.h5, and its figures.

``compute(track_cfg, f_max_hz, materials)`` returns ``{name: (array, units, description)}``
for the lead's HDF5 writer (DESIGN.md §2); ``make_figures(datasets, out_dir)`` draws the
dispersion curves and the point receptances at the contact point. Config keys and defaults:
the ``track`` section of ``schemas/config.schema.json``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from railsqueal.config import section_defaults
from railsqueal.progress import note, task
from railsqueal.track import moving_frame as mf
from railsqueal.track import rail_modes as rm
from railsqueal.track import section as sec

__all__ = ["DEFAULTS", "compute", "make_figures", "contact_point"]

#: Defaults of the ``track`` config section, read from the one config schema.
DEFAULTS = section_defaults("track")


def contact_point(mesh, lateral_y: float, height: float | None = None) -> tuple[float, float]:
    """Rail-head surface point (Y, Z) at lateral position Y (nominal contact: Y = 0).

    Z = height - depth(Y) with the head profile of the geometry stage (height: the section's,
    172 mm). ``mesh`` is unused except for documentation of the frame (kept for the API).
    """
    from railsqueal.geometry.profiles import uic60_head

    h = sec.Outline60E1().height if height is None else float(height)
    return float(lateral_y), h - float(uic60_head(lateral_y))


def compute(track_cfg: dict, f_max_hz: float, materials: dict) -> dict:
    """Rail modal model of the paper's Section 3 (Eq. 21-24) for the given config.

    materials: {"youngs_modulus_pa", "poisson_ratio", "density_kg_m3"} (the steel).
    """
    cfg = {**DEFAULTS, **(track_cfg or {})}
    try:
        E = float(materials["youngs_modulus_pa"])
        nu = float(materials["poisson_ratio"])
        rho = float(materials["density_kg_m3"])
    except KeyError as exc:
        raise ValueError(f"materials: missing key {exc}; expected youngs_modulus_pa, "
                         "poisson_ratio, density_kg_m3") from exc
    mesh = sec.mesh_60e1(cfg["mesh_size_m"], head_size=cfg["mesh_head_size_m"])
    props = sec.mesh_properties(mesh)
    ks, cs = rm.bedding_surface_values(
        cfg["winkler_vertical_stiffness"], cfg["winkler_vertical_damping"],
        reading=cfg["winkler_reading"], support_spacing=cfg["support_spacing_m"],
        ratio_reading=cfg["tangential_ratio_reading"], foot_width=props["bedding_width"])
    note(f"railsqueal rail-modes: section mesh of {mesh.nodes.shape[0]} nodes, "
         f"{mesh.triangles.shape[0]} six-node triangles")
    with task(f"railsqueal rail-modes: eigen-solves up to {float(f_max_hz):g} Hz "
              f"(+{100 * cfg['frequency_margin']:g} %)", None, "wavenumbers") as bar:
        modes = rm.compute_rail_modes(mesh, youngs_modulus=E, poisson_ratio=nu, density=rho,
                                      length=cfg["rail_length_m"], f_max_hz=f_max_hz,
                                      stiffness_per_area=ks, damping_per_area=cs,
                                      margin=cfg["frequency_margin"],
                                      rail_loss_factor=cfg["rail_loss_factor"], progress=bar)
        bar.close(f"{modes.n_modes} modes in {modes.block_ptr.size - 1} wavenumber blocks "
                  f"(j <= {int(modes.j.max()) if modes.n_modes else 0}), max relative "
                  f"eigen-residual {modes.residual_max:.1e}")
    modal_coo = mf.modal_matrices(modes)
    yc, zc = contact_point(mesh, cfg["contact_lateral_position_m"])
    phi, dphi = mf.theta_at(modes, yc, zc, 0.0)
    # the receptance with all the rail's damping (bedding, and track.rail_loss_factor when
    # set), on log-spaced points plus every resonance and its half-power points (its peaks)
    poles = mf.receptance_poles(modes, yc, zc)
    f = mf.receptance_frequencies(poles[0], cfg["receptance_f_min_hz"],
                                  cfg["receptance_f_max_hz"], int(cfg["receptance_n_points"]))
    H = mf.pole_receptance(poles, 2 * np.pi * f)
    out = {
        "frequency_hz": (modes.frequency_hz, "Hz", "undamped natural frequency of each mode"),
        "wavenumber": (modes.k, "rad/m", "wavenumber k = 2 pi j / L of each mode"),
        "j": (modes.j, "1", "wavenumber index j of each mode"),
        "branch": (modes.branch, "1", "branch index within its wavenumber (ascending f)"),
        "kind": (modes.kind, "1", "0: uniform (j = 0), 1: cos-type c, 2: sin-type s"),
        "wave_type": (modes.wave_type, "1",
                      "0 extension, 1 lateral, 2 vertical, 3 torsion, 4 other (dominant "
                      "rigid-section participation)"),
        "block_ptr": (modes.block_ptr, "1", "start index of each |k| block in the mode list"),
        "theta_contact": (phi, "m/(kg^0.5 m^0.5)",
                          "mode shapes (X, Y, Z rail frame) at the contact point, X = 0"),
        "dtheta_dx_contact": (dphi, "1/(kg^0.5 m^0.5)",
                              "x-derivative of the mode shapes at the contact point"),
        "contact_point_yz": (np.array([yc, zc]), "m", "contact point (Y, Z) on the rail head"),
        "receptance_frequency_hz": (f, "Hz", "frequencies of the point receptance: "
                                    "receptance_n_points log-spaced, plus each resonance in "
                                    "the range and its half-power points"),
        "receptance_contact": (H, "m/N", "point receptance H[f, i, j] (X, Y, Z) at the contact"),
        "section_properties": (np.array([props["area"], props["I_yy"], props["I_zz"],
                                         props["z_c"]]), "m^2, m^4, m^4, m",
                               "meshed section area, I_yy, I_zz, neutral-axis height"),
        "mesh_nodes": (mesh.nodes, "m", "section mesh nodes (Y, Z)"),
        "mesh_triangles": (mesh.triangles, "1", "6-node triangles (gmsh order)"),
        "section_vectors": (modes.V, "1/kg^0.5",
                            "real-form section vectors per (j, branch), mass-normalised over L"),
        "branch_of_mode": (modes.branch_of_mode, "1", "column of section_vectors of each mode"),
        "rail_loss_factor": (np.array([modes.rail_loss_factor]), "1",
                             "rail loss factor eta (modal damping zeta = eta/2, included in "
                             "C_W and C_W_tilde)"),
    }
    units = {"C_W": "1/s", "M_tilde": "1/m", "C_W_tilde": "1/(m s)", "M_hat": "1/m^2"}
    desc = {"C_W": "theta^T C_W theta (Eq. 24) + diag(eta omega) (rail loss factor)",
            "M_tilde": "theta^T M~ theta, M~ = 2 int rho N^T dN/dx (Eq. 10-11, 24)",
            "C_W_tilde": "theta^T C~_W theta (Eq. 19, 24) + rail-damping part, skew",
            "M_hat": "theta^T M^ theta (Eq. 10, 24)"}
    for name, A in modal_coo.items():
        C = A.tocoo()
        out[f"{name}_row"] = (C.row.astype(np.int64), "1", f"row indices of {desc[name]}")
        out[f"{name}_col"] = (C.col.astype(np.int64), "1", f"column indices of {desc[name]}")
        out[f"{name}_val"] = (C.data, units[name], f"values of {desc[name]} (COO)")
    return out


def make_figures(datasets: dict, out_dir) -> list[Path]:
    """Dispersion curves and contact-point receptances as PNG files in out_dir."""
    from railsqueal._plot import pyplot_into
    from railsqueal.io import dataset_array

    plt, out_dir = pyplot_into(out_dir)

    def get(name):
        return dataset_array(datasets, name)

    f, k, wt = get("frequency_hz"), get("wavenumber"), get("wave_type")
    kind = get("kind")
    keep = kind != 2
    fig, ax = plt.subplots(figsize=(7, 5))
    for t, name in enumerate(rm.WAVE_TYPES):
        m = keep & (wt == t)
        ax.plot(k[m], f[m] / 1e3, ".", ms=3, label=name)
    ax.set_xlabel("wavenumber k (rad/m)")
    ax.set_ylabel("frequency (kHz)")
    ax.set_title("UIC60 on Winkler bedding: dispersion (cyclic rail modes)")
    ax.legend(title="wave type (low-k character)")
    p1 = out_dir / "rail_dispersion.png"
    fig.savefig(p1, dpi=120)
    plt.close(fig)
    fig = receptance_figure(datasets, plt)
    p2 = out_dir / "rail_receptance.png"
    fig.savefig(p2, dpi=120)
    plt.close(fig)
    return [p1, p2]


#: (index in H, name) of the receptance components drawn.
RECEPTANCE_COMPONENTS = ((2, "vertical"), (1, "lateral"))


def receptance_figure(datasets: dict, plt=None):
    """The point receptance at the contact point, magnitude and phase of the vertical and
    lateral direct receptances, with the rail's damping named in the title (the rail loss
    factor η of ``track.rail_loss_factor``, 0 = the paper's rail, damped by its bedding only)
    and the number of frequency points.  Returns the matplotlib figure (not closed)."""
    from railsqueal.io import dataset_array

    if plt is None:
        from railsqueal._plot import pyplot_into

        plt, _ = pyplot_into(".")

    def get(name):
        return dataset_array(datasets, name)

    src = datasets.datasets if hasattr(datasets, "datasets") else datasets
    eta = float(np.ravel(get("rail_loss_factor"))[0]) if "rail_loss_factor" in src else 0.0
    fr, H = get("receptance_frequency_hz"), get("receptance_contact")
    fig, (ax_m, ax_p) = plt.subplots(2, 1, sharex=True, figsize=(7, 6.5), layout="constrained")
    for i, name in RECEPTANCE_COMPONENTS:
        ax_m.loglog(fr, np.abs(H[:, i, i]), lw=0.9, label=name)
        ax_p.semilogx(fr, np.angle(H[:, i, i], deg=True), lw=0.9, label=name)
    ax_m.set_ylabel("|receptance| [m/N]")
    ax_p.set_ylabel("phase [deg]")
    ax_p.set_ylim(-185.0, 5.0)
    ax_p.set_yticks([-180, -135, -90, -45, 0])
    ax_p.set_xlabel("frequency f [Hz]")
    for ax in (ax_m, ax_p):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    damping = ("rail loss factor η = 0 (the paper's: bedding damping only)" if eta == 0.0
               else f"rail loss factor η = {eta:g} (track.rail_loss_factor) and the bedding")
    fig.suptitle(f"Point receptance of the rail at the contact point (X = 0)\n{damping}\n"
                 f"{fr.size} frequency points (log-spaced + each resonance)", fontsize=9)
    return fig


def modes_from_datasets(datasets: dict) -> rm.RailModes:
    """Rebuild the modal basis (for ``moving_frame.theta_at``) from the stage's datasets
    (values as (array, units, description) tuples or plain arrays, e.g. read from HDF5).
    The section matrices are not stored: ``mats`` is None (theta_at does not need them)."""
    from railsqueal.fem.waveguide import SectionMesh
    from railsqueal.io import dataset_array

    def get(name):
        return dataset_array(datasets, name)

    f = get("frequency_hz")
    L = 2 * np.pi * get("j")[-1] / get("wavenumber")[-1] if get("j")[-1] else np.nan
    mesh = SectionMesh(get("mesh_nodes"), get("mesh_triangles"), np.zeros((0, 3), np.int64))
    eta = float(get("rail_loss_factor")[0]) if "rail_loss_factor" in datasets else 0.0
    return rm.RailModes(length=float(L), j=get("j"), k=get("wavenumber"), branch=get("branch"),
                        kind=get("kind"), omega=2 * np.pi * f, wave_type=get("wave_type"),
                        block_ptr=get("block_ptr"), V=get("section_vectors"),
                        branch_of_mode=get("branch_of_mode"), mesh=mesh, mats=None,
                        rail_loss_factor=eta)
