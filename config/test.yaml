# railsqueal — coarse, short twin of config/config.yaml used by the tests.
# Complete in itself: Snakemake deep-merges --configfile over config/config.yaml, so every
# section is written out here rather than inherited.

results_dir: results/test      # never the paper's results/: running the tests reruns nothing of it

materials:
  steel:
    youngs_modulus_pa: 2.1e+11
    poisson_ratio: 0.3
    density_kg_m3: 7800.0

geometry:
  wheel_profile: S1002
  rail_profile: UIC60
  nominal_rolling_radius_m: 0.46
  gauge_m: 1.435
  gauge_measurement_depth_m: 0.014
  flange_back_distance_m: 1.36
  rail_inclination: 0.025
  lateral_shift_min_m: -0.010
  lateral_shift_max_m: 0.010
  lateral_shift_step_m: 5.0e-4
  yaw_angles_mrad: [0.0]
  profile_spacing_m: 2.0e-4
  two_point_gap_tolerance_m: 5.0e-5
  two_point_min_separation_m: 5.0e-3
  conicity_amplitudes_m: [0.001, 0.002, 0.003, 0.004, 0.005, 0.006]
  conicity_contact_half_distance_m: 0.75

wheelset:                      # coarse mesh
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
  mesh_size_m: 0.04
  tread_size_factor: 0.5
  tread_refine_distance_m: 0.01
  corner_size_factor: 0.25
  rigid_body_treatment: remove
  tread_sample_spacing_m: 0.001
  modal_damping: {rigid: 0.0, wheel_axial: 0.0001, wheel: 0.001, axle: 0.01, disc: 0.001, combined: 0.01}

discretisation:
  f_max_hz: 3000.0
  time_step_s: 1.0e-5
  duration_s: 0.01

dynamics:
  contact_model: kalker
  tangential_tolerance: 1.0e-5
  tangential_iteration: auto
  grid_margin: 1.5
  checkpoint_interval_s: 0.004
  modal_window_s: 0.002
  patch_window_s: 0.001

contact:
  grid_rolling_m: 5.0e-4
  grid_lateral_inner_m: 1.0e-3
  grid_lateral_outer_m: 1.0e-3

track:
  rail_length_m: 42.0
  winkler_vertical_stiffness: 4.37e+7
  winkler_vertical_damping: 1.26e+4
  winkler_reading: per_metre
  support_spacing_m: 0.6
  tangential_ratio_reading: stiffness10_damping80
  rail_loss_factor: 0.0
  mesh_size_m: 0.02            # quadratic 6-node triangles of the section
  mesh_head_size_m: 0.01
  frequency_margin: 0.1        # modes kept up to f_max (1 + margin)
  contact_lateral_position_m: 0.0
  receptance_f_min_hz: 50.0
  receptance_f_max_hz: 5000.0
  receptance_n_points: 200

curving:                       # coarse contact table, FASTSIM final law (fast; cold numba cache)
  final_creep_law: fastsim
  continuation_creep_law: shen
  continuation_steps: 6
  tolerance: 1.0e-10
  gyroscopic: true
  rail_distance_m: 1.5
  table_lateral_shift_min_m: -0.0075
  table_lateral_shift_max_m: 0.0075
  table_lateral_shift_step_m: 2.5e-4
  table_yaw_min_mrad: -20.0      # Sims I and III need -17.4 ... +5.5 mrad
  table_yaw_max_mrad: 10.0
  table_yaw_step_mrad: 10.0
  contact_model: elastic       # elastic equivalent contact (conformal flange root); or rigid
  elastic_elements_per_semi_axis: 4.0
  prescribed_simulations: []

vehicle:
  preset: manchester_benchmark

simulations:
  - {id: I,   radius_m: 500.0, speed_kmh: 79.86, friction: 0.40}
  - {id: III, radius_m: 120.0, speed_kmh: 39.13, friction: 0.40}
  - {id: III-norot, radius_m: 120.0, speed_kmh: 39.13, friction: 0.40, rotating_wheelset: false}

run: [I, III, III-norot]

stability:                     # the eigenvalues up to 1.5 kHz only (fast); config.yaml: f_max
  f_max_hz: 1500.0
  tangential_tolerance: 1.0e-10
  rail_screen: 1.0
  least_damped: 10

squeal_map: null               # config.yaml's default map is not part of the tests (they add their own)
