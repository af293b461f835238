#!/usr/bin/env bash
# One shard of a biped sweep, as one task of a Slurm job array (submitted by submit.sh).
# `biped sweep` reads the shard from SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_MIN and
# SLURM_ARRAY_TASK_COUNT; the sweep's arguments come from $SWEEP_OUT/sweep.args.
#SBATCH --job-name=biped-sweep
#SBATCH --cpus-per-task=4
#SBATCH --mem-per-cpu=256M
#SBATCH --time=02:00:00
#SBATCH --output=biped-sweep-%A_%a.out
set -euo pipefail
: "${SWEEP_OUT:?set SWEEP_OUT (submit.sh does)}"
mapfile -t args <"$SWEEP_OUT/sweep.args"
exec "${BIPED:-biped}" sweep "${args[@]}" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --out "$SWEEP_OUT/shard-$SLURM_ARRAY_TASK_ID"
