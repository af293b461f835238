#!/usr/bin/env bash
# An auto-tune on Slurm: this job is the driver; each generation's candidates run as job steps
# (one `srun` per candidate, `biped tune eval`), told back with `biped tune tell`. The state file
# makes it resumable: resubmit the same command after a failure and it goes on from the last
# generation told (the candidates asked are asked again, identically).
#
#   sbatch --ntasks=16 deploy/slurm/tune.sbatch DIR -- --preset paper --free kv,h1 \
#       --objective reach --budget 400 --seed 1
#
# DIR ends with evaluations.jsonl, best.json and convergence.png, byte for byte those of
# `biped tune … --out DIR` in one process. BIPED=/path/to/biped if it is not on the nodes' PATH.
#SBATCH --job-name=biped-tune
#SBATCH --cpus-per-task=1
#SBATCH --output=biped-tune-%j.log
set -euo pipefail
BIPED=${BIPED:-biped}
out=${1:?usage: tune.sbatch DIR -- TUNE_FLAGS...}
shift
[ "${1:-}" = "--" ] && shift
state="$out/state.json"
mkdir -p "$out/tasks"
if [ ! -f "$state" ]; then
  "$BIPED" tune init "$@" --state "$state" --out "$out"
fi
while :; do
  asked=$("$BIPED" tune ask --state "$state" --tasks "$out/tasks")
  case "$asked" in *'"done":true'*) break ;; esac
  evals=()
  for t in $(printf '%s' "$asked" | grep -o 'task-[0-9]*\.json'); do
    srun --exclusive --ntasks=1 --cpus-per-task=1 \
      "$BIPED" tune eval --task "$out/tasks/$t" > "$out/tasks/$t.eval" &
    evals+=("$out/tasks/$t.eval")
  done
  wait
  "$BIPED" tune tell --state "$state" --out "$out" "${evals[@]}"
  rm -f "$out"/tasks/task-*.json "$out"/tasks/task-*.json.eval
done
echo "tune done: $out/best.json"
