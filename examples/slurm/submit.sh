#!/usr/bin/env bash
# Submits a sharded `cosim sweep` to Slurm: a job array of sweep-task.sbatch (task K runs
# shard K/N into OUT/shard-K-of-N) and a sweep-merge.sbatch job that runs after every task
# succeeded and writes OUT/merged. Logs go to OUT/logs.
#
# usage: submit.sh --fmu FMU --out OUT [--shards N] [--tasks LIST] [--cpus C] -- [cosim sweep options ...]
#
#   --fmu FMU     TwoLinkArm.fmu, on a file system the compute nodes share
#   --out OUT     the study's directory, likewise shared (created if missing)
#   --shards N    shards, i.e. array tasks (default 4)
#   --tasks LIST  the array tasks to submit (default 1-N); resubmit failed ones with e.g.
#                 --tasks 3 or --tasks 2,5 and the same other arguments
#   --cpus C      CPUs per task, the workers of each cosim sweep (default 1)
#   $COSIM        the cosim binary (default: `cosim` on the PATH), passed to the jobs
#
# Partition, account, time limit and the like come from sbatch's own environment variables
# (SBATCH_PARTITION, SBATCH_ACCOUNT, SBATCH_TIMELIMIT, ...). The merge job is submitted with
# --kill-on-invalid-dep=yes, so it is cancelled (not left pending) when a task fails.
# Prints one line per job: `array job ID: ...` and `merge job ID: ...`.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
usage="usage: submit.sh --fmu FMU --out OUT [--shards N] [--tasks LIST] [--cpus C] -- [cosim sweep options ...]"

die() {
    echo "submit: $*" >&2
    exit 2
}

fmu='' out='' shards=4 tasks='' cpus=1
while (($# > 0)); do
    case $1 in
    --fmu | --out | --shards | --tasks | --cpus)
        (($# >= 2)) || die "$1 needs a value"
        declare "${1#--}=$2"
        shift 2
        ;;
    --)
        shift
        break
        ;;
    -h | --help)
        echo "$usage"
        exit 0
        ;;
    *) die "unknown argument '$1' (cosim sweep options go after --)"$'\n'"$usage" ;;
    esac
done
[[ -n $fmu && -n $out ]] || die "--fmu and --out are required"$'\n'"$usage"
[[ -f $fmu ]] || die "FMU $fmu does not exist"
[[ $shards =~ ^[1-9][0-9]*$ ]] || die "--shards $shards: expected a positive whole number"
[[ $cpus =~ ^[1-9][0-9]*$ ]] || die "--cpus $cpus: expected a positive whole number"
tasks=${tasks:-1-$shards}
cosim=$(command -v "${COSIM:-cosim}") || die "cosim binary '${COSIM:-cosim}' not found (put it on the PATH or set COSIM)"
command -v sbatch >/dev/null || die "sbatch not found: run this on a Slurm login node"

fmu=$(cd "$(dirname "$fmu")" && pwd)/$(basename "$fmu")
mkdir -p "$out/logs"
out=$(cd "$out" && pwd)
case $cosim in /*) ;; *) cosim=$PWD/$cosim ;; esac

array=$(sbatch --parsable --array="$tasks" --cpus-per-task="$cpus" \
    --export=ALL,COSIM="$cosim" --output="$out/logs/%x-%A_%a.out" \
    "$here/sweep-task.sbatch" "$shards" "$out" "$fmu" "$@")
array=${array%%;*}
echo "array job $array: tasks $tasks of $shards into $out/shard-K-of-$shards"
merge=$(sbatch --parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes \
    --export=ALL,COSIM="$cosim" --output="$out/logs/%x-%j.out" \
    "$here/sweep-merge.sbatch" "$shards" "$out")
merge=${merge%%;*}
echo "merge job $merge: after array job $array succeeds, into $out/merged"
