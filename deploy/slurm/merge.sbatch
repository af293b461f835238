#!/usr/bin/env bash
# Merges the shards of a biped sweep once every array task succeeded (submit.sh makes this job
# depend on the array with afterok). Refuses shards of another sweep or a missing shard.
#SBATCH --job-name=biped-sweep-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=00:30:00
#SBATCH --output=biped-sweep-merge-%j.out
set -euo pipefail
: "${SWEEP_OUT:?set SWEEP_OUT (submit.sh does)}"
exec "${BIPED:-biped}" sweep merge --out "$SWEEP_OUT/merged" "$SWEEP_OUT"/shard-*
