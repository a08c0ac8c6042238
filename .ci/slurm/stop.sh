#!/usr/bin/env bash
# Stop the daemons that .ci/slurm/start.sh started, by their recorded PIDs
# (never by name): slurmd, slurmctld, munged, in that order.
# Remaining SLURM jobs are cancelled first (scancel) so that no slurmstepd
# is left behind. TERM, wait up to $BB_SLURM_STOP_WAIT s, then KILL.
# Exits 0 if nothing was recorded (nothing to stop).
set -uo pipefail

STATE="${BB_SLURM_STATE:-/tmp/bouncing-bead-slurm}"
PIDS="$STATE/pids"
WAIT="${BB_SLURM_STOP_WAIT:-15}"

log() { echo "stop.sh: $*"; }

# shellcheck source=lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

if ! compgen -G "$PIDS/*.pid" >/dev/null; then
    log "no recorded daemons in $PIDS; nothing to stop"
    exit 0
fi

# cancel leftover jobs while slurmctld/slurmd still run
if [[ -s "$PIDS/slurmctld.pid" ]] && alive slurmctld "$(cat "$PIDS/slurmctld.pid")"; then
    jobs="$(timeout 10 squeue -h -t PD,R,CG,CF,S -o %i 2>/dev/null | tr '\n' ' ')"
    if [[ -n "${jobs// /}" ]]; then
        log "cancelling jobs: $jobs"
        # shellcheck disable=SC2086
        timeout 10 scancel $jobs || true
        for _ in $(seq 1 "$WAIT"); do
            [[ -z "$(timeout 5 squeue -h -t PD,R,CG,CF,S -o %i 2>/dev/null)" ]] && break
            sleep 1
        done
    fi
fi

rc=0
for name in slurmd slurmctld munged; do
    f="$PIDS/$name.pid"
    [[ -s "$f" ]] || continue
    pid="$(cat "$f")"
    if ! alive "$name" "$pid"; then
        log "$name (pid $pid) not running"
        rm -f "$f"
        continue
    fi
    kill -TERM "$pid" 2>/dev/null || true
    for _ in $(seq 1 $(( WAIT * 5 ))); do
        alive "$name" "$pid" || break
        sleep 0.2
    done
    if alive "$name" "$pid"; then
        log "$name (pid $pid) ignored TERM for $WAIT s; sending KILL"
        kill -KILL "$pid" 2>/dev/null || true
        sleep 0.5
    fi
    if alive "$name" "$pid"; then
        log "ERROR: $name (pid $pid) still running"
        rc=1
    else
        log "stopped $name (pid $pid)"
        rm -f "$f"
    fi
done

# report (do not kill) anything SLURM/munge-like that is still around
left=""
for _ in 1 2 3 4 5; do
    left="$(list_daemons)"
    [[ -z "$left" ]] && break
    sleep 1
done
if [[ -n "$left" ]]; then
    log "WARNING: still running (not started by start.sh or not stoppable):"
    echo "$left" | sed 's/^/    /'
fi
exit "$rc"
