# Seeded runs (docs/validation/dynamics.md, "Seeded runs"): an overlay on config/config.yaml
#   snakemake --cores 2 --configfile config/seeded.yaml
# Simulations III and III-norot (R = 120 m, mu = 0.4), 2 s each, started from the equilibrium
# plus an impulse of 0.01 N s on the inner wheel along its lateral contact axis, so that the
# unstable (3,0,a) wheel mode (about 1 kHz, growth 1.8 and 6.3 1/s in the linear analysis)
# shows its onset and, for III-norot, its growth into stick/slip and loss of contact.
# III takes 12 min of CPU, III-norot about 25 (its stick/slip phase costs 4-5 ms per step).
# At the default tangential tolerance (1e-5) the solver's dead band damps III's slow onset
# (1.75 1/s in the analysis, -0.1 to +0.8 1/s in the run, depending on the grid); for a growth
# rate within 0.1 1/s of the analysis add `tangential_tolerance: 1.0e-8` under dynamics
# (about 3x the cost). III-norot (6.3 1/s) follows the analysis at the default.
results_dir: results/seeded
run: [III, III-norot]
squeal_map: null
discretisation:
  duration_s: 2.0
dynamics:
  start_impulse_n_s: 0.01
  grid_margin: 2.5             # the patch grows to several times F3 once contact opens and closes
