"""Pose reaching (kip up, kip down): the stunt trigger, the gated reward sets, the start pose on the head, the
termination ramps of Table S10 and the evaluation's success definition."""

from __future__ import annotations

from types import SimpleNamespace

import pytest
import torch
import yaml

from umv_lab.config.loader import compose_task
from umv_lab.config.paths import REPO_ROOT
from umv_lab.eval import kip as kip_eval
from umv_lab.mdp.curriculum import termination_param_ramp

GATED = (
    "upside_down_contacts",
    "upside_down_orientation",
    "upright_contacts",
    "upright_orientation",
    "upright_head_orientation",
    "upright_contact_penalty",
    "lin_vel_zero",
    "heading_zero",
)


@pytest.fixture(scope="module")
def kip_env():
    """Two kip_up worlds on the CPU, nominal physics, terminations off (``capability/kip.kip_env``)."""
    from umv_lab.capability.kip import kip_env

    return kip_env(2)


def test_reset_rests_the_robot_on_its_head(kip_env):
    env = kip_env
    env.reset()
    zero = torch.zeros(env.num_envs, env.action_manager.action_dim)
    for _ in range(50):  # 1 s
        env.step(zero)
    c = env.sim.contacts
    weight = float(env.randomizer._mass.sum(1).mean()) * 9.81
    assert (c.peak[:, c.column("head")] > 0.9 * weight).all(), "the head carries the robot"
    for body in ("bike", "front_wheel", "rear_wheel"):
        assert (c.peak[:, c.column(body)] == 0).all(), f"{body} touches the ground"
    assert (env.robot.projected_gravity[:, 2] > 0.99).all(), "upside down"
    assert (env.robot.root_pos[:, 2] > 0.6).all(), "the wheels point up"


def test_trigger_flips_the_reward_set_at_the_trigger_time(kip_env):
    env = kip_env
    trigger = env.command_manager.term("stunt")
    trigger.set_trigger_range((0.3, 0.3))
    env.reset()
    zero = torch.zeros(env.num_envs, env.action_manager.action_dim)
    rm, before, after, command = env.reward_manager, [], [], []
    for _ in range(30):
        c = env.command_manager.get("stunt")[:, 0].clone()  # the command the step's rewards see
        env.step(zero)
        command.append(c)
        before.append(torch.stack([rm.step_values[k] for k in ("upside_down_contacts", "upside_down_orientation")], 1))
        after.append(torch.stack([rm.step_values[k] for k in ("upright_orientation", "lin_vel_zero")], 1))
    command = torch.stack(command)
    first = int((command[:, 0] == 1).nonzero()[0])
    assert abs(first - 0.3 / env.step_dt) <= 1, "c_stunt switches on at the trigger time"
    assert (command[first:] == 1).all() and (command[:first] == 0).all()
    before, after = torch.stack(before), torch.stack(after)
    # the reset leaves the cage 1 cm above the ground: the head lands within a few steps
    assert (before[5:first] > 0).all() and (after[:first] == 0).all(), "set A only while the trigger is off"
    assert (before[first:] == 0).all() and (after[first:] != 0).all(), "set B only once it is on"


def test_kip_down_is_the_mirror_of_kip_up():
    up, down = compose_task("kip_up"), compose_task("kip_down")
    flip = {"before": "after", "after": "before"}
    for name in GATED:
        a = up["env"]["rewards"][name]["params"]["active"]
        assert down["env"]["rewards"][name]["params"]["active"] == flip[a], name
    assert kip_eval.goal_of(up) == "upright" and kip_eval.goal_of(down) == "inverted"
    assert down["env"]["events"]["reset_state"]["params"]["roll"] == [0.0, 0.0]
    # the goal pose pays as much in both (docs/kip_tasks.md, The kip down's reward): at Table S4's 0.1 a kip down
    # was worth +0.9 over standing still
    for goal_down, goal_up in (
        ("upside_down_contacts", "upright_contacts"),
        ("upside_down_orientation", "upright_orientation"),
    ):
        assert down["env"]["rewards"][goal_down]["weight"] == up["env"]["rewards"][goal_up]["weight"]


