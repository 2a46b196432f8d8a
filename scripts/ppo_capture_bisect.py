"""Find which part of FastPPO's mini-batch step breaks a CUDA-graph capture (GPU diagnostic, prints a table).

Usage (on a CUDA machine): ``python3 scripts/ppo_capture_bisect.py``. Builds FastPPO with the drive
task's agent config on random data, runs one eager update (optimizer state, lazy inits), then tries to
capture growing prefixes of the step (gather, forward, + backward, + gradient clipping, + Adam), each on torch's
default capture stream and on the current stream, with torch's current stream either the default one or
a global side stream (as ``Simulation`` sets it for Warp). Prints the first error of every failure.
"""

from __future__ import annotations

import itertools

import torch
from tensordict import TensorDict

from umv_lab.config.loader import compose_task
from umv_lab.rl.fast_ppo import FastPPO
from umv_lab.rl.graph_update import GraphedMiniBatch
from umv_lab.utils.cuda_graphs import capture, describe_failure

N, STEPS = 4096, 24


class _Env:
    num_envs, num_actions = N, 4


def _obs() -> TensorDict:
    return TensorDict({"actor": torch.randn(N, 19), "critic": torch.randn(N, 22)}, batch_size=[N]).to("cuda")


def _algorithm() -> FastPPO:
    agent = compose_task("drive")["agent"]
    agent["algorithm"]["class_name"] = "umv_lab.rl.fast_ppo:FastPPO"
    agent["algorithm"]["cuda_graph_update"] = True
    agent["multi_gpu"] = None
    alg = FastPPO.construct_algorithm(_obs(), _Env(), agent, "cuda")
    with torch.inference_mode():
        for _ in range(STEPS):
            alg.act(_obs())
            dones = (torch.rand(N, device="cuda") < 0.01).long()
            alg.process_env_step(_obs(), torch.randn(N, device="cuda"), dones, {"time_outs": dones.bool()})
        alg.compute_returns(_obs())
    alg.update()  # eager: creates the optimizer state
    with torch.inference_mode():  # refill the storage for the captures
        for _ in range(STEPS):
            alg.act(_obs())
            alg.process_env_step(_obs(), torch.randn(N, device="cuda"), torch.zeros(N, device="cuda").long(), {})
        alg.compute_returns(_obs())
    return alg


def _stage(alg: FastPPO, gathered: GraphedMiniBatch, upto: str) -> None:
    batch = gathered._batch()  # the mini-batch gather of the graphed update
    if upto == "gather":
        return
    alg._update_action_distribution(batch.observations)  # as FastPPO.train_mini_batch
    log_prob = alg.actor.get_output_log_prob(batch.actions)
    values = alg.critic(batch.observations)
    loss = (log_prob.mean() + values.square().mean()) - alg.actor.output_entropy.mean()
    if upto == "forward":
        return
    loss.backward()
    if upto == "backward":
        return
    torch.nn.utils.clip_grad_norm_(alg.actor.parameters(), alg.max_grad_norm)
    torch.nn.utils.clip_grad_norm_(alg.critic.parameters(), alg.max_grad_norm)
    if upto == "clip":
        return
    alg.optimizer.step()
    if upto == "adam":
        return
    alg.optimizer.zero_grad()
    alg.train_mini_batch(batch, adaptive=True)  # "full": FastPPO's own step


def main() -> None:
    for global_side_stream in (False, True):
        if global_side_stream:
            torch.cuda.set_stream(torch.cuda.Stream())
        alg = _algorithm()
        gathered = GraphedMiniBatch(alg)
        gathered.idx = torch.randperm(N * STEPS, device="cuda")[: N * STEPS // alg.num_mini_batches]
        stages = ("gather", "forward", "backward", "clip", "adam", "full")
        for upto, own_stream in itertools.product(stages, (False, True)):
            alg.optimizer.zero_grad(set_to_none=True)
            graph = torch.cuda.CUDAGraph()
            stream = torch.cuda.current_stream() if own_stream else None
            try:
                with capture(graph, stream=stream):
                    _stage(alg, gathered, upto)
                graph.replay()
                torch.cuda.synchronize()
                result = "ok"
            except Exception as e:  # report and go on: this is a bisect
                result = describe_failure(e)
            where = "current stream" if own_stream else "capture stream"
            print(f"global side stream {global_side_stream!s:5} | {upto:8} | {where:14} | {result}", flush=True)


if __name__ == "__main__":
    main()
