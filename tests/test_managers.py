"""Managers on a stand-in environment: config validation, weighting, noise, terminations, events."""

from __future__ import annotations

import pytest
import torch

from umv_lab.envs.task_state import TaskState
from umv_lab.errors import ConfigError
from umv_lab.managers.curriculum_manager import CurriculumManager
from umv_lab.managers.event_manager import EventManager
from umv_lab.managers.observation_manager import ObservationManager
from umv_lab.managers.registry import register
from umv_lab.managers.reward_manager import RewardManager
from umv_lab.managers.termination_manager import TerminationManager


class StandIn:
    """The few attributes managers read, with a controllable signal ``x``."""

    def __init__(self, n: int = 6) -> None:
        self.num_envs = n
        self.device = torch.device("cpu")
        self.max_episode_length_s = 2.0
        self.max_episode_length = 100
        self.episode_length_buf = torch.zeros(n, dtype=torch.long)
        self.x = torch.arange(n, dtype=torch.float32)
        self.events_seen = torch.zeros(n)
        self.task_state = TaskState()
        self.graph_invalidations = 0

    def invalidate_step_graph(self) -> None:
        self.graph_invalidations += 1


@register("observation", "test_signal")
def _signal(env, gain: float = 1.0) -> torch.Tensor:
    return (env.x * gain).unsqueeze(1)


@register("reward", "test_signal")
def _reward(env, gain: float = 1.0) -> torch.Tensor:
    return env.x * gain


@register("termination", "test_above")
def _above(env, threshold: float) -> torch.Tensor:
    return env.x > threshold


@register("termination", "test_time_out")
def _timeout(env) -> torch.Tensor:
    return env.episode_length_buf >= env.max_episode_length


@register("event", "test_count")
def _count(env, env_mask: torch.Tensor) -> None:
    env.events_seen += env_mask.float()


@pytest.mark.parametrize(
    ("cfg", "message"),
    [
        ({"a": {"func": "test_signall"}}, "unknown reward term 'test_signall' (did you mean 'test_signal'?)"),
        ({"a": {"func": "test_signal", "weight": 1.0, "params": {"gian": 2.0}}}, "unknown parameter 'gian'"),
        ({"a": {"func": "test_signal", "weight": 1.0, "params": {"gain": "big"}}}, "parameter 'gain' must be float"),
        ({"a": {"func": "test_signal", "wieght": 1.0}}, "unknown key 'wieght' (did you mean 'weight'?)"),
        ({"a": {"func": "test_signal"}}, "'weight' must be a number"),
        ({"a": {"weight": 1.0}}, "missing 'func'"),
    ],
)
def test_reward_config_errors_name_what_is_valid(cfg, message):
    with pytest.raises(ConfigError) as e:
        RewardManager(StandIn(), cfg)
    assert message in str(e.value)
    assert "valid" in str(e.value) or "missing" in str(e.value) or "must be" in str(e.value)


def test_missing_parameter_is_reported():
    with pytest.raises(ConfigError, match="missing parameter 'threshold'"):
        TerminationManager(StandIn(), {"t": {"func": "test_above"}})


def test_reward_is_weighted_sum_times_dt_with_episode_sums():
    env = StandIn()
    rm = RewardManager(
        env,
        {
            "a": {"func": "test_signal", "weight": 2.0},
            "b": {"func": "test_signal", "weight": -0.5, "params": {"gain": 3.0}},
        },
    )
    r = rm.compute(dt=0.02)
    assert torch.allclose(r, env.x * (2.0 - 1.5) * 0.02)
    rm.compute(dt=0.02)
    mask = torch.tensor([True, False, True, False, False, False])
    logs = rm.reset(mask)
    # envs 0 and 2 finished: episode sums 2 * x * 2 * 0.02, divided by the 2 s episode length
    expected_a = ((env.x[mask] * 2.0 * 0.02 * 2).mean() / 2.0).item()
    assert logs["Episode_Reward/a"].item() == pytest.approx(expected_a)
    assert rm.episode_sums["a"][mask].eq(0).all() and rm.episode_sums["a"][~mask].gt(0).any()
    rm.set_weight("b", 0.0)
    rm.set_weight("b", 0.0)
    assert env.graph_invalidations == 1, "a weight change (and only a change) asks for a new step capture"
    assert torch.allclose(rm.compute(0.02), env.x * 2.0 * 0.02)


