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


def _obs(gen: torch.Generator, device: str = "cpu") -> TensorDict:
    return TensorDict(
        {"actor": torch.randn(N, 7, generator=gen), "critic": torch.randn(N, 9, generator=gen)}, batch_size=[N]
    ).to(device)


def _rollout_and_update(alg, seed: int, device: str = "cpu", reseed: bool = True) -> dict:
    gen = torch.Generator().manual_seed(seed)
    if reseed:
        torch.manual_seed(seed)  # action sampling and the mini-batch permutation use the global generator
    obs = _obs(gen, device)
    with torch.inference_mode():
        for _ in range(STEPS):
            alg.act(obs)
            obs = _obs(gen, device)
            rewards = torch.randn(N, generator=gen).to(device)
            dones = (torch.rand(N, generator=gen) < 0.1).long().to(device)
            time_outs = (torch.rand(N, generator=gen) < 0.05).to(device)
            alg.process_env_step(obs, rewards, dones, {"time_outs": time_outs})
        alg.compute_returns(obs)
    return alg.update()


def _snapshot(alg, losses: dict) -> dict:
    params = [(n, p.detach().clone()) for net in (alg.actor, alg.critic) for n, p in net.named_parameters()]
    return {**losses, "lr": alg.learning_rate, "params": params}


@pytest.mark.parametrize("lr", [1e-3, 5e-2])  # 5e-2 drives the KL far above target: the schedule acts
def test_fast_update_matches_stock_rsl_rl(lr):
    torch.manual_seed(0)
    init = _obs(torch.Generator().manual_seed(1))
    stock = PPO.construct_algorithm(init, _Env(), _cfg("PPO", lr), "cpu")
    fast = FastPPO.construct_algorithm(init, _Env(), _cfg("umv_lab.rl.fast_ppo:FastPPO", lr), "cpu")
    fast.actor.load_state_dict(copy.deepcopy(stock.actor.state_dict()))
    fast.critic.load_state_dict(copy.deepcopy(stock.critic.state_dict()))
    # One seed for both runs, then the global generator runs on through rollouts and updates: the
    # random numbers an update draws decide the next rollout's actions, so they must be rsl-rl's too.
    runs = []
    for alg in (stock, fast):
        torch.manual_seed(10)
        runs.append([_snapshot(alg, _rollout_and_update(alg, seed=10 + it, reseed=False)) for it in range(2)])
    for it, (a, b) in enumerate(zip(*runs)):
        for key in ("value", "surrogate", "entropy"):
            assert b[key] == pytest.approx(a[key], rel=1e-4, abs=1e-6), key
        assert b["lr"] == pytest.approx(a["lr"], rel=1e-6)
        for (name, p), (_, q) in zip(a["params"], b["params"]):
            assert torch.allclose(p, q, atol=1e-5), f"{name} differs after update {it}"
    if lr == 5e-2:
        assert stock.learning_rate < lr, "the adaptive schedule should have lowered the learning rate"


def test_rollout_and_update_never_call_torch_normal(monkeypatch):
    """``torch.normal`` with a tensor std checks it on the host: a sync per policy step in the rollout, and
    the op that broke the CUDA-graph capture of the update on an H200. FastPPO must not call it."""
    fast = FastPPO.construct_algorithm(
        _obs(torch.Generator().manual_seed(1)), _Env(), _cfg("umv_lab.rl.fast_ppo:FastPPO", 1e-3), "cpu"
    )

    def forbidden(*args, **kwargs):
        raise AssertionError("torch.normal called")

    monkeypatch.setattr(torch, "normal", forbidden)
    losses = _rollout_and_update(fast, seed=3)
    assert all(torch.isfinite(torch.tensor(v)) for v in losses.values())


@pytest.mark.skipif(not torch.cuda.is_available(), reason="CUDA-graph update needs a GPU")
def test_graphed_update_matches_the_eager_update_on_cuda():
    """The CUDA-graph replay of the mini-batch step gives FastPPO's eager losses and parameters."""
    torch.manual_seed(0)
    init = _obs(torch.Generator().manual_seed(1)).to("cuda")
    algs = []
    for graphed in (False, True):
        cfg = _cfg("umv_lab.rl.fast_ppo:FastPPO", 5e-2)
        cfg["algorithm"]["cuda_graph_update"] = graphed
        algs.append(FastPPO.construct_algorithm(init, _Env(), cfg, "cuda"))
    eager, graphed = algs
    graphed.actor.load_state_dict(copy.deepcopy(eager.actor.state_dict()))
    graphed.critic.load_state_dict(copy.deepcopy(eager.critic.state_dict()))
    for it in range(4):  # the first update is eager in both; the next three replay the graph
        a = _rollout_and_update(eager, seed=20 + it, device="cuda")
        b = _rollout_and_update(graphed, seed=20 + it, device="cuda")
        for key in ("value", "surrogate", "entropy"):
            assert b[key] == pytest.approx(a[key], rel=1e-4, abs=1e-6), (key, it)
        assert graphed.learning_rate == pytest.approx(eager.learning_rate, rel=1e-5)
        for (name, p), q in zip(eager.actor.named_parameters(), graphed.actor.parameters()):
            assert torch.allclose(p, q, atol=1e-5), f"actor {name} differs after update {it}"
        for p, q in zip(eager.critic.parameters(), graphed.critic.parameters()):
            assert torch.allclose(p, q, atol=1e-5)
        norm_a, norm_b = eager.actor.obs_normalizer, graphed.actor.obs_normalizer
        assert torch.allclose(norm_a._std, norm_b._std) and torch.allclose(norm_a._mean, norm_b._mean)
    assert graphed._graphed is not None and graphed._graphed.graph is not None, "the graph path did not run"


