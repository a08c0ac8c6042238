#!/usr/bin/env bash
# Helpers shared by start.sh and stop.sh (sourced, not run).

# alive NAME PID -> 0 if PID runs and is a NAME process (guards PID reuse)
alive() {
    [[ -r "/proc/$2/comm" ]] && [[ "$(cat "/proc/$2/comm" 2>/dev/null)" == "$1"* ]] \
        && [[ "$(sed 's/.*) //' "/proc/$2/stat" 2>/dev/null | cut -d' ' -f1)" != Z ]]
}

# print "pid:comm" of every live (non-zombie) munge/SLURM daemon process
list_daemons() {
    local c p name st
    for c in /proc/[0-9]*/comm; do
        name="$(cat "$c" 2>/dev/null)" || continue
        case "$name" in
            munged|slurmctld*|slurmscriptd|slurmd|slurmd-wlm|slurmstepd) ;;
            *) continue;;
        esac
        p="${c#/proc/}"; p="${p%/comm}"
        st="$(sed 's/.*) //' "/proc/$p/stat" 2>/dev/null | cut -d' ' -f1)"
        [[ -n "$st" && "$st" != Z ]] && echo "$p:$name"
    done
}