def test_the_recorded_kip_down_ends_upside_down_at_rest(kip_env):
    """The open-loop kip down (``python -m umv_lab.capability.kip task=kip_down record=``) starts on the wheels
    and ends where ``suite=kip`` counts a kip down: written into the worlds, its first state is upright, its last
    one rests on the head and stays there."""
    from umv_lab.envs.start_states import StartStates

    env = kip_env
    states, since = StartStates.load_along_stunt("assets/references/kip_down_open_loop_states.npz")
    assert since[0] < 0.05 and since[-1] > 1.5, "from the trigger to the end of the settle"
    ok = torch.zeros(env.num_envs, dtype=torch.bool)
    env.reset()
    StartStates(states.joint_q[:1], states.joint_qd[:1], states.joint_names).apply(env)
    assert (env.robot.projected_gravity[:, 2] < -0.9).all(), "the first state stands on the wheels"
    StartStates(states.joint_q[-1:], states.joint_qd[-1:], states.joint_names).apply(env)
    zero = torch.zeros(env.num_envs, env.action_manager.action_dim)
    for _ in range(25):  # 0.5 s of zero setpoints: tucked, as the kip down's style set asks
        env.step(zero)
    assert kip_eval.goal_reached(env, "inverted", failed=ok).all()
    assert not kip_eval.goal_reached(env, "upright", failed=ok).any()


class _Terminations:
    def __init__(self) -> None:
        self.params: dict[str, float] = {}
        self.enabled: dict[str, bool] = {}

    def set_param(self, name: str, key: str, value: float) -> None:
        self.params[name] = value

    def set_enabled(self, name: str, enabled: bool) -> None:
        self.enabled[name] = enabled


def _ramps() -> dict[str, dict]:
    spec = yaml.safe_load((REPO_ROOT / "curricula" / "kip.yaml").read_text())
    return {k: v["params"] for k, v in spec.items() if v["func"] == "termination_param_ramp"}


@pytest.mark.parametrize("name", sorted(_ramps()))
def test_termination_ramp_reaches_its_threshold_at_the_stated_iteration(name):
    p = _ramps()[name]
    tm = _Terminations()
    env = SimpleNamespace(termination_manager=tm, learning_iteration=0)

    def at(it: int) -> float:
        env.learning_iteration = it
        return termination_param_ramp(env, None, **p)

    assert at(p["from_iteration"] - 1) == pytest.approx(p["start"]) and not tm.enabled[p["term"]]
    assert at(p["from_iteration"]) == pytest.approx(p["start"]) and tm.enabled[p["term"]]
    mid = (p["from_iteration"] + p["to_iteration"]) // 2
    step = p.get("step", 0.0)
    assert at(mid) == pytest.approx((p["start"] + p["end"]) / 2, abs=step / 2 + 1e-6)
    # in steps: the threshold (and so a captured env step) changes once a step, not every iteration
    values = {round(at(it), 6) for it in range(p["from_iteration"], p["to_iteration"] + 1)}
    assert len(values) <= (
        round(abs(p["start"] - p["end"]) / step) + 1 if step else p["to_iteration"] - p["from_iteration"] + 1
    )
    assert at(p["to_iteration"]) == pytest.approx(p["end"])
    assert at(p["to_iteration"] + 5000) == pytest.approx(p["end"]) and tm.params[p["term"]] == pytest.approx(p["end"])
    # evaluation mode disables the curriculum: the task file must hold the final threshold itself
    task = compose_task("kip_up")["env"]["terminations"][p["term"]]["params"]
    assert task[p["param"]] == pytest.approx(p["end"])


def _state(n: int, **kw) -> dict[str, torch.Tensor]:
    base = {
        "g_z": torch.full((n,), -1.0),
        "head_force": torch.zeros(n),
        "wheel_forces": torch.full((n, 2), 100.0),
        "v_x": torch.zeros(n),
        "failed": torch.zeros(n, dtype=torch.bool),
    }
    base.update(kw)
    return base


