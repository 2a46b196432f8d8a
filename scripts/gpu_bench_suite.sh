#!/usr/bin/env bash
# The GPU benchmark of docs/benchmarks.md in parts that each fit one device call (run from the repo root
# after the wheels are installed in /tmp/site):
#   scripts/gpu_bench_suite.sh probe     Triton present?, the PPO-capture bisect, (a), (b), (c) at 4096
#                                        worlds with the section profile and the physics from the env's
#                                        states, PPO with the graphed update
#   scripts/gpu_bench_suite.sh eager     the profile with env.compile=false
#   scripts/gpu_bench_suite.sh table     (a), (b), (c) at 1024, 4096 and 8192 worlds
#   scripts/gpu_bench_suite.sh tyres     (b) of drive and jump at 4096 worlds for each tyre shape (docs/benchmarks.md)
#   scripts/gpu_bench_suite.sh tests     the GPU-only tests (CUDA graphs, graphed PPO update, sync-free rollout)
#   scripts/gpu_bench_suite.sh lease     probe, tests and table in one call (about 7 minutes); the table uses the
#                                        graphed PPO update if the probe's run of it captured
set -uo pipefail
export PYTHONPATH=/tmp/site:$PWD PYTHONUNBUFFERED=1 GIT_PYTHON_REFRESH=quiet
OUT=${OUT:-/tmp/out}; mkdir -p "$OUT"
quiet() { grep -v "^\[umv\|^Warning\|^ \{4,\}\|Evaluated static\|MLPModel\|Sequential\|Linear\|ELU\|^)"; }
case "${1:-probe}" in
  probe)
    python3 -c "import torch, triton; print('torch', torch.__version__, 'triton', triton.__version__)" 2>&1 | tail -1
    timeout 90 python3 scripts/ppo_capture_bisect.py 2>&1 | grep "|\|Error" | tail -26
    timeout 300 bash scripts/gpu_bench.sh "[4096]" all probe eager=false profile=true env_states=true > "$OUT/probe.log" 2>&1
    grep "^The env\|^| \|^|---\|^{\|^env-steps\|capture" "$OUT/probe.log"
    if ! grep -q "^| 4096 |" "$OUT/probe.log"; then  # compiled managers failed: say why, measure without
      grep -m3 "Error\|error:" "$OUT/probe.log"
      timeout 200 bash scripts/gpu_bench.sh "[4096]" all probe_eager eager=false env.compile=false 2>&1 | quiet | tail -4
    fi
    timeout 100 bash scripts/gpu_bench.sh "[4096]" ppo graphed agent.algorithm.cuda_graph_update=true 2>&1 | grep "^{\|capture"
    ;;
  eager)
    timeout 300 bash scripts/gpu_bench.sh "[4096]" env eager_managers profile=true env.compile=false 2>&1 | quiet | tail -16
    ;;
  table)
    timeout 500 bash scripts/gpu_bench.sh "[1024,4096,8192]" all table eager=false "${@:2}" 2>&1 | quiet | tail -8
    ;;
  tyres)
    for task in drive jump; do
      for tyre in "sim.tyre_shape=mesh" "sim.tyre_shape=cylinder" "sim.tyre_shape=capsules sim.nconmax=160 sim.njmax=192"; do
        tag=${task}_$(echo "$tyre" | cut -d' ' -f1 | cut -d= -f2)
        timeout 150 bash scripts/gpu_bench.sh "[4096]" env "tyre_$tag" "task=$task" $tyre 2>&1 | grep "^| 4096" | sed "s/^/$tag /"
      done
    done
    ;;
  lease)
    bash "$0" probe
    bash "$0" tests > "$OUT/tests.log" 2>&1; tail -6 "$OUT/tests.log"
    graphed=false
    if [ -f "$OUT/bench_graphed.json" ] && ! grep -q "PPO update failed" "$OUT/bench.log"; then graphed=true; fi
    echo "table with agent.algorithm.cuda_graph_update=$graphed"
    bash "$0" table "agent.algorithm.cuda_graph_update=$graphed"
    ;;
  tests)
    timeout 500 python3 -m pytest -q -rxX tests/test_fast_ppo.py tests/test_cuda_graphs.py tests/test_gpu_rollout.py 2>&1 | tail -12
    ;;
esac
