# railsqueal — the paper's configuration (Giner-Navarro et al. 2018, Section 5.1 and Table 1).
# SI units unless the key names its unit. Write floats with a dot (5.0e-6): YAML 1.1 reads
# 5e-6 as a string, and the schema refuses strings where numbers are expected.
# Every key and its default: src/railsqueal/schemas/config.schema.json.

results_dir: results           # every result, log and benchmark of this configuration

materials:
  steel:                       # wheelset and rails (paper: same steel for both)
    youngs_modulus_pa: 2.1e+11
    poisson_ratio: 0.3
    density_kg_m3: 7800.0

geometry:                      # DESIGN.md §4, REFERENCE-DATA (S1002 on UIC60 1:40)
  wheel_profile: S1002
  rail_profile: UIC60
  nominal_rolling_radius_m: 0.46
  gauge_m: 1.435
  gauge_measurement_depth_m: 0.014
  flange_back_distance_m: 1.36
  rail_inclination: 0.025      # 1:40
  lateral_shift_min_m: -0.012
  lateral_shift_max_m: 0.012
  lateral_shift_step_m: 1.0e-4
  yaw_angles_mrad: [0.0, 10.0, 20.0]   # Manchester benchmark A-2 reaches 24 mrad at 10 mm
  profile_spacing_m: 1.0e-4
  two_point_gap_tolerance_m: 5.0e-5
  two_point_min_separation_m: 5.0e-3
  conicity_amplitudes_m: [0.001, 0.002, 0.003, 0.004, 0.005, 0.006]
  conicity_contact_half_distance_m: 0.75

wheelset:                      # monobloc 920 mm wheelset; sources of each dimension: docs/theory/wheelset.md
  rim_outer_s_m: 0.065
  rim_chamfer_m: 0.005
  rim_inner_radius_m: 0.39
  web_thickness_rim_m: 0.026
  web_thickness_hub_m: 0.036
  web_s_rim_m: -0.005
  web_s_hub_m: -0.03
  hub_outer_radius_m: 0.125
  hub_length_m: 0.175
  hub_s_centre_m: -0.0125
  wheel_seat_radius_m: 0.0975
  axle_body_radius_m: 0.0825
  dust_guard_radius_m: 0.0825
  journal_radius_m: 0.065
  journal_centre_m: 1.0
  journal_length_m: 0.19
  disc_count: 2
  disc_centres_m: [-0.345, 0.345]
  disc_outer_radius_m: 0.32
  disc_ring_inner_radius_m: 0.2
  disc_ring_thickness_m: 0.11
  disc_web_thickness_m: 0.04
  disc_hub_outer_radius_m: 0.14
  disc_hub_length_m: 0.16
  disc_seat_radius_m: 0.0925
  disc_ring_density_factor: 0.6
  disc_ring_stiffness_factor: 0.6
  mesh_size_m: 0.02
  tread_size_factor: 0.5
  tread_refine_distance_m: 0.01
  corner_size_factor: 0.25
  rigid_body_treatment: remove
  tread_sample_spacing_m: 0.001
  modal_damping: {rigid: 0.0, wheel_axial: 0.0001, wheel: 0.001, axle: 0.01, disc: 0.001, combined: 0.01}

discretisation:                # Section 5.1
  f_max_hz: 9000.0
  time_step_s: 5.0e-6
  duration_s: 1.0

dynamics:                      # time-domain simulation (docs/theory/dynamics.md); defaults in the schema
  contact_model: kalker        # Hertz + Kalker's exact non-steady theory (the paper)
  tangential_tolerance: 1.0e-5
  tangential_iteration: auto   # Gauss-Seidel sweeps on this grid; Newton-CG for large patches on tight grids
  grid_margin: 1.5             # grid covers 1.5 x the quasi-static semi-axes (F3 up to 3.4 x)
  checkpoint_interval_s: 0.05
  modal_window_s: 0.05
  patch_window_s: 0.005

contact:                       # Section 5.1: 0.25 mm rolling x 1 mm lateral
  grid_rolling_m: 2.5e-4
  grid_lateral_inner_m: 1.0e-3
  grid_lateral_outer_m: 1.0e-3

