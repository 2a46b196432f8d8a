"""Loading a trained policy with the configuration it was trained with."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch
import yaml

from umv_lab.config.loader import apply_overrides
from umv_lab.errors import ConfigError
from umv_lab.rl.checkpoints import load_checkpoint, resolve_checkpoint, run_dir_of


def run_config_of(checkpoint: Path) -> dict[str, Any]:
    """The resolved configuration saved beside ``checkpoint``."""
    path = run_dir_of(checkpoint) / "config.yaml"
    if not path.is_file():
        raise ConfigError(f"no config.yaml beside checkpoint '{checkpoint}': is it inside a run directory?")
    with open(path) as f:
        return yaml.safe_load(f)


def load_trained(checkpoint: str | Path, overrides: list[str], log: bool = False) -> tuple[dict, Any, Any]:
    """``(cfg, env, actor)`` for a checkpoint; ``overrides`` apply to the saved configuration.

    ``checkpoint="untrained:<task>"`` gives a freshly initialised (untrained) actor of ``task``: the
    baseline an evaluation compares against.
    """
    from umv_lab.config.loader import compose_task
    from umv_lab.envs.factory import make_env
    from umv_lab.rl.train import make_runner, seed_everything

    text = str(checkpoint)
    if text.startswith("untrained:"):
        cfg = compose_task(text.split(":", 1)[1])
        loaded = None
    else:
        ckpt = resolve_checkpoint(text)
        cfg = run_config_of(ckpt)
        loaded = load_checkpoint(ckpt)  # before the env is built: a bad file costs nothing
    cfg["run"].pop("resume_dir", None)
    apply_overrides(cfg, overrides)
    seed_everything(int(cfg["agent"].get("seed", 0)))
    env = make_env(cfg, log=log)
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
