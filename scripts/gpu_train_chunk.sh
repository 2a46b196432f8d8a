#!/usr/bin/env bash
# One resumable training chunk on the device machine (stops itself before the 10-minute call limit).
# Usage: scripts/gpu_train_chunk.sh <seconds> <task> [resume_dir] [overrides...]
# The run lives in /tmp/runs/<task>/<time>; its config, latest checkpoint and events are copied to $OUT.
set -uo pipefail
export PYTHONPATH=/tmp/site:$PWD PYTHONUNBUFFERED=1 GIT_PYTHON_REFRESH=quiet
OUT=${OUT:-/tmp/out}; mkdir -p "$OUT"
secs=$1; task=$2; resume=${3:-}; shift 3 || shift $#
if [ -n "$resume" ] && [ "$resume" != "-" ]; then
  args=("resume=$resume" "$@")
else
  args=("task=$task" "sim.device=cuda" "run.logdir=/tmp/runs" "$@")
fi
timeout -s INT "$secs" python3 -m umv_lab.cli.main train "${args[@]}" > "$OUT/train.log" 2>&1
echo "train exit code $?" | tee -a "$OUT/train.log"
run=$(ls -td /tmp/runs/"$task"/*/ | head -1)
echo "run dir: $run" | tee -a "$OUT/train.log"
cp "$run/config.yaml" "$OUT/"
last=$(ls "$run"/model_*.pt | sort -t_ -k2 -n | tail -1); cp "$last" "$OUT/"
tar czf "$OUT/events.tgz" -C "$run" $(cd "$run" && ls events.out.tfevents.*)
grep -E "Learning iteration|Steps per second|Mean reward|error_lin|error_yaw|Collection time|Learning time" "$OUT/train.log" | tail -16