def test_kip_up_success_definition():
    ok = _state(1)
    assert kip_eval.kip_up_success(**ok).all()
    fails = {
        "leaning": {"g_z": torch.tensor([-0.85])},
        "head down": {"head_force": torch.tensor([20.0])},
        "wheelie": {"wheel_forces": torch.tensor([[0.0, 150.0]])},
        "rolling": {"v_x": torch.tensor([-0.35])},
        "terminated": {"failed": torch.tensor([True])},
    }
    for why, change in fails.items():
        assert not kip_eval.kip_up_success(**_state(1, **change)).any(), why


def test_kip_down_success_definition():
    rest = {"g_z": torch.tensor([0.95]), "head_force": torch.tensor([220.0]), "wheel_forces": torch.zeros(1, 2)}
    s = _state(1, **rest)
    args = dict(s, speed=s.pop("v_x"))
    assert kip_eval.kip_down_success(**args).all()
    for why, change in {
        "upright": {"g_z": torch.tensor([-1.0])},
        "on a wheel": {"wheel_forces": torch.tensor([[30.0, 0.0]])},
        "still moving": {"speed": torch.tensor([0.5])},
        "terminated": {"failed": torch.tensor([True])},
    }.items():
        assert not kip_eval.kip_down_success(**dict(args, **change)).any(), why


def test_eval_suite_kip_runs_an_untrained_policy(tmp_path, capsys):
    import json

    from umv_lab.eval.cli import run_eval

    assert run_eval(["checkpoint=untrained:kip_up", "repeats=4", f"out={tmp_path}"]) == 0
    result = json.loads((tmp_path / "kip.json").read_text())
    assert result["episodes"] == 4 and result["goal"] == "upright"
    assert 0.0 <= result["success_rate"] <= 1.0
    assert result["peak_base_height_m"] >= result["mean_start_base_height_m"] > 0.6  # starts on its head
    assert result["peak_mech_power_w"] >= 0.0 and result["verdict_s"] == pytest.approx(2.3)


def test_recorded_states_restore_the_worlds_exactly(kip_env):
    """A captured state written back (world i from state i mod M) gives the same next steps as the original."""
    from umv_lab.envs.start_states import StartStates

    env = kip_env
    env.reset()
    gen = torch.Generator().manual_seed(3)
    actions = [torch.rand(env.num_envs, env.action_manager.action_dim, generator=gen) * 2 - 1 for _ in range(15)]
    for a in actions[:5]:
        env.step(a)
    saved = StartStates.capture(env)
    for a in actions[5:]:
        env.step(a)
    first = env.robot.joint_q.clone()
    saved.apply(env)
    assert torch.equal(env.robot.joint_q, saved.joint_q), "the written state is the recorded one"
    one = StartStates(saved.joint_q[1:], saved.joint_qd[1:], saved.joint_names)
    one.apply(env)
    assert torch.equal(env.robot.joint_q[0], saved.joint_q[1]) and torch.equal(env.robot.joint_q[1], saved.joint_q[1])
    moved = (first - saved.joint_q).abs().max()
    assert moved > 1e-3, "the robot moved between the capture and the restore (the test checks something)"
    with pytest.raises(ValueError, match="joints"):
        StartStates(saved.joint_q[:, :-1], saved.joint_qd, saved.joint_names[:-1]).apply(env)


