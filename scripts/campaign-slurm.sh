#!/bin/bash
# The paper's study as a Slurm job array: each task runs one slice of the campaign's runs into its own folder.
#
#   sbatch --array=1-20 scripts/campaign-slurm.sh
#   # when every task has finished:
#   target/release/cwi merge --out study study-slice-*
#
# The merged plan.json, runs.csv and summary.json are those of one unsharded run, byte for byte: every run's
# result depends only on its speed and seed, never on the task or thread that ran it. Edit the study below.
#SBATCH --job-name=cwi-campaign
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --output=cwi-campaign-%A_%a.log
set -euo pipefail

CWI=${CWI:-target/release/cwi}
K=${SLURM_ARRAY_TASK_ID:?submit with sbatch --array=1-N}
N=${SLURM_ARRAY_TASK_COUNT:?submit with sbatch --array=1-N}

"$CWI" campaign --catenary china350 --pantograph dsa380 --psd song2020 \
  --speeds 300,330,350,370 --samples 500 --seed 1 \
  --threads "${SLURM_CPUS_PER_TASK:-1}" --shard "$K/$N" --out "study-slice-$K"
