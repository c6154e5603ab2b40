# The default squeal map of `make run` (issue 13), an overlay on config/config.yaml:
#   snakemake --cores 2 --configfile config/config.yaml config/squeal_map.yaml
#   snakemake --profile workflow/profiles/slurm --configfile config/config.yaml config/squeal_map.yaml
# 2 x 3 x 2 = 12 points around Simulation III (R = 120 m, 40 km/h): curve radius x friction,
# with and without a damping treatment of the wheel's axial modes; each point one curving and
# one stability job (no time domain) -> results/maps/squeal_map.{csv,png,pdf}. At the paper's
# resolution a point costs 20-40 s of CPU (docs/benchmarks.md). An overlay rather than part of
# config.yaml, so that an overlay of yours that redefines the simulations (without III) and the
# test configuration stay valid. A larger map for a cluster: README, "Stability analysis and
# squeal maps".
squeal_map:
  base: III
  radius_m: [120.0, 300.0]
  friction: [0.2, 0.4, 0.6]
  added_wheel_axial_damping: [0.0, 0.001]
