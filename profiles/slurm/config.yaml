# Snakemake 9 profile for running the bouncing_bead workflow on a SLURM
# cluster through snakemake-executor-plugin-slurm (2.8.x).
#
#   uv run snakemake --profile profiles/slurm [--configfile ...] [targets]
#
# Command-line options override the profile KEY AS A WHOLE: passing
# `--default-resources slurm_partition=x` on the command line replaces the
# entire `default-resources` block below (runtime/mem_mb are then lost), so
# repeat all of them, or rather edit this file / copy it to your own profile.
# See docs/slurm.md, "Running on a SLURM cluster".

# Use the SLURM executor: every Snakemake job (or job group) becomes one sbatch job.
executor: slurm

# Maximum number of SLURM jobs that are queued/running at the same time.
jobs: 50

# Resources given to every rule that does not set them itself.
default-resources:
  # SLURM partition (sbatch -p). PLACEHOLDER: "debug" is the partition of our
  # single-node CI cluster (.ci/slurm/start.sh); set your site's partition.
  slurm_partition: "debug"
  # SLURM account (sbatch -A). Uncomment and set if your site requires one;
  # without it the plugin tries to guess an account from `sacct`.
  # slurm_account: "my_project"
  # Wall-clock limit per job in minutes (sbatch -t).
  runtime: 60
  # Memory per job in MB (sbatch --mem).
  mem_mb: 2000

# Group jobs into fewer, larger SLURM jobs: up to N independent jobs of the
# group "simulate" (rules with `group: "simulate"`) are bundled into one
# sbatch job (saves queueing time and the ~4 s Snakemake start-up per job).
# Override on the command line with `--group-components simulate=<n>`
# (1 = no bundling). Has no effect on local (non-cluster) runs.
group-components:
  simulate: 4

# In SLURM mode --cores is NOT a global limit: it caps the CPUs of ONE SLURM
# job (rules with more threads are scaled down to it) and the width of the
# parallel layer of a group job. Keep it equal to the threads of the grouped
# rules (1): the jobstep plugin (0.6.x) runs the members of a group job one
# after another, so a group must request 1 CPU and n x runtime. Without it a
# group of n 1-thread jobs requests n CPUs but only 1 x runtime (TIMEOUT risk)
# and never starts if n exceeds the CPUs of a node. Raise it if a rule needs
# more threads (and then use group-components 1 for it).
cores: 1

# Seconds to wait for output files to appear on the shared file system after
# a job has finished (network file systems can lag behind).
latency-wait: 60

# Re-submit a failed job this many times (e.g. node failures, preemption).
retries: 1

# Print the shell command of every job (SLURM logs of failed jobs are kept in
# .snakemake/slurm_logs/{rule_<rule>/<wildcards>|group_<group>_<rules>}/<slurm_jobid>.log).
printshellcmds: true

# Keep going with independent jobs when one job fails.
keep-going: true

# Re-run jobs whose outputs are incomplete after an aborted run.
rerun-incomplete: true

# Plugin option (--slurm-keep-successful-logs): keep the SLURM logs of
# successful jobs too (by default only the logs of failed jobs are kept).
slurm-keep-successful-logs: false

# Plugin option (--slurm-init-seconds-before-status-checks): seconds before
# the first job-status query (plugin default 40).
slurm-init-seconds-before-status-checks: 40

# Plugin option (--slurm-status-command, "sacct" or "squeue"): left unset,
# the plugin uses sacct when it is installed. Clusters WITHOUT an accounting
# database (sacct prints "Slurm accounting storage is disabled") need
# `squeue` together with a SLURM MinJobAge of at least 3x the value above.
# slurm-status-command: squeue
