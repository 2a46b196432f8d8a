"""Loading a trained policy with the configuration it was trained with."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch

from umv_lab.errors import ConfigError
from umv_lab.rl.checkpoints import load_checkpoint, resolve_checkpoint, run_dir_of


def run_config_of(checkpoint: Path) -> dict[str, Any]:
    """The resolved configuration saved beside ``checkpoint``."""
    path = run_dir_of(checkpoint) / "config.yaml"
    if not path.is_file():
        raise ConfigError(f"no config.yaml beside checkpoint '{checkpoint}': is it inside a run directory?")
    from umv_lab.config.loader import read_run_config

    return read_run_config(path)


def checkpoint_config(checkpoint: str | Path) -> tuple[dict[str, Any], Path | None]:
    """The run configuration of ``checkpoint`` (a run directory or a ``model_<it>.pt``) and its file; for
    ``untrained:<task>`` (a task name or YAML file) the task's configuration and no file."""
    from umv_lab.config.loader import compose_task

    text = str(checkpoint)
    if text.startswith("untrained:"):
        return compose_task(text.split(":", 1)[1]), None
    ckpt = resolve_checkpoint(text)
    return run_config_of(ckpt), ckpt


def load_trained(checkpoint: str | Path, overrides: list[str], log: bool = False) -> tuple[dict, Any, Any]:
    """``(cfg, env, actor)`` for a checkpoint; ``overrides`` apply to the saved configuration.

    ``checkpoint="untrained:<task>"`` gives a freshly initialised (untrained) actor of ``task``: the
    baseline an evaluation compares against.
    """
    from umv_lab.envs.factory import build_env
    from umv_lab.rl.train import make_runner

    cfg, ckpt = checkpoint_config(checkpoint)
    loaded = load_checkpoint(ckpt) if ckpt is not None else None  # before the env is built: a bad file costs nothing
    env = build_env(cfg, overrides, log=log)
    runner = make_runner(env, cfg, log_dir=None)
    if loaded is not None:
        runner.restore(loaded)
    actor = runner.alg.get_policy()
    actor.eval()
    return cfg, env, actor


@torch.no_grad()
def act(actor: Any, obs: dict[str, torch.Tensor], num_envs: int) -> torch.Tensor:
    """Deterministic action of an rsl-rl actor on the env's observation groups."""
    from tensordict import TensorDict

    return actor(TensorDict(obs, batch_size=[num_envs]))
