#!/bin/bash
#SBATCH --job-name=cosim-sweep-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:10:00
#
# Joins the N shards that sweep-task.sbatch wrote under OUT into OUT/merged (sweep.csv,
# sweep.json, sweep.png), with `cosim sweep-merge`, which checks that the shards are of one
# sweep (spec hash), complete and disjoint. Run it after the array:
#
# usage: sbatch --dependency=afterok:ARRAY_JOB_ID sweep-merge.sbatch N OUT
#
#   $COSIM names the cosim binary (default: `cosim` on the PATH).
set -euo pipefail

die() {
    echo "sweep-merge: $*" >&2
    exit 2
}

(($# == 2)) || die "usage: sbatch --dependency=afterok:ARRAY_JOB_ID sweep-merge.sbatch N OUT"
shards=$1 out=$2
cosim=${COSIM:-cosim}
[[ $shards =~ ^[1-9][0-9]*$ ]] || die "N = '$shards' is not a positive whole number"
command -v "$cosim" >/dev/null || die "cosim binary '$cosim' not found on $(hostname) (set COSIM)"

dirs=()
for ((k = 1; k <= shards; k++)); do
    dirs+=("$out/shard-$k-of-$shards")
done
exec "$cosim" sweep-merge "${dirs[@]}" --out "$out/merged"
