# Overlay: a small squeal map around Simulation III (R = 120 m, 40 km/h): curve radius x friction,
# with and without a damping treatment of the wheel's axial modes. Each point is one curving and
# one stability job (no time domain):
#   snakemake --cores 2 --configfile config/config.yaml config/squeal_map.yaml
#   snakemake --profile workflow/profiles/slurm --configfile config/config.yaml config/squeal_map.yaml
# -> results/maps/squeal_map.{csv,png,pdf}. At the paper's resolution one point costs ~15 min of
# CPU (docs/benchmarks.md): 2 x 3 x 2 = 12 points are a cluster job, or an evening on 2 cores.
squeal_map:
  base: III
  radius_m: [120.0, 300.0]
  friction: [0.2, 0.4, 0.6]
  added_wheel_axial_damping: [0.0, 0.001]