class _EagerGraph:
    """Stands in for a captured CUDA graph on the CPU: ``replay`` runs the captured step eagerly."""

    def __init__(self, step):
        self.replay = step


def test_graph_replay_driver_matches_the_eager_loop(monkeypatch):
    """The replay driver (one permutation for all epochs, indices copied in per mini-batch, gather from the
    flattened storage, loss sums on the device) gives the eager loop's update. The CUDA capture itself is
    replaced by an eager stand-in; the GPU test above checks the capture and the buffer re-pointing."""
    from umv_lab.rl import graph_update

    def capture(self, adaptive):
        alg = self.alg
        self._buffers = []
        self._sources = self._storage_tensors()  # bound once, as a captured graph binds its addresses

        def step():
            alg.optimizer.zero_grad(set_to_none=False)  # a replay overwrites the graph-owned gradients
            self.sums += alg.train_mini_batch(self._batch(), adaptive)

        self.graph = _EagerGraph(step)

    monkeypatch.setattr(graph_update.GraphedMiniBatch, "_capture", capture)
    torch.manual_seed(0)
    init = _obs(torch.Generator().manual_seed(1))
    eager = FastPPO.construct_algorithm(init, _Env(), _cfg("umv_lab.rl.fast_ppo:FastPPO", 5e-2), "cpu")
    driven = FastPPO.construct_algorithm(init, _Env(), _cfg("umv_lab.rl.fast_ppo:FastPPO", 5e-2), "cpu")
    driven.actor.load_state_dict(copy.deepcopy(eager.actor.state_dict()))
    driven.critic.load_state_dict(copy.deepcopy(eager.critic.state_dict()))
    driven._use_graph = True  # on the CPU only through the stand-in
    for it in range(3):
        a = _rollout_and_update(eager, seed=30 + it)
        b = _rollout_and_update(driven, seed=30 + it)
        assert a == pytest.approx(b, rel=1e-6), it
        for p, q in zip(eager.actor.parameters(), driven.actor.parameters()):
            assert torch.equal(p, q), f"parameters differ after update {it}"
        assert torch.equal(eager.actor.obs_normalizer._std, driven.actor.obs_normalizer._std)
    assert driven._graphed is not None and driven._graphed.graph is not None, "the replay driver did not run"


def test_loading_a_cpu_checkpoint_keeps_the_graphed_update_capturable():
    """A checkpoint saved by an eager (CPU) run carries ``capturable=False`` in its optimizer groups; loading
    it into a graphed run must not switch the graph off: the capture refuses a non-capturable Adam."""
    init = _obs(torch.Generator().manual_seed(1))
    cpu_run = FastPPO.construct_algorithm(init, _Env(), _cfg("umv_lab.rl.fast_ppo:FastPPO", 1e-3), "cpu")
    _rollout_and_update(cpu_run, seed=5)
    saved = copy.deepcopy(cpu_run.save())
    assert all(group["capturable"] is False for group in saved["optimizer_state_dict"]["param_groups"])
    graphed = FastPPO.construct_algorithm(init, _Env(), _cfg("umv_lab.rl.fast_ppo:FastPPO", 1e-3), "cpu")
    graphed._use_graph = True  # as on a GPU (the capture itself needs one)
    graphed.load(saved, None, strict=True)
    groups = graphed.optimizer.param_groups
    assert all(group["capturable"] is True for group in groups)
    params = [p for group in groups for p in group["params"]]
    for param in params:
        step = graphed.optimizer.state[param]["step"]
        assert step.dtype == torch.float32 and step.device == param.device
    assert float(graphed._lr) == pytest.approx(cpu_run.learning_rate) and groups[0]["lr"] is graphed._lr
    cpu_run.load(saved, None, strict=True)
    assert all(group["capturable"] is False for group in cpu_run.optimizer.param_groups), "an eager run stays eager"
