#!/usr/bin/env bash
# Turn what scripts/gpu_train_chunk.sh brought back ($OUT/<task>/: config.yaml, model_<it>.pt, events.tgz,
# train.log) into a run directory that umv eval / export / play / train resume=... accept.
# Usage: scripts/import_gpu_run.sh <fetched dir>/<task> logs/<task>/<name>
set -euo pipefail
src=$1; dest=$2
mkdir -p "$dest"
cp "$src"/config.yaml "$src"/model_*.pt "$src"/train.log "$dest"/
tar xzf "$src"/events.tgz -C "$dest"
ls "$dest"
