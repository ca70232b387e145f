#!/bin/sh
# study_slurm.sbatch - one shard of a study per Slurm array task (docs/study.md):
#   VCOIL=vcoil N=4 OUT=DIR DESIGN=D ARGS="..." sbatch --array=0-3 --export=ALL study_slurm.sbatch
# (the settings through the environment: --export=A=x,B=y would split ARGS on its commas)
# then, when the array has finished (sbatch --dependency=afterok:JOBID, or by hand):
#   vcoil study merge DIR/shard0 ... DIR/shard$((N-1)) -o DIR
# ARGS is split on blanks, so write the distributions without spaces:
#   ARGS="--tolerances keyboard_tolerances.ini --samples 1000"
#SBATCH --job-name=vcoil-study
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=vcoil-study-%A_%a.log
set -e
K=${SLURM_ARRAY_TASK_ID:?run with sbatch --array}
# shellcheck disable=SC2086
exec "${VCOIL:-vcoil}" study "$DESIGN" $ARGS --shard "$K/$N" -o "$OUT/shard$K"