def test_recorded_state_init_starts_episodes_mid_stunt(kip_env, tmp_path):
    """The event puts the chosen worlds in recorded states, and their reset starts with the trigger fired as long
    ago as recorded; with fraction 0 the worlds keep the task's reset."""
    from umv_lab.envs.start_states import StartStates
    from umv_lab.mdp.recorded_starts import recorded_state_init

    env = kip_env
    env.reset()
    for _ in range(10):
        env.step(torch.rand(env.num_envs, env.action_manager.action_dim) * 2 - 1)
    recorded = StartStates.capture(env)
    path = str(tmp_path / "states.npz")
    recorded.save(path, time_since_trigger=[0.4, 0.6])
    env.command_manager.term("stunt").set_trigger_range((1.0, 1.0))
    everyone = torch.ones(env.num_envs, dtype=torch.bool)
    env.reset()
    start = env.robot.joint_q.clone()
    recorded_state_init(env, everyone, path, fraction=0.0)
    env.command_manager.reset(everyone)
    assert torch.equal(env.robot.joint_q, start) and (env.command_manager.get("stunt") == 0).all()
    recorded_state_init(env, everyone, path, fraction=1.0)
    env.command_manager.reset(everyone)
    trigger = env.command_manager.term("stunt")
    for w in range(env.num_envs):
        row = [torch.equal(env.robot.joint_q[w], recorded.joint_q[m]) for m in range(recorded.count)]
        assert any(row), f"world {w} starts in a recorded state"
        assert abs(float(trigger.time_since_trigger[w]) - (0.4, 0.6)[row.index(True)]) < 1e-6
    assert (env.command_manager.get("stunt") == 1).all(), "the trigger has fired"
    assert (start[:, 2] - env.robot.joint_q[:, 2]).abs().max() > 1e-3, "the recorded states differ from the reset"
    env.command_manager.reset(everyone)  # the next reset draws its trigger again
    assert (trigger.time_since_trigger == -1.0).all()
    recorded_state_init(env, everyone, path, fraction=1.0, until_s=0.5)  # the state at 0.6 s left out
    env.command_manager.reset(everyone)
    assert torch.equal(env.robot.joint_q, recorded.joint_q[[0] * env.num_envs])
    assert torch.allclose(trigger.time_since_trigger, torch.tensor(0.4))
    with pytest.raises(FileNotFoundError, match="no file"):
        recorded_state_init(env, everyone, str(tmp_path / "missing.npz"), fraction=1.0)


def test_eval_suite_kip_reach_bins_the_recorded_states(tmp_path, capsys):
    """suite=kip_reach starts the kip up from every recorded state, binned by time after the trigger."""
    import json

    from umv_lab.cli.main import main

    states = "assets/references/kip_up_open_loop_states.npz"
    assert main(["eval", "checkpoint=untrained:kip_up", "suite=kip_reach", "sim.device=cpu"]) == 2
    assert "needs start_from=<states.npz>" in capsys.readouterr().err
    args = ["eval", "checkpoint=untrained:kip_up", "suite=kip_reach", f"start_from={states}", "repeats=2"]
    assert main([*args, "sim.device=cpu", f"out={tmp_path}"]) == 0
    result = json.loads((tmp_path / "kip_reach.json").read_text())
    assert sum(result["states"]) == 98, "every recorded state falls in one bin"
    assert all(0.0 <= s <= 1.0 for s in result["success_rate"])


def test_kip_loop_starts_the_kip_up_from_the_kip_down_end_states(kip_env):
    """evaluate_kip(start=...) starts every world from the recorded states, not from the task's reset.
    (Last in the module: the evaluation switches the shared env to evaluation mode.)"""
    from umv_lab.envs.start_states import StartStates

    env = kip_env
    env.reset()
    zero = torch.zeros(env.num_envs, env.action_manager.action_dim)
    env.sim.reset_all_to_default()  # upright on the wheels: not the kip-up start on the head
    env.robot.refresh()
    upright = StartStates.capture(env)
    assert (upright.joint_q[:, 2] < 0.6).all()

    class Zero(torch.nn.Module):
        def forward(self, obs: torch.Tensor) -> torch.Tensor:
            return zero

    result = kip_eval.evaluate_kip(env, Zero(), "upright", start=upright)
    assert result.start_count == env.num_envs
    assert torch.allclose(result.start_root_z, upright.joint_q[:, 2].float(), atol=1e-4), "started from the record"
    assert result.end_states is not None and result.end_states.count == env.num_envs