def test_actor_noise_is_absent_from_the_critic_copy():
    env = StandIn(n=2000)
    cfg = {
        "actor": {
            "enable_noise": True,
            "terms": {
                "s": {
                    "func": "test_signal",
                    "noise": {"type": "uniform", "low": -0.1, "high": 0.1},
                    "clip": [0.0, 1500.0],
                    "scale": 2.0,
                }
            },
        },
        "critic": {"include": ["actor"], "terms": {"extra": {"func": "test_signal", "params": {"gain": -1.0}}}},
    }
    om = ObservationManager(env, cfg)
    obs = om.compute()
    clean = (env.x.clamp(0, 1500) * 2).unsqueeze(1)
    assert obs["critic"].shape == (2000, 2)
    assert torch.equal(obs["critic"][:, :1], clean), "the critic must see noise-free values"
    noise = obs["actor"] - (env.x + 0).unsqueeze(1).clamp(0, 1500) * 2
    assert 0 < noise.abs().max() <= 0.2 + 1e-3 and noise.std() > 0.05  # float32 rounding at x ~ 2000
    assert [t["dim"] for t in om.layout("critic")] == [1, 1]


def test_bad_noise_spec_is_rejected():
    env = StandIn()
    with pytest.raises(ConfigError, match="gaussian noise needs exactly"):
        ObservationManager(
            env, {"actor": {"terms": {"s": {"func": "test_signal", "noise": {"type": "gaussian", "std": 0.1}}}}}
        )


def test_time_outs_are_kept_apart_from_terminations():
    env = StandIn()
    tm = TerminationManager(
        env,
        {
            "fail": {"func": "test_above", "params": {"threshold": 3.5}},
            "time_out": {"func": "test_time_out", "time_out": True},
            "later": {"func": "test_above", "params": {"threshold": 0.5}, "enabled": False},
        },
    )
    env.episode_length_buf[:] = torch.tensor([100, 0, 100, 0, 100, 0])
    dones = tm.compute()
    assert dones.tolist() == [True, False, True, False, True, True]
    assert tm.terminated.tolist() == [False, False, False, False, True, True]
    assert tm.time_outs.tolist() == [True, False, True, False, False, False]  # a failure is not a time-out
    tm.set_enabled("later", True)
    assert tm.compute().tolist() == [True, True, True, True, True, True]
    logs = tm.reset(torch.ones(6, dtype=torch.bool))
    assert logs["Episode_Termination/fail"].item() == pytest.approx(2 / 6)


def test_interval_events_fire_per_environment_timer():
    env = StandIn(n=200)
    em = EventManager(
        env,
        {
            "tick": {"func": "test_count", "mode": "interval", "interval_s": [0.5, 1.0]},
            "once": {"func": "test_count", "mode": "startup"},
        },
    )
    for _ in range(100):  # 2 s at 0.02 s
        em.apply("interval", torch.zeros(200, dtype=torch.bool), 0.02)
    assert env.events_seen.min() >= 2 and env.events_seen.max() <= 4
    assert env.events_seen.std() > 0, "timers must be drawn per environment"
    with pytest.raises(ConfigError, match="mode must be one of"):
        EventManager(env, {"x": {"func": "test_count", "mode": "sometimes"}})


def test_training_only_events_stop_in_evaluation_mode():
    env = StandIn(n=4)
    em = EventManager(
        env,
        {
            "start": {"func": "test_count", "mode": "reset"},
            "helper": {"func": "test_count", "mode": "reset", "training_only": True},
        },
    )
    everyone = torch.ones(4, dtype=torch.bool)
    em.apply("reset", everyone)
    assert env.events_seen.tolist() == [2.0] * 4, "both run while training"
    em.disable_training_only()
    em.apply("reset", everyone)
    assert env.events_seen.tolist() == [3.0] * 4, "only the task's own start runs in evaluation"


class _Successes:
    """A command term whose latest-episode success the test controls."""

    def __init__(self, n: int) -> None:
        self.values = torch.zeros(n)

    def metric(self, name: str) -> torch.Tensor:
        return self.values


def _after_success_env() -> tuple[StandIn, _Successes, CurriculumManager]:
    """A stand-in env whose termination ``strict`` switches on 3 iterations after the first success."""
    from types import SimpleNamespace

    env = StandIn()
    env.learning_iteration = 0
    env.termination_manager = TerminationManager(
        env, {"strict": {"func": "test_above", "params": {"threshold": 0.5}, "enabled": False}}
    )
    successes = _Successes(env.num_envs)
    env.command_manager = SimpleNamespace(term=lambda name: successes)
    cm = CurriculumManager(
        env,
        {
            "after": {
                "func": "termination_after_success",
                "params": {"term": "strict", "after_iterations": 3, "command": "goal"},
            }
        },
    )
    return env, successes, cm


