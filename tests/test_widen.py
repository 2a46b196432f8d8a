"""Resuming with added observation terms: the widened checkpoint computes what it did, and bad changes are refused."""

from __future__ import annotations

from types import SimpleNamespace

import pytest
import torch
from tensordict import TensorDict

from umv_lab.errors import ConfigError
from umv_lab.managers.observation_manager import group_term_names
from umv_lab.rl.widen import MODEL_INPUTS, model_inputs, widen_checkpoint

OLD = {"actor": [("a", 3), ("b", 2)], "critic": [("a", 3), ("b", 2), ("v", 3)]}
NEW = {"actor": [("a", 3), ("b", 2)], "critic": [("a", 3), ("e", 4), ("b", 2), ("v", 3)]}  # e inserted


def _alg(layout: dict[str, list[tuple[str, int]]], seed: int) -> SimpleNamespace:
    from rsl_rl.models import MLPModel

    torch.manual_seed(seed)
    obs = TensorDict({g: torch.zeros(4, sum(w for _, w in t)) for g, t in layout.items()}, batch_size=[4])
    groups = {"actor": ["actor"], "critic": ["critic"]}
    dist = {"class_name": "GaussianDistribution", "init_std": 1.0, "std_type": "scalar"}
    actor = MLPModel(obs, groups, "actor", 2, [16, 8], obs_normalization=True, distribution_cfg=dist)
    critic = MLPModel(obs, groups, "critic", 1, [16, 8], obs_normalization=True)
    optimizer = torch.optim.Adam([*actor.parameters(), *critic.parameters()], lr=1e-3)
    return SimpleNamespace(_raw_actor=actor, _raw_critic=critic, optimizer=optimizer)


def _trained_checkpoint(layout: dict[str, list[tuple[str, int]]]) -> tuple[dict, SimpleNamespace]:
    """A checkpoint of models whose normalisers and weights moved away from their start (one Adam step)."""
    alg = _alg(layout, seed=0)
    obs = TensorDict({g: torch.randn(64, sum(w for _, w in t)) * 3 + 1 for g, t in layout.items()}, batch_size=[64])
    alg._raw_actor.update_normalization(obs)
    alg._raw_critic.update_normalization(obs)
    loss = alg._raw_critic(obs).square().mean() + alg._raw_actor(obs).square().mean()
    loss.backward()
    alg.optimizer.step()
    loaded = {
        "actor_state_dict": alg._raw_actor.state_dict(),
        "critic_state_dict": alg._raw_critic.state_dict(),
        "optimizer_state_dict": alg.optimizer.state_dict(),
        "infos": {MODEL_INPUTS: model_inputs(alg, layout)},
    }
    return loaded, alg


def test_a_widened_critic_computes_what_it_did_and_the_new_term_starts_at_zero_weight():
    loaded, old = _trained_checkpoint(OLD)
    new = _alg(NEW, seed=1)
    notes = widen_checkpoint(loaded, new, None, NEW)
    assert notes == ["critic 8 -> 12 inputs (added, starting at zero weight: e)"]
    new._raw_actor.load_state_dict(loaded["actor_state_dict"])
    new._raw_critic.load_state_dict(loaded["critic_state_dict"])
    new.optimizer.load_state_dict(loaded["optimizer_state_dict"])
    x = torch.randn(32, 8)
    e = torch.randn(32, 4) * 5  # whatever the new term reads, the value is the old one
    wide = torch.cat((x[:, :3], e, x[:, 3:]), 1)
    before = old._raw_critic(TensorDict({"critic": x}, batch_size=[32]))
    after = new._raw_critic(TensorDict({"critic": wide}, batch_size=[32]))
    torch.testing.assert_close(after, before)
    first = new._raw_critic.mlp[0].weight
    assert torch.all(first[:, 3:7] == 0) and torch.all(first[:, :3] != 0)
    moments = new.optimizer.state[first]["exp_avg"]
    assert moments.shape == first.shape and torch.all(moments[:, 3:7] == 0) and torch.any(moments[:, 7:] != 0)


def test_a_resume_that_drops_a_term_or_changes_its_width_is_refused_by_name():
    loaded, _ = _trained_checkpoint(OLD)
    dropped = {"actor": [("a", 3), ("b", 2)], "critic": [("a", 3), ("e", 6)]}
    with pytest.raises(ConfigError, match="reads term\\(s\\) b, v, which this configuration no longer has"):
        widen_checkpoint(loaded, _alg(dropped, seed=1), None, dropped)
    resized = {"actor": [("a", 3), ("b", 2)], "critic": [("a", 3), ("b", 3), ("v", 3)]}
    with pytest.raises(ConfigError, match="may not change its width"):
        widen_checkpoint(loaded, _alg(resized, seed=1), None, resized)


def test_an_older_checkpoint_without_recorded_inputs_is_read_through_its_run_config():
    loaded, _ = _trained_checkpoint(OLD)
    del loaded["infos"][MODEL_INPUTS]
    saved_run = {
        "observations": {
            "actor": {"terms": {"a": {"func": "x"}, "b": {"func": "x"}, "gone": None}},
            "critic": {"include": ["actor"], "terms": {"v": {"func": "x"}}},
        },
        "obs_groups": {"actor": ["actor"], "critic": ["critic"]},
    }
    assert group_term_names(saved_run["observations"]) == {"actor": ["a", "b"], "critic": ["a", "b", "v"]}
    assert widen_checkpoint(loaded, _alg(NEW, seed=1), saved_run, NEW) == [
        "critic 8 -> 12 inputs (added, starting at zero weight: e)"
    ]
    loaded, _ = _trained_checkpoint(OLD)  # the one above was widened in place
    del loaded["infos"]
    with pytest.raises(ConfigError, match="does not say which terms"):
        widen_checkpoint(loaded, _alg(NEW, seed=1), None, NEW)
