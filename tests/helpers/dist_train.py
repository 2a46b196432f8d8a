"""One rank of a torchrun job for tests/test_distributed.py: train, then resume the run, dumping parameters.

``python dist_train.py <out_dir> <logdir> <iterations> <resume_iterations>`` trains the drive task
(8 envs per rank, CPU/gloo) for ``iterations``, then resumes that run (read back from its directory,
as ``umv train resume=<run dir>`` does) up to ``resume_iterations`` in the same processes (one launch:
importing and building the simulation dominate the test's time). The helper joins the process group
itself so that both phases share it: a second ``init_process_group`` after ``destroy_process_group``
in the same torchrun worker was seen to hang (probably on the first group's keys left in the agent's store).
For each phase it writes
``<out_dir>/<phase>_rank<r>.pt``: the actor/critic state when ``learn`` starts (this rank's own
initialisation, or the loaded checkpoint) and when training ends, the iterations and the run directory.
"""

from __future__ import annotations

import faulthandler
import os
import sys
from pathlib import Path
from typing import Any

import torch

import umv_lab.rl.train as train_mod
from umv_lab.config.loader import compose_task, load_run_config
from umv_lab.rl.distributed import init_process_group


def _state(runner: Any) -> dict[str, torch.Tensor]:
    """Actor and critic parameters and buffers (normaliser statistics included), copied to the CPU."""
    actor, critic = runner.alg.actor.state_dict(), runner.alg.critic.state_dict()
    state = {f"actor.{k}": v for k, v in actor.items()} | {f"critic.{k}": v for k, v in critic.items()}
    return {k: v.detach().cpu().clone() for k, v in state.items()}


def _run(cfg: dict[str, Any]) -> dict[str, Any]:
    """``train(cfg)`` with the runner it builds observed; the record of this rank."""
    record: dict[str, Any] = {}
    make_runner = train_mod.make_runner

    def observed(*args: Any, **kwargs: Any) -> Any:
        runner = make_runner(*args, **kwargs)
        learn = runner.learn

        def observed_learn(num_learning_iterations: int, init_at_random_ep_len: bool = False) -> None:
            record.update(before=_state(runner), start=runner.current_learning_iteration)
            learn(num_learning_iterations, init_at_random_ep_len=init_at_random_ep_len)

        runner.learn = observed_learn
        record["runner"] = runner
        return runner

    train_mod.make_runner = observed
    try:
        run_dir = train_mod.train(cfg)
    finally:
        train_mod.make_runner = make_runner
    runner = record.pop("runner")
    record.update(
        after=_state(runner),
        end=runner.current_learning_iteration,
        run_dir=str(run_dir),
        distributed=runner.is_distributed,
        world_size=runner.gpu_world_size,
    )
    return record


def main() -> None:
    out, logdir = Path(sys.argv[1]), sys.argv[2]
    iterations, resume_iterations = int(sys.argv[3]), int(sys.argv[4])
    rank = os.environ["RANK"]
    faulthandler.dump_traceback_later(240, exit=True)  # a hung collective ends the job instead of the test run
    init_process_group("cpu")
    cfg = compose_task("drive")
    cfg["env"]["num_envs"] = 8
    cfg["agent"].update(max_iterations=iterations, num_steps_per_env=8, num_mini_batches=2, num_learning_epochs=2)
    cfg["run"]["logdir"] = logdir
    cfg["sim"]["device"] = "cpu"
    trained = _run(cfg)
    torch.save(trained, out / f"train_rank{rank}.pt")
    resumed = _run(load_run_config([f"resume={trained['run_dir']}", f"agent.max_iterations={resume_iterations}"]))
    torch.save(resumed, out / f"resume_rank{rank}.pt")
    torch.distributed.destroy_process_group()


if __name__ == "__main__":
    main()
