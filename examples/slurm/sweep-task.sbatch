#!/bin/bash
#SBATCH --job-name=cosim-sweep
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#
# One task of a sharded `cosim sweep` as a Slurm job array: array task K runs shard K/N of the
# sweep into OUT/shard-K-of-N (sweep.csv, sweep.json, sweep.png).
#
# usage: sbatch --array=1-N sweep-task.sbatch N OUT FMU [cosim sweep options ...]
#
#   N      the number of shards. It is given, not read from the array's size, so that a task
#          resubmitted alone (sbatch --array=K ...) still runs shard K/N.
#   OUT    the study's directory (on a file system the compute nodes share).
#   FMU    the plant, TwoLinkArm.fmu (on a shared file system).
#   The options are those of `cosim sweep` except --fmu, --shard, --jobs and --out, which this
#   script sets: the workers are the task's CPUs (--cpus-per-task). `--isolate [--call-timeout
#   S]` runs each set's FMU in a child process inside the task: a crash fails that set only.
#   $COSIM names the cosim binary (default: `cosim` on the PATH).
#
# The array indices are the shard numbers K, 1-based as in `cosim sweep --shard K/N`: submit
# --array=1-N, not 0-(N-1). A task writes its files only when all its sets are done, each file
# atomically, so a cancelled or failed task leaves no partial table; rerunning it replaces an
# earlier run's files. submit.sh submits the array and the merge job that waits for it.
set -euo pipefail

die() {
    echo "sweep-task: $*" >&2
    exit 2
}

(($# >= 3)) || die "usage: sbatch --array=1-N sweep-task.sbatch N OUT FMU [cosim sweep options ...]"
shards=$1 out=$2 fmu=$3
shift 3
cosim=${COSIM:-cosim}
[[ $shards =~ ^[1-9][0-9]*$ ]] || die "N = '$shards' is not a positive whole number"
k=${SLURM_ARRAY_TASK_ID:-}
[[ -n $k ]] || die "SLURM_ARRAY_TASK_ID is not set: submit this script as a job array (sbatch --array=1-$shards ...)"
((k >= 1 && k <= shards)) ||
    die "array task $k is not a shard of 1..$shards: submit --array=1-$shards (shards are numbered from 1)"
[[ -f $fmu ]] || die "FMU $fmu does not exist on $(hostname)"
command -v "$cosim" >/dev/null || die "cosim binary '$cosim' not found on $(hostname) (set COSIM)"

dir=$out/shard-$k-of-$shards
echo "sweep-task: job ${SLURM_ARRAY_JOB_ID:-?}_$k on $(hostname), shard $k/$shards into $dir, ${SLURM_CPUS_PER_TASK:-1} workers" >&2
exec "$cosim" sweep --fmu "$fmu" --shard "$k/$shards" --jobs "${SLURM_CPUS_PER_TASK:-1}" --out "$dir" "$@"
