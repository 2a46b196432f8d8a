#!/usr/bin/env bash
# Turn what scripts/gpu_train_chunk.sh brought back ($OUT/<task>/: config.yaml, model_<it>.pt, events.tgz,
# train.log) into a run directory that umv eval / export / play / train resume=... accept.
# Usage: scripts/import_gpu_run.sh <fetched dir>/<task>[.tgz] logs/<task>/<name>   (.tgz: a CHUNK_BUNDLE=1 chunk)
set -euo pipefail
src=$1; dest=$2
if [[ "$src" == *.tgz ]]; then
  tmp=$(mktemp -d); tar xzf "$src" -C "$tmp"; src=$tmp/$(basename "$src" .tgz)
fi
mkdir -p "$dest"
cp "$src"/config.yaml "$src"/model_*.pt "$src"/train.log "$dest"/
tar xzf "$src"/events.tgz -C "$dest"
ls "$dest"