def test_termination_switches_on_n_iterations_after_first_success():
    env, successes, cm = _after_success_env()
    mask = torch.ones(env.num_envs, dtype=torch.bool)
    for it in range(5):  # no success yet: stays off however long training runs
        env.learning_iteration = it
        cm.compute(mask)
    assert cm.logs()["Curriculum/after"] == 0.0
    successes.values[2] = 1.0  # first success at iteration 5
    for it, expected in ((5, 0.0), (7, 0.0), (8, 1.0)):
        env.learning_iteration = it
        cm.compute(mask)
        assert cm.logs()["Curriculum/after"] == expected, it
    assert env.termination_manager.enabled["strict"]


def test_the_first_success_survives_a_state_dict_round_trip(tmp_path):
    env, successes, cm = _after_success_env()
    mask = torch.ones(env.num_envs, dtype=torch.bool)
    successes.values[2] = 1.0
    env.learning_iteration = 5
    cm.compute(mask)  # first success at iteration 5
    torch.save(env.task_state.state_dict(), tmp_path / "state.pt")
    saved = torch.load(tmp_path / "state.pt", weights_only=True)  # plain data, as checkpoints are read
    resumed, _, cm2 = _after_success_env()  # a resumed run: no success since, the memory not created yet
    assert resumed.task_state.load_state_dict(saved) == ["first_success"]
    for it, expected in ((6, 0.0), (7, 0.0), (8, 1.0)):
        resumed.learning_iteration = it
        cm2.compute(mask)
        assert cm2.logs()["Curriculum/after"] == expected, it
    assert resumed.task_state.state_dict() == saved


def test_a_termination_threshold_ramps_between_two_iterations():
    env = StandIn()  # x = 0, 1, ..., 5
    env.learning_iteration = 0
    env.termination_manager = tm = TerminationManager(
        env, {"high": {"func": "test_above", "params": {"threshold": 9.0}, "enabled": False}}
    )
    ramp = {"term": "high", "param": "threshold", "start": 4.5, "end": 2.5, "from_iteration": 10, "to_iteration": 20}
    cm = CurriculumManager(env, {"ramp": {"func": "termination_param_ramp", "params": ramp}})
    mask = torch.ones(env.num_envs, dtype=torch.bool)
    # (iteration, logged threshold, enabled, envs the term ends)
    for it, value, enabled, ended in (
        (5, 4.5, False, []),
        (10, 4.5, True, [5]),
        (15, 3.5, True, [4, 5]),
        (20, 2.5, True, [3, 4, 5]),
        (40, 2.5, True, [3, 4, 5]),
    ):
        env.learning_iteration = it
        cm.compute(mask)
        assert cm.logs()["Curriculum/ramp"] == pytest.approx(value), it
        assert tm.term("high").params["threshold"] == pytest.approx(value) and tm.enabled["high"] == enabled
        assert tm.compute().nonzero().flatten().tolist() == ended, it


def test_a_termination_threshold_ramps_after_the_first_success_in_steps():
    from types import SimpleNamespace

    env = StandIn()  # x = 0, 1, ..., 5
    env.learning_iteration = 0
    env.termination_manager = tm = TerminationManager(
        env, {"high": {"func": "test_above", "params": {"threshold": 9.0}}}
    )
    successes = _Successes(env.num_envs)
    env.command_manager = SimpleNamespace(term=lambda name: successes)
    ramp = {"term": "high", "param": "threshold", "start": 4.5, "end": 2.5, "ramp_iterations": 8, "command": "goal"}
    cm = CurriculumManager(
        env, {"ramp": {"func": "termination_param_ramp_after_success", "params": {**ramp, "step": 0.5}}}
    )
    mask = torch.ones(env.num_envs, dtype=torch.bool)
    # (iteration, a success finished at it, logged threshold): held until the first success (iteration 10), then
    # 2 per 8 iterations in steps of 0.5 (a step of 0.25 rounds to the nearest step), held at the end
    for it, success, value in (
        (0, False, 4.5),
        (9, False, 4.5),
        (10, True, 4.5),
        (12, False, 4.0),
        (13, False, 4.0),
        (14, False, 3.5),
        (18, False, 2.5),
        (40, False, 2.5),
    ):
        successes.values[:] = float(success)
        env.learning_iteration = it
        cm.compute(mask)
        assert cm.logs()["Curriculum/ramp"] == pytest.approx(value), it
        assert tm.term("high").params["threshold"] == pytest.approx(value), it
    assert tm.compute().nonzero().flatten().tolist() == [3, 4, 5]


