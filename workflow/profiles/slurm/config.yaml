# Snakemake profile: run the railsqueal workflow on a SLURM cluster.
#
#   snakemake --profile workflow/profiles/slurm                       # the paper (config.yaml)
#   SBATCH_PARTITION=short SBATCH_ACCOUNT=proj42 snakemake --profile workflow/profiles/slurm
#
# Needs snakemake-executor-plugin-slurm (pinned in requirements.lock; tested with 2.8.0 on a
# real single-node SLURM 22.05 by `make test-slurm`).  Local runs need no profile:
# `snakemake --cores 2`.  docs/cluster.md explains every setting; the short version:
#
# * Partition and account are never written here.  They come from the submitting shell:
#   SBATCH_PARTITION and SBATCH_ACCOUNT (sbatch's own variables) are read below into the
#   plugin's `slurm_partition` / `slurm_account` resources; unset means the cluster's default
#   partition and the plugin's account guess (or none).  Per rule, on the command line:
#   `--set-resources simulate:slurm_partition=long`.  (`--default-resources ...` on the command
#   line REPLACES the whole default-resources block below, with its runtime and memory.)
# * Clusters without job accounting (`sacct` fails) need `--slurm-status-command squeue`.
# * Threads: each rule's `threads:` is the truth; the plugin asks SLURM for
#   --cpus-per-task = threads, and numba's thread count follows `threads` (railsqueal --threads).
#
# Measured values: machine = 2 cores of the project's VM, 2026-12-13; Snakemake benchmark
# files (<results_dir>/benchmarks/*.tsv) and `/usr/bin/time -v railsqueal <stage>`.  Requests are the measurement with head
# room for slower cluster nodes and shared file systems (runtime x >= 10, memory x >= 5, at
# least 10 min / 1000 MB).

executor: slurm
jobs: 50                       # jobs queued or running at once
latency-wait: 60               # s to wait for outputs to appear on a shared file system
retries: 1                     # resubmit a failed job once (attempt 2) before giving up
keep-going: true               # a failed job does not stop independent ones
rerun-incomplete: true         # outputs of jobs killed mid-run are redone, not trusted
printshellcmds: true
slurm-logdir: logs/slurm       # SLURM job logs: logs/slurm/rule_<rule>/<wildcards>/<jobid>.log
slurm-keep-successful-logs: true

default-resources:
  # from the environment of the submitting shell; '' = cluster default / no account
  slurm_partition: "__import__('os').environ.get('SBATCH_PARTITION', '')"
  slurm_account: "__import__('os').environ.get('SBATCH_ACCOUNT', '')"
  # rules without their own line below (not yet measured): 60 min, 4000 MB, threads of the rule
  runtime: 60                  # minutes (sbatch -t)
  mem_mb: 4000                 # sbatch --mem

set-threads:
  # every rule but one: `threads: 1`; its kernels are serial (CPU time <= wall time).
  # curving_table: 2 processes over the yaw rows (elastic contact), one BLAS thread each
  geometry: 1
  numba_warmup: 1
  wheelset_modes: 1
  rail_modes: 1
  curving_table: 2
  curving: 1
  tables: 1
  contact_figures: 1
  simulate: 1
  spectrum: 1
  simulation_figures: 1
  squeal_tables: 1
  squeal_figures: 1
  stability: 1
  stability_table: 1
  squeal_map: 1

set-resources:
  geometry:
    # measured (1 thread): config.yaml 44.8 s wall, 37.5 s CPU, 198 MB max RSS;
    # test.yaml 11.1 s wall / 197 MB locally, 14.2 s / 197 MB as a SLURM job (benchmark file)
    runtime: 10
    mem_mb: 1000
  numba_warmup:
    # cold numba cache: 22 s wall, 344 MB (unloaded machine); warm cache: 2.4 s
    runtime: 10
    mem_mb: 1500
  wheelset_modes:
    # config.yaml (20 mm mesh, 9 kHz, 373 modes): 21 s wall, 14 s CPU, 543 MB (unloaded);
    # 118 s wall under load 5-7
    runtime: 30
    mem_mb: 4000
  rail_modes:
    # config.yaml (12 mm section mesh, 42 m, 9 kHz, 320 wavenumbers, 3419 modes): 23 s wall,
    # 13 s CPU, 229 MB (unloaded); 116 s wall under load 5-7
    runtime: 30
    mem_mb: 2000
  curving_table:
    # config.yaml (151 shifts x 8 yaw angles, elastic contact): 78 s wall on 2 processes
    # unloaded, 367 s under load 5-8; 2 x ~330 MB
    runtime: 60
    mem_mb: 2000
  curving:
    # config.yaml, exact Kalker final law: 3-4 s wall per simulation, 224 MB (unloaded);
    # up to 100 s under load 7 (IV and VIII, two-point flange contact), 320 MB
    runtime: 20
    mem_mb: 2000
  tables:
    # 1.8 s wall, 203 MB
    runtime: 10
    mem_mb: 1000
  contact_figures:
    # 6.5 s wall (warm numba cache), 250 MB
    runtime: 10
    mem_mb: 1000
  simulate:
    # measured, config.yaml, Simulation I (1 s at 5 us, 200 000 steps), 2026-12-16, 2-core
    # VM at load 3-6: 22 min 20 s wall (7 min of it numba compilation after a source change,
    # 45 % CPU share), 513 s loop CPU, 748 MB max RSS (/usr/bin/time -v). A squealing run
    # costs up to ~2.5x the loop CPU of this stationary one (docs/benchmarks.md).
    # test.yaml (10 ms, 1000 steps), load 6: 191 s wall, 96 s CPU, 490 MB.
    runtime: 240
    mem_mb: 4000
  spectrum:
    # test.yaml (2026-12-16, load 6 on 2 cores): 8.3 s wall, 4.0 s CPU, 285 MB max RSS;
    # config.yaml not yet measured (200x longer records; the simulation artifact is read whole)
    runtime: 30
    mem_mb: 4000
  simulation_figures:
    # test.yaml (2026-12-16, load 6): 19 s wall, 9.6 s CPU, 340 MB; config.yaml not yet
    # measured (Fig. 5 draws the whole 1 s record of both wheels)
    runtime: 30
    mem_mb: 4000
  squeal_tables:
    # test.yaml (2026-12-16, load 6): 7.7 s wall, 3.8 s CPU, 290 MB; reads only the spectra
    # and the wheelset modes, whatever the simulated time
    runtime: 10
    mem_mb: 2000
  squeal_figures:
    # test.yaml (2026-12-16, load 6): 16 s wall, 7.9 s CPU, 336 MB; reads only the spectra
    # and the wheelset modes
    runtime: 10
    mem_mb: 2000
  stability:
    # test.yaml (2026-12-16, 2 cores at load 4-6): 6-11 s CPU at f_max 1.5 kHz; config.yaml,
    # Simulation I at 5 kHz: 855 s CPU (663 starts, 20 445 evaluations; docs/benchmarks.md)
    runtime: 60
    mem_mb: 2000
  stability_table:
    runtime: 10
    mem_mb: 1000
  squeal_map:
    runtime: 10
    mem_mb: 1000
