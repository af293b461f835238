#!/usr/bin/env bash
# Submits a biped sweep as a Slurm job array (one task per shard) and a merge job that runs when
# every shard has succeeded.
#
#   deploy/slurm/submit.sh OUT_DIR SHARDS -- SWEEP_ARGUMENTS…
#   deploy/slurm/submit.sh /scratch/$USER/map 16 -- --preset paper \
#       --axis amp=0:0.03:16 --axis vdes=0.4:1.1:16 --duration 20
#
# SWEEP_ARGUMENTS are those of `biped sweep` without --out, --shard and --jobs (each task uses
# its --cpus-per-task). The arguments are kept one per line in OUT_DIR/sweep.args, so links with
# '&' and values with spaces pass unchanged. BIPED=/path/to/biped picks the binary (default:
# biped on the PATH of the compute nodes). OUT_DIR must be on a file system every node sees.
# Shards land in OUT_DIR/shard-I, the merged sweep in OUT_DIR/merged. A failed or preempted
# task can be resubmitted alone (sbatch --array=I …): a shard rewrites the same files.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
if [ $# -lt 3 ] || [ "$3" != "--" ]; then
  sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
fi
out=$1
shards=$2
shift 3
case "$shards" in '' | *[!0-9]* | 0)
  echo "submit.sh: SHARDS must be a whole number ≥ 1, got '$shards'" >&2
  exit 2
  ;;
esac
mkdir -p "$out"
out=$(cd "$out" && pwd)
printf '%s\n' "$@" >"$out/sweep.args"
array=$(sbatch --parsable --array="0-$((shards - 1))" \
  --export=ALL,SWEEP_OUT="$out" "$here/sweep.sbatch")
array=${array%%;*}
merge=$(sbatch --parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes \
  --export=ALL,SWEEP_OUT="$out" "$here/merge.sbatch")
echo "submitted: shards job $array (array 0-$((shards - 1))), merge job ${merge%%;*}; results in $out/merged"
