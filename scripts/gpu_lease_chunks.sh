#!/usr/bin/env bash
# The training call of a device lease: install the staged site (.ds3, after three calls that copied .ds0-.ds2 to
# /tmp/dw), then resume the kept checkpoints side by side on one GPU, each a scripts/gpu_train_chunk.sh chunk of
# S seconds, and bundle each chunk's results into $OUT/<name>.tgz (at most 8 files come back: 8 chunks here).
# Usage (device call with carry [".ds3"]): S=470 bash scripts/gpu_lease_chunks.sh
# Import each one here: scripts/import_gpu_run.sh <files_at>/<name>.tgz logs/gpu<N>/<name>
# Called again on the same warm machine (carry nothing), it skips the install and the seeding and goes on from the
# runs under /tmp/runs.
set -uo pipefail
if [ ! -d /tmp/site/warp ]; then
  bash .ds3/device-install.sh > /tmp/install.log 2>&1 || { tail -5 /tmp/install.log; exit 2; }
fi
tail -1 /tmp/install.log
export PYTHONPATH=/tmp/site:$PWD PYTHONUNBUFFERED=1 GIT_PYTHON_REFRESH=quiet CHUNK_BUNDLE=1
S=${S:-470}
C=scripts/gpu_train_chunk.sh
seed() { [ -d "/tmp/runs/$2/g0" ] || { mkdir -p "/tmp/runs/$2" && cp -r "checkpoints/$1" "/tmp/runs/$2/g0"; }; }  # <ckpt> <subdir>
seed flip_cpu_s1 flip
seed flip_cpu_s1 flip_imi/flip
seed flip_cpu_s1 flip_ent0/flip
seed jump_gpu jump
seed kip_up_gpu kip_up
seed three_point_turn_gpu turn_b/three_point_turn
seed steerable_wheelie_cpu steerable_wheelie
# the kept flip's config carries the task's leash: the height, 0.25 m, and the tilt, 1 rad (docs/imitation_tasks.md)
WARP_CACHE_PATH=/tmp/wc1 bash $C "$S" flip last sim.device=cuda env.num_envs=4096 > /tmp/c1.log 2>&1 &
WARP_CACHE_PATH=/tmp/wc8 CHUNK_NAME=flip_imi bash $C "$S" flip last sim.device=cuda env.num_envs=4096 \
  env.commands.phase.params.reference=assets/references/flip_imi2.npz > /tmp/c8.log 2>&1 &  # IMI: K-2999's own rollout (docs)
WARP_CACHE_PATH=/tmp/wc9 CHUNK_NAME=flip_ent0 bash $C "$S" flip last sim.device=cuda env.num_envs=4096 \
  agent.algorithm.entropy_coef=0.0 > /tmp/c9.log 2>&1 &  # no entropy bonus: the CPU runs' action noise grew (docs: run Q)
WARP_CACHE_PATH=/tmp/wc3 bash $C "$S" jump last > /tmp/c3.log 2>&1 &
WARP_CACHE_PATH=/tmp/wc4 bash $C "$S" kip_up last > /tmp/c4.log 2>&1 &
s1=-; [ -d /tmp/runs/jump_s1/jump ] && s1=last  # a new run in the lease's first call, then the same run
WARP_CACHE_PATH=/tmp/wc7 CHUNK_NAME=jump_s1 bash $C "$S" jump $s1 \
  "+env.actions.joints.params.scales={q_h: 1.0, q_n: 1.0}" > /tmp/c7.log 2>&1 &  # the flip's 1.0 (docs/jump_tasks.md)
WARP_CACHE_PATH=/tmp/wc5 CHUNK_NAME=turn_b bash $C "$S" three_point_turn last \
  env.rewards.neck_near_zero.weight=0.0 > /tmp/c5.log 2>&1 &
WARP_CACHE_PATH=/tmp/wc6 bash $C "$S" steerable_wheelie last sim.device=cuda env.num_envs=4096 > /tmp/c6.log 2>&1 &
wait
nvidia-smi --query-gpu=name --format=csv,noheader
cat /tmp/c?.log | grep "^\[" | grep -v "^\[umv"
ls -la "$OUT"
