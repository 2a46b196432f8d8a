"""Library terms that no task file evaluates yet (kept for the paper's coming tasks), each checked for its value."""

from __future__ import annotations

from types import SimpleNamespace

import pytest
import torch

from umv_lab.mdp.events import randomize_pd_gains
from umv_lab.mdp.rewards import contact_force_above, is_terminated, joint_power_l1, motor_effort_excess
from umv_lab.mdp.terminations import motor_effort_limit


def _stand_in(**parts) -> SimpleNamespace:
    """The attributes the terms read, on the CPU (``tensor_cache`` holds their index tensors)."""
    return SimpleNamespace(num_envs=3, device=torch.device("cpu"), tensor_cache={}, **parts)


def test_contact_force_above_flags_any_listed_body_over_the_threshold():
    bodies = ("bike", "head", "front_wheel", "rear_wheel")
    peak = torch.tensor(
        [
            [351.0, 0.0, 900.0, 0.0],  # bike over 350 N
            [100.0, 349.0, 5000.0, 5000.0],  # only the wheels, which are not listed
            [0.0, 350.0, 0.0, 0.0],  # exactly at the threshold: not above it
        ]
    )
    contacts = SimpleNamespace(peak=peak, column=bodies.index)
    env = _stand_in(sim=SimpleNamespace(contacts=contacts))
    assert contact_force_above(env, ["bike", "head"]).tolist() == [1.0, 0.0, 0.0]
    assert contact_force_above(env, ["head"], threshold=300.0).tolist() == [0.0, 1.0, 1.0]
    assert contact_force_above(env, ["rear_wheel"], threshold=1000.0).tolist() == [0.0, 1.0, 0.0]


def test_joint_power_is_the_sum_of_absolute_torque_times_velocity():
    actuated = ("q_s", "q_w", "q_h", "q_n")
    joints = ("q_n", "q_yoll", "q_s", "q_h", "q_w")  # the robot's joint order differs from the actuators'
    tau = torch.tensor([[1.0, -2.0, 3.0, -4.0], [0.0, 0.0, 0.0, 0.0], [-1.0, 1.0, -1.0, 1.0]])
    vel = torch.tensor([[10.0, 99.0, 1.0, -2.0, 3.0], [5.0, 5.0, 5.0, 5.0, 5.0], [1.0, 0.0, 2.0, 3.0, -4.0]])
    env = _stand_in(
        sim=SimpleNamespace(actuator=SimpleNamespace(tau=tau, joint_names=actuated)),
        robot=SimpleNamespace(joint_vel=vel, joint_index=joints.index),
    )
    # |tau * qd| per joint: q_s 1*1, q_w 2*3, q_h 3*2, q_n 4*10
    assert joint_power_l1(env).tolist() == pytest.approx([53.0, 0.0, 2 + 4 + 3 + 1])
    assert joint_power_l1(env, ["q_w", "q_n"]).tolist() == pytest.approx([46.0, 0.0, 5.0])


def test_motor_effort_against_the_stall_torque_ignores_the_back_emf_limit():
    stall = torch.tensor([10.0, 400.0])
    tau_cmd = torch.tensor([[5.0, 700.0], [5.0, 900.0], [25.0, 0.0]])
    envelope = torch.tensor([[10.0, 1e-3], [10.0, 400.0], [10.0, 400.0]])  # world 0: the neck at full speed
    actuator = SimpleNamespace(tau_cmd=tau_cmd, tau_limit=envelope, stall_torque=stall, strength=torch.ones(3, 2))
    env = _stand_in(sim=SimpleNamespace(actuator=actuator))
    # the envelope reading ends world 0 however small its command is against what the motors can ever give
    assert motor_effort_limit(env, ratio=2.0).tolist() == [True, True, True]
    # against 2x the stall torque: 700 < 800 Nm passes, 900 Nm and 25 > 20 Nm do not
    assert motor_effort_limit(env, ratio=2.0, reference="stall").tolist() == [False, True, True]
    actuator.strength = torch.full((3, 2), 0.5)  # weaker motors (tau_cmd is already scaled by the actuator)
    assert motor_effort_limit(env, ratio=2.0, reference="stall").tolist() == [True, True, True]
    with pytest.raises(ValueError, match="valid: envelope, stall"):
        motor_effort_limit(env, reference="peak")


def test_motor_effort_excess_grows_past_the_threshold_and_is_zero_below_it():
    stall = torch.tensor([10.0, 400.0])
    tau_cmd = torch.tensor([[5.0, -400.0], [-15.0, 700.0], [30.0, -1000.0]])
    actuator = SimpleNamespace(tau_cmd=tau_cmd, tau_limit=None, stall_torque=stall, strength=torch.ones(3, 2))
    env = _stand_in(sim=SimpleNamespace(actuator=actuator))
    # relu(|tau| / stall - 1) summed: world 0 at or under the stall torque; world 1 0.5 + 0.75; world 2 2 + 1.5
    assert motor_effort_excess(env).tolist() == pytest.approx([0.0, 1.25, 3.5])
    # against 2x stall only world 2 reaches past it (30/20 - 1 + 1000/800 - 1), the termination's threshold
    assert motor_effort_excess(env, ratio=2.0).tolist() == pytest.approx([0.0, 0.0, 0.75])
    flagged = motor_effort_limit(env, ratio=2.0, reference="stall")
    assert flagged.tolist() == (motor_effort_excess(env, ratio=2.0) > 0).tolist()


def test_the_termination_penalty_counts_terminations_not_time_outs():
    manager = SimpleNamespace(
        terminated=torch.tensor([True, False, False]), time_outs=torch.tensor([False, True, False])
    )
    env = _stand_in(termination_manager=manager)
    assert is_terminated(env).tolist() == [1.0, 0.0, 0.0]


def test_randomize_pd_gains_scales_stiffness_and_damping_independently(fresh_sim):
    act = fresh_sim.actuator
    env = _stand_in(sim=fresh_sim, randomizer=fresh_sim.randomizer)
    mask = torch.tensor([True, False, True])
    torch.manual_seed(3)
    randomize_pd_gains(env, mask, scale=[0.8, 1.2])
    assert torch.equal(act.kp[1], act.kp_nominal) and torch.equal(act.kd[1], act.kd_nominal), "world 1 is untouched"
    scales = []
    for gain, nominal in ((act.kp, act.kp_nominal), (act.kd, act.kd_nominal)):
        has = nominal > 0  # the rear wheel is velocity-controlled: no stiffness
        s = gain[mask][:, has] / nominal[has]
        assert ((s >= 0.8 - 1e-6) & (s <= 1.2 + 1e-6)).all() and s.std() > 0.01, "drawn per world and actuator"
        scales.append(gain[mask] / nominal.clamp(min=1e-9))
    both = (act.kp_nominal > 0) & (act.kd_nominal > 0)
    assert not torch.allclose(scales[0][:, both], scales[1][:, both]), "stiffness and damping are drawn apart"
