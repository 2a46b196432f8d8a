#!/usr/bin/env bash
# GPU benchmark (run on the device machine from the repo root, after the wheels are installed in /tmp/site).
# Usage: scripts/gpu_bench.sh <num_envs list> <mode> <tag> [bench options or config overrides...]
# Writes $OUT/bench_<tag>.json and appends to $OUT/bench.log.
set -uo pipefail
export PYTHONPATH=/tmp/site:$PWD PYTHONUNBUFFERED=1 GIT_PYTHON_REFRESH=quiet
OUT=${OUT:-/tmp/out}; mkdir -p "$OUT"
envs=${1:-[1024,4096,8192]}; mode=${2:-all}; tag=${3:-$mode}; shift 3 || shift $#
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee -a "$OUT/bench.log"
python3 -m umv_lab.cli.main bench "$mode" sim.device=cuda "num_envs=$envs" steps=200 iterations=5 \
  "out=$OUT/bench_$tag.json" "$@" 2>&1 | grep -v "^Warning\|^ \{4,\}\|Evaluated static\|MLPModel\|Sequential\|Linear\|ELU\|^)" \
  | tee -a "$OUT/bench.log"
