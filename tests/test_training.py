"""Smoke-train every registered task for 2 PPO iterations on the CPU, and resume one of them."""

from __future__ import annotations

import math

import pytest
import torch
import yaml

from umv_lab.config.loader import available_tasks, compose_task, load_run_config
from umv_lab.errors import ConfigError
from umv_lab.rl.checkpoints import checkpoints
from umv_lab.rl.train import train


def _scalars(run_dir) -> dict[str, list[tuple[int, float]]]:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    acc = EventAccumulator(str(run_dir))
    acc.Reload()
    return {tag: [(e.step, e.value) for e in acc.Scalars(tag)] for tag in acc.Tags()["scalars"]}


def _small(task: str, logdir, iterations: int) -> dict:
    cfg = compose_task(task)
    cfg["env"]["num_envs"] = 16
    cfg["agent"]["max_iterations"] = iterations
    cfg["agent"]["num_steps_per_env"] = 8
    cfg["run"]["logdir"] = str(logdir)
    return cfg


@pytest.mark.parametrize("task", available_tasks())
def test_every_task_smoke_trains(task, tmp_path):
    run_dir = train(_small(task, tmp_path, iterations=2))
    assert [p.name for p in checkpoints(run_dir)][-1] == "model_1.pt"
    scalars = _scalars(run_dir)
    losses = {k: v for k, v in scalars.items() if k.startswith("Loss/")}
    assert {"Loss/value", "Loss/surrogate"} <= set(losses)
    for tag, values in losses.items():
        assert len(values) == 2 and all(math.isfinite(v) for _, v in values), tag
    saved = yaml.safe_load((run_dir / "config.yaml").read_text())
    assert saved["task"] == task and saved["env"]["num_envs"] == 16
    if "ring_world" in saved["env"]["events"]:  # terrain tasks: the checkpoint keeps the curriculum levels
        infos = torch.load(run_dir / "model_1.pt", weights_only=True)["infos"]
        assert infos["task_state"]["ring_world"]["level"].shape == (16,)


def test_resume_continues_the_same_run(tmp_path):
    run_dir = train(_small("drive", tmp_path, iterations=2))
    cfg = load_run_config([f"resume={run_dir}", "agent.max_iterations=4"])
    assert train(cfg) == run_dir
    assert [p.name for p in checkpoints(run_dir)][-1] == "model_3.pt"
    steps = sorted({s for s, _ in _scalars(run_dir)["Loss/value"]})
    assert steps == [0, 1, 2, 3], "the resumed run continues at iteration 2, not from 0"


def test_a_resumed_run_may_add_a_critic_term(tmp_path):
    run_dir = train(_small("drive", tmp_path, iterations=2))
    before = torch.load(run_dir / "model_1.pt", weights_only=True)
    width = before["critic_state_dict"]["mlp.0.weight"].shape[1]
    added = "+env.observations.critic.terms.height={func: base_height}"
    assert train(load_run_config([f"resume={run_dir}", "agent.max_iterations=3", added])) == run_dir
    after = torch.load(run_dir / "model_2.pt", weights_only=True)
    assert after["critic_state_dict"]["mlp.0.weight"].shape[1] == width + 1
    assert after["infos"]["model_inputs"]["critic"][-1] == ["height", 1]
    assert after["actor_state_dict"]["mlp.0.weight"].shape == before["actor_state_dict"]["mlp.0.weight"].shape
    assert train(load_run_config([f"resume={run_dir}", "agent.max_iterations=4"])) == run_dir  # its config has it now
    assert [p.name for p in checkpoints(run_dir)][-1] == "model_3.pt"


def test_a_wall_clock_limit_ends_the_run_with_a_checkpoint(tmp_path):
    """``run.stop_after_s`` stops at the first iteration end past the limit, saves it, returns normally, and is
    not written into the run's config (a later resume has no limit unless given one again)."""
    cfg = _small("drive", tmp_path, iterations=50)
    cfg["run"]["stop_after_s"] = 1e-6
    run_dir = train(cfg)
    assert [p.name for p in checkpoints(run_dir)] == ["model_0.pt"]
    assert "stop_after_s" not in yaml.safe_load((run_dir / "config.yaml").read_text())["run"]
    for bad in (0, -5, "soon"):
        with pytest.raises(ConfigError, match=r"run\.stop_after_s must be a positive number"):
            train(load_run_config([f"resume={run_dir}", f"run.stop_after_s={bad}"]))
    # a resumed run takes the limit too (its saved config has no such key: the chunk scripts resume this way)
    assert train(load_run_config([f"resume={run_dir}", "run.stop_after_s=1e-6"])) == run_dir
    assert [p.name for p in checkpoints(run_dir)] == ["model_0.pt", "model_1.pt"]