track:                         # Section 5.1
  rail_length_m: 42.0
  winkler_vertical_stiffness: 4.37e+7   # 43.7 MN/m
  winkler_vertical_damping: 1.26e+4     # 12.6 kNs/m
  winkler_reading: per_metre
  support_spacing_m: 0.6
  tangential_ratio_reading: stiffness10_damping80
  rail_loss_factor: 0.0   # eta: rail modal damping zeta = eta/2; 0 = paper (TWINS-type: 0.01-0.02)
  mesh_size_m: 0.012            # quadratic 6-node triangles of the section
  mesh_head_size_m: 0.006
  frequency_margin: 0.1        # modes kept up to f_max (1 + margin)
  contact_lateral_position_m: 0.0
  receptance_f_min_hz: 50.0
  receptance_f_max_hz: 5000.0
  receptance_n_points: 200

curving:                       # quasi-static curving of the Manchester vehicle (docs/theory/curving.md)
  final_creep_law: kalker      # exact steady Kalker for the final state
  continuation_creep_law: shen
  continuation_steps: 6
  tolerance: 1.0e-10
  gyroscopic: true
  rail_distance_m: 1.5         # s in V^2/R = g h / s (zero cant deficiency)
  table_lateral_shift_min_m: -0.0075
  table_lateral_shift_max_m: 0.0075
  table_lateral_shift_step_m: 1.0e-4
  table_yaw_min_mrad: -25.0
  table_yaw_max_mrad: 10.0
  table_yaw_step_mrad: 5.0
  contact_model: elastic       # elastic equivalent contact (conformal flange root); or rigid
  elastic_elements_per_semi_axis: 6.0
  prescribed_simulations: []   # [I] takes Simulation I from the paper's Tables 3-4 instead

vehicle:                       # keys here override the preset (data/vehicle_manchester.json)
  preset: manchester_benchmark

simulations:                   # Table 1
  - {id: I,    radius_m: 500.0, speed_kmh: 79.86, friction: 0.40}
  - {id: II,   radius_m: 500.0, speed_kmh: 79.86, friction: 0.32}
  - {id: III,  radius_m: 120.0, speed_kmh: 39.13, friction: 0.40}
  - {id: IV,   radius_m: 120.0, speed_kmh: 39.13, friction: 0.60}
  - {id: V,    radius_m: 120.0, speed_kmh: 39.13, friction: 0.20}
  - {id: VI,   radius_m: 120.0, speed_kmh: 39.13, friction: 0.32}
  - {id: VII,  radius_m: 500.0, speed_kmh: 79.86, friction: 0.20}
  - {id: VIII, radius_m: 500.0, speed_kmh: 79.86, friction: 0.60}
  # Fig. 9: the non-rotating formulation (Omega = 0 in the rotating matrix terms of Eq. 2)
  - {id: II-norot,  radius_m: 500.0, speed_kmh: 79.86, friction: 0.32, rotating_wheelset: false}
  - {id: III-norot, radius_m: 120.0, speed_kmh: 39.13, friction: 0.40, rotating_wheelset: false}
  - {id: IV-norot,  radius_m: 120.0, speed_kmh: 39.13, friction: 0.60, rotating_wheelset: false}

stability:                     # linear stability analysis of every simulation (issue 13)
  f_max_hz: null               # eigenvalues up to discretisation.f_max_hz (9 kHz; 15-35 s CPU per simulation)
  tangential_tolerance: 1.0e-10
  rail_screen: 1.0
  least_damped: 10

# The default squeal map (issue 13; README "Stability analysis and squeal maps"): 2 x 3 x 2 = 12
# points around Simulation III (R = 120 m, 40 km/h), curve radius x friction, with and without
# a damping treatment of the wheel's axial modes; each point one curving and one stability job
# (no time domain) -> results/maps/squeal_map.{csv,png,pdf}; about 7 min on 2 cores.
# An overlay that drops III from `simulations` sets `squeal_map: null` (or its own base); an
# overlay's own squeal_map is merged key by key over this one (Snakemake merges mappings).
squeal_map:
  base: III
  radius_m: [120.0, 300.0]
  friction: [0.2, 0.4, 0.6]
  added_wheel_axial_damping: [0.0, 0.001]