def test_a_reward_weight_switches_after_the_first_success():
    from types import SimpleNamespace

    env = StandIn()
    env.learning_iteration = 0
    env.reward_manager = rm = RewardManager(env, {"style": {"func": "test_signal", "weight": 0.0}})
    successes = _Successes(env.num_envs)
    env.command_manager = SimpleNamespace(term=lambda name: successes)
    params = {"term": "style", "weight": -0.5, "command": "goal", "after_iterations": 2, "threshold": 0.5}
    cm = CurriculumManager(env, {"switch": {"func": "reward_weight_after_success", "params": params}})
    mask = torch.ones(env.num_envs, dtype=torch.bool)
    successes.values[1] = 0.5  # not above the threshold: no success
    for it in range(4):
        env.learning_iteration = it
        cm.compute(mask)
    assert cm.logs()["Curriculum/switch"] == 0.0 and env.graph_invalidations == 0
    successes.values[3] = 1.0  # first success at iteration 4, switch from iteration 6
    for it, weight in ((4, 0.0), (5, 0.0), (6, -0.5), (9, -0.5)):
        env.learning_iteration = it
        cm.compute(mask)
        assert cm.logs()["Curriculum/switch"] == weight, it
    assert env.graph_invalidations == 1
    assert torch.allclose(rm.compute(0.02), env.x * -0.5 * 0.02)


def test_evaluation_switches_of_the_managers():
    env = StandIn(n=50)
    em = EventManager(env, {"tick": {"func": "test_count", "mode": "interval", "interval_s": [0.1, 0.2]}})
    em.disable_mode("interval")
    em.disable_mode("interval")
    assert env.graph_invalidations == 1, "interval events live in the captured step"
    for _ in range(50):
        em.apply("interval", torch.zeros(50, dtype=torch.bool), 0.02)
    assert env.events_seen.sum() == 0
    assert em.term("tick").func_name == "test_count"
    with pytest.raises(KeyError, match="valid: tick"):
        em.term("tock")
    env.learning_iteration = 10
    env.termination_manager = tm = TerminationManager(
        env, {"a": {"func": "test_above", "params": {"threshold": 1.5}, "enabled": False}}
    )
    cm = CurriculumManager(env, {"on": {"func": "termination_after", "params": {"term": "a", "after_iteration": 5}}})
    cm.disable()
    cm.compute(torch.ones(50, dtype=torch.bool))
    assert not tm.enabled["a"] and cm.logs() == {}, "a disabled curriculum changes nothing"
    tm.enable_all()
    assert tm.enabled["a"] and tm.compute().sum() == 48


def test_terms_are_found_by_module_and_attribute():
    from umv_lab.mdp.rewards import yaw_rate_l1

    rm = RewardManager(StandIn(), {"own": {"func": "umv_lab.mdp.rewards:yaw_rate_l1", "weight": 1.0}})
    assert rm.terms[0].func is yaw_rate_l1 and rm.terms[0].func_name == "umv_lab.mdp.rewards:yaw_rate_l1"
    rm = RewardManager(StandIn(), {"own": {"func": f"{__name__}:_reward", "weight": 1.0, "params": {"gain": 2.0}}})
    assert torch.equal(rm.compute(1.0), StandIn().x * 2.0)
    for func, message in (
        ("no_such_module_xyz:f", "cannot import module 'no_such_module_xyz' for reward term 'no_such_module_xyz:f'"),
        ("umv_lab.mdp.rewards:yaw_rate_l2", "has no attribute 'yaw_rate_l2' for reward term"),
        ("umv_lab.mdp.rewards:torch", "is a module, not a function or class"),
        (":f", "must be <module>:<attribute>"),
    ):
        with pytest.raises(ConfigError, match=message) as e:
            RewardManager(StandIn(), {"own": {"func": func, "weight": 1.0}})
        assert str(e.value).startswith("rewards.own: ") and "\n" not in str(e.value)
    with pytest.raises(ConfigError, match="unknown parameter 'gian'"):  # parameters are checked as for named terms
        RewardManager(StandIn(), {"own": {"func": f"{__name__}:_reward", "weight": 1.0, "params": {"gian": 2.0}}})
