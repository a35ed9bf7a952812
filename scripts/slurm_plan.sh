#!/usr/bin/env bash
# Runs the lines of an llctrack experiment plan (llctrack experiment --plan
# PLAN) as a Slurm job array, one line per array task:
#   sbatch --array=1-"$(wc -l < PLAN)" scripts/slurm_plan.sh PLAN
# (append %N to the range to run at most N tasks at once). Each task gives its
# track --cpus-per-task threads. The plan's paths are absolute: the nodes
# need the experiment folder, the model and the llctrack binary at the same
# paths (a shared file system). When the array is done, rerun the experiment
# command without --plan to collect the results (and run what failed).
# Exit status: the line's (0 done, 1 the run failed: its failed.json says
# why), 2 for a task without a line.
#SBATCH --job-name=llctrack-plan
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --output=llctrack-plan-%A_%a.log
set -euo pipefail
plan=${1:?usage: sbatch --array=1-N slurm_plan.sh PLAN}
task=${SLURM_ARRAY_TASK_ID:?slurm_plan.sh: not a Slurm array task (SLURM_ARRAY_TASK_ID unset)}
line=""
[[ $task =~ ^[1-9][0-9]*$ ]] && line=$(sed -n "${task}p" "$plan")
if [ -z "$line" ]; then
  echo "slurm_plan.sh: $plan has no line $task" >&2
  exit 2
fi
export LLCTRACK_THREADS=${SLURM_CPUS_PER_TASK:-1}
exec bash -c "$line"
