#!/usr/bin/env bash
# Install a minimal single-node SLURM (Debian 12: SLURM 22.05) plus munge.
# Idempotent: does nothing if everything is already installed.
# Must run as root on Debian/Ubuntu.
set -euo pipefail

PKGS=(slurmctld slurmd slurm-client munge)

if [[ $(id -u) -ne 0 ]]; then
    echo "install.sh: must run as root" >&2
    exit 1
fi

missing=()
for p in "${PKGS[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$p")
    fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
    echo "install.sh: all SLURM packages already installed (${PKGS[*]})"
else
    echo "install.sh: installing ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    # policy-rc.d = 101 keeps the package scripts from trying to start the
    # daemons (there is no systemd here; start.sh starts them itself).
    created_policy=0
    if [[ ! -e /usr/sbin/policy-rc.d ]]; then
        printf '#!/bin/sh\nexit 101\n' > /usr/sbin/policy-rc.d
        chmod +x /usr/sbin/policy-rc.d
        created_policy=1
    fi
    rc=0
    apt-get install -y -qq --no-install-recommends "${PKGS[@]}" || rc=$?
    if [[ $created_policy -eq 1 ]]; then
        rm -f /usr/sbin/policy-rc.d
    fi
    if [[ $rc -ne 0 ]]; then
        echo "install.sh: apt-get install failed (rc=$rc)" >&2
        exit "$rc"
    fi
fi

for b in slurmctld slurmd sinfo sbatch squeue scontrol munged; do
    command -v "$b" >/dev/null || { echo "install.sh: $b not found after install" >&2; exit 1; }
done
echo "install.sh: $(slurmd -V)"
