# Seeded runs (docs/validation/dynamics.md, "Seeded runs"): an overlay on config/config.yaml
#   snakemake --cores 2 --configfile config/seeded.yaml
# Simulations III and III-norot (R = 120 m, mu = 0.4), 2 s each, started from the equilibrium
# plus an impulse of 0.01 N s on the inner wheel along its lateral contact axis, so that the
# unstable (3,0,a) wheel mode (about 1 kHz, growth 1.8 and 6.3 1/s in the linear analysis)
# shows its onset and, for III-norot, its growth into stick/slip and loss of contact.
# III takes about 12-20 min of CPU (2-3.4 ms per step, by the machine's load), III-norot
# about 25 (its stick/slip phase costs 4-5 ms per step). The default tangential tolerance (1e-5) resolves both onsets: its
# stopping test is relative to each step's traction increment (docs/theory/contact_kalker.md,
# "Fast non-steady step", item 6), so III grows at 1.759 1/s against the analysis' 1.758.
results_dir: results/seeded
run: [III, III-norot]
squeal_map: null
discretisation:
  duration_s: 2.0
dynamics:
  start_impulse_n_s: 0.01
  grid_margin: 2.5             # the patch grows to several times F3 once contact opens and closes
