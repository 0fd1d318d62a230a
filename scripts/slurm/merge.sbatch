#!/usr/bin/env bash
# Joins the shards of a pitchroll experiment into one result, as a Slurm batch job.
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID scripts/slurm/merge.sbatch OUT_PREFIX PARTS_DIR
#
# Runs `pitchroll merge --out OUT_PREFIX PARTS_DIR`, which reads the shards that
# scripts/slurm/shards.sbatch wrote into PARTS_DIR and writes OUT_PREFIX.csv, .png and .rrd.
# scripts/slurm/submit.sh submits it for you, after the array.
#
# The binary is $PITCHROLL if set, else `pitchroll` on PATH (sbatch passes the environment
# on). The #SBATCH lines are defaults; options given to sbatch override them.
#SBATCH --job-name=pitchroll-merge
#SBATCH --output=slurm-%j.out
set -euo pipefail

if [ "$#" -ne 2 ]; then
  echo "merge.sbatch: usage: sbatch merge.sbatch OUT_PREFIX PARTS_DIR" >&2
  exit 2
fi

echo "merge.sbatch: job ${SLURM_JOB_ID:-?} on $(hostname): merging $2 into $1" >&2
exec "${PITCHROLL:-pitchroll}" merge --out "$1" "$2"
