#!/usr/bin/env bash
# Run Snakemake through the SLURM executor plugin against the CI cluster
# started by .ci/slurm/start.sh.
#
#   .ci/slurm/run_workflow.sh CONFIGFILE [extra snakemake args ...]
#
# Runs, in the current directory,
#   uv run --project <repo> snakemake --profile <repo>/profiles/slurm \
#       --configfile CONFIGFILE <CI flags> [extra args]
# under `timeout -s KILL` (a hung Snakemake ignores SIGTERM). On timeout or
# failure the SLURM jobs of this run are cancelled and the SLURM logs of the
# run are printed.
#
# Environment:
#   BB_SLURM_RUN_TIMEOUT  seconds before Snakemake is killed       [3600]
#   BB_SLURM_JOBS         max. concurrent SLURM jobs (--jobs)       [4]
#   BB_SLURM_PREFIX       SLURM job-name prefix of this run         [bbci<pid>]
#   BB_SLURM_CORES        --cores: max. CPUs of one (group) job     [1]
#
# CI-cluster specific flags (not in the profile, a real cluster doesn't need them):
#   --slurm-status-command squeue   no accounting DB here, so sacct fails
#                                   ("Slurm accounting storage is disabled");
#                                   squeue works since MinJobAge=300 >= 3*init.
#   --slurm-init-seconds-before-status-checks 5   first poll after 5 s, not 40
#   --slurm-keep-successful-logs    keep all logs for inspection
#   --slurm-jobname-prefix          to find (and cancel) this run's jobs
#   --latency-wait 10, --retries 0  same file system; fail fast and reproducibly
#   --cores 1                       caps the CPUs (and thereby the size of the
#                                   parallel layer) of a group job; without it a
#                                   group of n 1-thread jobs asks for n CPUs and
#                                   stays PENDING (PartitionConfig) forever if n
#                                   exceeds the node's CPUs. The jobstep plugin
#                                   runs group members one after another anyway.
set -uo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"

if [[ $# -lt 1 ]]; then
    echo "usage: $0 CONFIGFILE [extra snakemake args ...]" >&2
    exit 2
fi
CFG="$1"; shift
[[ -f "$CFG" ]] || { echo "run_workflow.sh: config file '$CFG' not found" >&2; exit 2; }

TMO="${BB_SLURM_RUN_TIMEOUT:-3600}"
JOBS="${BB_SLURM_JOBS:-4}"
CORES="${BB_SLURM_CORES:-1}"
PREFIX="${BB_SLURM_PREFIX:-bbci$$}"

command -v sbatch >/dev/null || { echo "run_workflow.sh: sbatch not found (run .ci/slurm/install.sh)" >&2; exit 2; }
timeout 10 sinfo -h -o %T >/dev/null 2>&1 \
    || { echo "run_workflow.sh: SLURM not answering (run .ci/slurm/start.sh)" >&2; exit 2; }

cmd=(uv run --project "$ROOT" snakemake
     --profile "$ROOT/profiles/slurm"
     --configfile "$CFG"
     --jobs "$JOBS"
     --cores "$CORES"
     --slurm-status-command squeue
     --slurm-init-seconds-before-status-checks 5
     --slurm-keep-successful-logs
     --slurm-jobname-prefix "$PREFIX"
     --latency-wait 10
     --retries 0
     "$@")
# cancel leftover SLURM jobs of this run (job names are "<prefix>_<uuid>")
cancel_run_jobs() {
    local left
    left="$(squeue -h -o '%i %j' 2>/dev/null | awk -v p="${PREFIX}_" 'index($2, p) == 1 {print $1}' | tr '\n' ' ')"
    if [[ -n "${left// /}" ]]; then
        echo "run_workflow.sh: cancelling SLURM jobs $left" >&2
        # shellcheck disable=SC2086
        scancel $left || true
    fi
}
trap 'cancel_run_jobs; exit 130' INT
trap 'cancel_run_jobs; exit 143' TERM

echo "run_workflow.sh: timeout -s KILL $TMO ${cmd[*]}"
t0=$(date +%s)
timeout -s KILL "$TMO" "${cmd[@]}"
rc=$?
echo "run_workflow.sh: snakemake exited with $rc after $(( $(date +%s) - t0 )) s"

if [[ $rc -ne 0 ]]; then
    cancel_run_jobs
    if [[ $rc -eq 137 ]]; then
        echo "run_workflow.sh: KILLED after timeout of $TMO s; removing the stale Snakemake lock" >&2
        timeout -s KILL 120 uv run --project "$ROOT" snakemake --profile "$ROOT/profiles/slurm" \
            --configfile "$CFG" --unlock "$@" >/dev/null 2>&1 || true
    fi
    if [[ -d .snakemake/slurm_logs ]]; then
        echo "run_workflow.sh: SLURM logs written during this run:" >&2
        find .snakemake/slurm_logs -name '*.log' -newermt "@$t0" -print 2>/dev/null | sort | while read -r f; do
            echo "----- $f -----" >&2
            tail -n 40 "$f" >&2
        done
    fi
fi
exit "$rc"
