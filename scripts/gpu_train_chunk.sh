#!/usr/bin/env bash
# One resumable training chunk on the device machine (stops itself before the 10-minute call limit).
# Usage: scripts/gpu_train_chunk.sh <seconds> <task> <resume_dir|-|last> [overrides...]
#   resume_dir "-" starts a new run, "last" resumes the newest run of <task> under /tmp/runs, a path
#   (e.g. checkpoints/drive_gpu, carried with the working tree) resumes the run kept there.
# The run lives in /tmp/runs/<task>/<time>; its config, latest checkpoint, events and log go to $OUT/<task>/.
# Two chunks can run side by side on one GPU (each is bound by kernel launches); two of the same task need
# CHUNK_NAME=<name> each: runs under /tmp/runs/<name>/<task>/<time>, results in $OUT/<name>/.
# CHUNK_CHECK=1 only loads the configuration the run would train with (nothing runs, nothing is written).
# CHUNK_BUNDLE=1 packs $OUT/<name>/ into one file $OUT/<name>.tgz (a call brings back at most 8 files: 4 chunks).
set -uo pipefail
export PYTHONPATH=/tmp/site:$PWD PYTHONUNBUFFERED=1 GIT_PYTHON_REFRESH=quiet
secs=$1; task=$2; resume=${3:--}; shift 3 || shift $#
name=${CHUNK_NAME:-$task}; root=/tmp/runs${CHUNK_NAME:+/$CHUNK_NAME}
out=${OUT:-/tmp/out}/$name; mkdir -p "$out"
if [ "$resume" = "last" ]; then resume=$(ls -td "$root/$task"/*/ 2>/dev/null | head -1); fi
if [ -n "$resume" ] && [ "$resume" != "-" ]; then
  args=("resume=$resume" "$@")
else
  args=("task=$task" "sim.device=cuda" "run.logdir=$root" "$@")
fi
if [ -n "${CHUNK_CHECK:-}" ]; then  # only check that this chunk's configuration loads (gpu_lease.sh check)
  python3 -c "import sys; from umv_lab.config.loader import load_run_config; load_run_config(sys.argv[1:])" \
    "${args[@]}" "run.stop_after_s=$((secs - 15))" && echo "[$name] ok: ${args[*]}" || echo "[$name] FAILS"
  exit 0
fi
# the run stops itself (run.stop_after_s: a checkpoint at the first iteration end past it); the signal is a backstop
# (on 2026-12-25, 9 of 24 chunks stopped by `timeout -s INT` alone exited without their interrupt checkpoint)
timeout -s INT -k 30 "$((secs + 30))" python3 -m umv_lab.cli.main train "${args[@]}" "run.stop_after_s=$((secs - 15))" \
  > "$out/train.log" 2>&1
echo "train exit code $?" | tee -a "$out/train.log"
if [ -n "$resume" ] && [ "$resume" != "-" ]; then run=${resume%/}/; else run=$(ls -td "$root/$task"/*/ | head -1); fi
echo "run dir: $run" | tee -a "$out/train.log"
cp "$run/config.yaml" "$out/"
last=$(ls "$run"/model_*.pt | sort -V | tail -1); cp "$last" "$out/"
tar czf "$out/events.tgz" -C "$run" $(cd "$run" && ls events.out.tfevents.*)
grep -E "Learning iteration|Steps per second|Mean reward|Mean episode length|error_|success|terrain_level|Collection time|Learning time" \
  "$out/train.log" | tail -14 | sed "s/^/[$name] /"
if [ "${CHUNK_BUNDLE:-0}" = 1 ]; then tar czf "$out.tgz" -C "$(dirname "$out")" "$name" && rm -rf "$out"; fi
