# Residual flexibility (docs/theory/dynamics.md §9; docs/validation/dynamics.md, "Residual
# flexibility"): an overlay on config/config.yaml, after config/seeded.yaml,
#   snakemake --cores 2 --configfile config/seeded.yaml config/residual.yaml
# The wheelset and rail bases are computed to 15 kHz (rails 16.5 kHz; about 40 s each) and the
# time loop and the stability analysis integrate the modes up to the paper's 9 kHz
# dynamically, the rest quasi-statically (their static compliance at the contacts, in series
# with the contact). The seeded onset of Simulation III then grows at +0.99 1/s, as with every
# mode dynamic (+0.988), instead of the 9 kHz basis' +1.76: the truncated modes' compliance at
# the contacts, mostly the rails', is what the paper's basis leaves out. About 3.3 ms per step
# (three contact solves per step), i.e. 11 min CPU per simulated second.
results_dir: results/residual
run: [III]
discretisation:
  f_max_hz: 15000.0
dynamics:
  dynamic_f_max_hz: 9000.0
stability:
  f_max_hz: 9000.0             # eigenvalues searched up to the dynamic basis
