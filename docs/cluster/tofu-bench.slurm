#!/usr/bin/env bash
# A tofu benchmark as a Slurm job array: one shard of the pairs per array task, then one merge.
#
#   sbatch --array=0-15 docs/cluster/tofu-bench.slurm          # 16 shards
#   sbatch --dependency=afterok:<array job id> --wrap \
#     'tofu bench merge runs/faust/shard-* -o runs/faust/all'   # when every shard is done
#
# Every task reads the same pairs file, so every task computes the same split (--shard I/N).
# A preempted or failed task is requeued and --resume continues from its journal; the bases are
# cached in a shared folder keyed by the meshes' content, so shards sharing shapes compute each
# basis once. Set TOFU_DATA to the folder holding faust/ (see the README's "Data").
#SBATCH --job-name=tofu-bench
#SBATCH --cpus-per-task=4
#SBATCH --mem=8G
#SBATCH --time=02:00:00
#SBATCH --requeue
#SBATCH --output=runs/faust/logs/%A_%a.out
set -euo pipefail

: "${TOFU_DATA:?set TOFU_DATA to the data folder}"
: "${SLURM_ARRAY_TASK_ID:?submit with sbatch --array=0-(N-1)}"
count="${SLURM_ARRAY_TASK_COUNT:-$(( SLURM_ARRAY_TASK_MAX + 1 ))}"
out="runs/faust/shard-${SLURM_ARRAY_TASK_ID}"
mkdir -p runs/faust/logs

tofu bench \
  --data "$TOFU_DATA/faust" \
  --pairs "$TOFU_DATA/faust/pairs_100.txt" \
  --methods init,icp,zoomout \
  --shard "${SLURM_ARRAY_TASK_ID}/${count}" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --cache runs/faust/cache \
  --resume \
  -o "$out"
