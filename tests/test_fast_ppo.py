"""FastPPO computes what rsl-rl's PPO computes: same losses, gradients (parameters) and learning rate."""

from __future__ import annotations

import copy

import pytest
import torch
from rsl_rl.algorithms import PPO
from tensordict import TensorDict

from umv_lab.rl.fast_ppo import FastPPO

N, STEPS, ACT = 64, 8, 4


class _Env:
    num_envs, num_actions = N, ACT


def _cfg(class_name: str, lr: float) -> dict:
    mlp = {"class_name": "MLPModel", "hidden_dims": [32, 16], "activation": "elu", "obs_normalization": True}
    return {
        "num_steps_per_env": STEPS,
        "obs_groups": {"actor": ["actor"], "critic": ["critic"]},
        "actor": {
            **mlp,
            "distribution_cfg": {"class_name": "GaussianDistribution", "init_std": 1.0, "std_type": "scalar"},
        },
        "critic": dict(mlp),
        "algorithm": {
            "class_name": class_name,
            "value_loss_coef": 1.0,
            "use_clipped_value_loss": True,
            "clip_param": 0.2,
            "entropy_coef": 0.0035,
            "num_learning_epochs": 5,
            "num_mini_batches": 4,
            "learning_rate": lr,
            "schedule": "adaptive",
            "gamma": 0.99,
            "lam": 0.95,
            "desired_kl": 0.01,
            "max_grad_norm": 1.0,
        },
        "multi_gpu": None,
    }


def _obs(gen: torch.Generator) -> TensorDict:
    return TensorDict(
        {"actor": torch.randn(N, 7, generator=gen), "critic": torch.randn(N, 9, generator=gen)}, batch_size=[N]
    )


def _rollout_and_update(alg, seed: int) -> dict:
    gen = torch.Generator().manual_seed(seed)
    torch.manual_seed(seed)  # action sampling and the mini-batch permutation use the global generator
    obs = _obs(gen)
    with torch.inference_mode():
        for _ in range(STEPS):
            alg.act(obs)
            obs = _obs(gen)
            rewards = torch.randn(N, generator=gen)
            dones = (torch.rand(N, generator=gen) < 0.1).long()
            time_outs = torch.rand(N, generator=gen) < 0.05
            alg.process_env_step(obs, rewards, dones, {"time_outs": time_outs})
        alg.compute_returns(obs)
    return alg.update()


@pytest.mark.parametrize("lr", [1e-3, 5e-2])  # 5e-2 drives the KL far above target: the schedule acts
def test_fast_update_matches_stock_rsl_rl(lr):
    torch.manual_seed(0)
    init = _obs(torch.Generator().manual_seed(1))
    stock = PPO.construct_algorithm(init, _Env(), _cfg("PPO", lr), "cpu")
    fast = FastPPO.construct_algorithm(init, _Env(), _cfg("umv_lab.rl.fast_ppo:FastPPO", lr), "cpu")
    fast.actor.load_state_dict(copy.deepcopy(stock.actor.state_dict()))
    fast.critic.load_state_dict(copy.deepcopy(stock.critic.state_dict()))
    for it in range(2):
        a = _rollout_and_update(stock, seed=10 + it)
        b = _rollout_and_update(fast, seed=10 + it)
        for key in ("value", "surrogate", "entropy"):
            assert b[key] == pytest.approx(a[key], rel=1e-4, abs=1e-6), key
        assert fast.learning_rate == pytest.approx(stock.learning_rate, rel=1e-6)
        for (name, p), q in zip(stock.actor.named_parameters(), fast.actor.parameters()):
            assert torch.allclose(p, q, atol=1e-5), f"actor {name} differs after update {it}"
        for p, q in zip(stock.critic.parameters(), fast.critic.parameters()):
            assert torch.allclose(p, q, atol=1e-5)
    if lr == 5e-2:
        assert stock.learning_rate < lr, "the adaptive schedule should have lowered the learning rate"
