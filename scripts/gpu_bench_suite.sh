#!/usr/bin/env bash
# The whole GPU benchmark of docs/benchmarks.md, in one device call (about 8 minutes on an H100 with a
# cold kernel cache): the GPU-only tests (graphed PPO update, capture recovery, env-step re-capture),
# a kernel profile of the env step, (a)/(b)/(c) at 1024, 4096 and 8192 worlds, and two switches that
# price single changes at 4096 worlds (the second also shows any host sync that breaks the PPO capture).
set -uo pipefail
export PYTHONPATH=/tmp/site:$PWD PYTHONUNBUFFERED=1 GIT_PYTHON_REFRESH=quiet
OUT=${OUT:-/tmp/out}; mkdir -p "$OUT"
timeout 200 python3 -m pytest -q -rxX tests/test_fast_ppo.py tests/test_cuda_graphs.py 2>&1 | tail -12
timeout 200 bash scripts/gpu_bench.sh "[4096]" env profile profile=true | grep -v "^\[umv" | tail -32
timeout 300 bash scripts/gpu_bench.sh "[1024,4096,8192]" all all eager=false | tail -6
timeout 60 bash scripts/gpu_bench.sh "[4096]" env set_const sim.recompute_inertial_constants=true | tail -1
timeout 80 bash scripts/gpu_bench.sh "[4096]" ppo graphed_update agent.algorithm.cuda_graph_update=true 2>&1 | grep -i "warn\|sync\|graph\|^|" | tail -12
