# Overlay: a larger squeal map around Simulation III (40 km/h) than the default of
# config/config.yaml: curve radius x friction, with and without a damping treatment of the
# wheel's axial modes; 6 x 5 x 2 = 60 points, each one curving and one stability job (no time
# domain):
#   snakemake --cores 2 --configfile config/config.yaml config/squeal_map.yaml
#   snakemake --profile workflow/profiles/slurm --configfile config/config.yaml config/squeal_map.yaml
# -> results/maps/squeal_map.{csv,png,pdf}. At the paper's resolution one point costs 20-40 s of
# CPU (docs/benchmarks.md): about 20 minutes on 2 cores, a few minutes on a cluster.
squeal_map:
  base: III
  radius_m: [100.0, 120.0, 150.0, 200.0, 300.0, 500.0]
  friction: [0.2, 0.3, 0.4, 0.5, 0.6]
  added_wheel_axial_damping: [0.0, 0.001]
