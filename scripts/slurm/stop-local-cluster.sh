#!/usr/bin/env bash
# Stops the throwaway Slurm cluster that start-local-cluster.sh started in DIR and removes
# what it created there.
#
# usage: scripts/slurm/stop-local-cluster.sh [DIR]       (DIR defaults to target/slurm)
#
# Jobs still in the cluster are cancelled first (bounded wait), then slurmd, slurmctld and
# munged are stopped by the PIDs in their PID files: SIGTERM, and SIGKILL after
# $SLURM_LOCAL_STOP_TIMEOUT seconds (default 15). A PID is signalled only while its command
# line names DIR, so a stale PID file never hits another process. Leftover slurmstepd
# processes of this cluster (found by the SLURM_CONF in their environment) are killed too.
# Then the generated files (slurm.conf, env.sh, munge/, spool/, log/, run/) are removed, and
# DIR itself when empty. Running it when nothing runs is fine (exit 0).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
dir=${1:-$here/../../target/slurm}
timeout=${SLURM_LOCAL_STOP_TIMEOUT:-15}
[[ -d $dir ]] || exit 0
dir=$(cd "$dir" && pwd)
conf=$dir/slurm.conf

# Whether PID $1 is alive and its command line names $dir.
ours() {
    local cmdline
    [[ $1 =~ ^[0-9]+$ ]] && [[ -r /proc/$1/cmdline ]] || return 1
    cmdline=$(tr '\0' ' ' <"/proc/$1/cmdline" 2>/dev/null) || return 1
    [[ $cmdline == *"$dir/"* ]]
}

# SIGTERM to the PIDs given, then SIGKILL to those still alive after the timeout.
terminate() {
    local pid deadline alive
    (($# > 0)) || return 0
    kill -TERM "$@" 2>/dev/null || true
    deadline=$((SECONDS + timeout))
    while ((SECONDS < deadline)); do
        alive=()
        for pid in "$@"; do
            [[ -d /proc/$pid ]] && alive+=("$pid")
        done
        ((${#alive[@]} == 0)) && return 0
        sleep 0.2
    done
    echo "stop-local-cluster: killing ${alive[*]} (still running after ${timeout} s)" >&2
    kill -KILL "${alive[@]}" 2>/dev/null || true
}

pid_of() {
    local file=$1 pid
    [[ -f $file ]] || return 0
    pid=$(head -n 1 "$file")
    if ours "$pid"; then echo "$pid"; fi
}

ctld=$(pid_of "$dir/run/slurmctld.pid")
slurmd=$(pid_of "$dir/run/slurmd.pid")
munged=$(pid_of "$dir/munge/munged.pid")

# Cancel the jobs while the controller still answers, and give them time to end.
if [[ -n $ctld && -f $conf ]] && command -v squeue >/dev/null; then
    export SLURM_CONF=$conf
    jobs=$(squeue -h -o %A 2>/dev/null | sort -u || true)
    if [[ -n $jobs ]]; then
        # shellcheck disable=SC2086 # one job id per word
        scancel $jobs 2>/dev/null || true
        deadline=$((SECONDS + timeout))
        while ((SECONDS < deadline)) && [[ -n $(squeue -h -o %A 2>/dev/null || true) ]]; do
            sleep 0.2
        done
    fi
fi

# shellcheck disable=SC2086 # empty when not running
terminate $slurmd
# Job step daemons outlive a killed slurmd; they inherit its SLURM_CONF.
steps=()
for comm in /proc/[0-9]*/comm; do
    name=
    read -r name 2>/dev/null <"$comm" || continue
    [[ $name == slurmstepd ]] || continue
    pid=${comm#/proc/}
    pid=${pid%/comm}
    if tr '\0' '\n' <"/proc/$pid/environ" 2>/dev/null | grep -qxF "SLURM_CONF=$conf"; then
        steps+=("$pid")
    fi
done
terminate "${steps[@]}"
# shellcheck disable=SC2086
terminate $ctld $munged

rm -rf "$dir/munge" "$dir/spool" "$dir/log" "$dir/run" "$dir/slurm.conf" "$dir/env.sh"
rmdir "$dir" 2>/dev/null || true
