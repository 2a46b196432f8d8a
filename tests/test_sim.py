"""The simulation layer: contact, actuators, resets, randomisation, obstacles (CPU, graph-captured)."""

from __future__ import annotations

import itertools
import math

import pytest
import torch

from umv_lab.robot import params
from umv_lab.robot.params import UMV
from umv_lab.utils.math import quat_from_euler_xyz

G = 9.81
ACT = params.ACTUATED_JOINTS  # q_s, q_w, q_h, q_n


def _targets(n: int, **kw: float) -> tuple[torch.Tensor, torch.Tensor]:
    pos, vel = torch.zeros(n, 4), torch.zeros(n, 4)
    for j, v in kw.items():
        (vel if j in params.VELOCITY_JOINTS else pos)[:, ACT.index(j)] = v
    return pos, vel


def _place(sim, height: float = 0.0, roll: float = 0.0, mask=None) -> None:
    n = sim.num_envs
    mask = torch.ones(n, dtype=torch.bool) if mask is None else mask
    pos = torch.zeros(n, 3)
    pos[:, 2] = UMV.spawn_height + height
    quat = quat_from_euler_xyz(torch.full((n,), roll), torch.zeros(n), torch.zeros(n))
    sim.reset_envs(mask, pos, quat)


def _roll(sim) -> torch.Tensor:
    g = sim.robot.projected_gravity
    return torch.atan2(g[:, 1], -g[:, 2])


def _wheel_force(sim) -> torch.Tensor:
    c = sim.contacts
    return c.force[:, c.column("front_wheel"), 2] + c.force[:, c.column("rear_wheel"), 2]


def test_model_mass_and_layout(fresh_sim):
    sim = fresh_sim
    mass = sim.model.body_mass.numpy().reshape(3, -1).sum(1)
    assert mass == pytest.approx([23.5] * 3, abs=1e-3)
    assert set(sim.robot.joint_names) == {"q_h", "q_n", "q_s", "q_w", "q_f"}
    assert sim.contacts.bodies == ("bike", "head", "front_wheel", "rear_wheel")


def test_upright_rests_on_both_wheels_with_its_weight(fresh_sim):
    sim = fresh_sim
    for _ in range(50):  # 1 s: a perfectly symmetric bike at rest stays balanced
        sim.step()
    w = _wheel_force(sim)
    assert w == pytest.approx([23.5 * G] * 3, rel=0.03)
    c = sim.contacts
    assert (c.force[:, c.column("front_wheel"), 2] > 30).all() and (c.force[:, c.column("rear_wheel"), 2] > 30).all()
    assert (c.peak[:, c.column("head")] == 0).all() and (c.peak[:, c.column("bike")] == 0).all()
    assert _roll(sim).abs().max() < 0.01
    assert sim.robot.root_pos[:, 2] == pytest.approx([UMV.spawn_height] * 3, abs=0.01)


def test_let_go_it_topples_without_blowing_up(fresh_sim):
    sim = fresh_sim
    _place(sim, roll=0.05)
    lowest = math.inf
    for _ in range(150):  # 3 s
        sim.step()
        assert torch.isfinite(sim.robot.body_q).all()
        lowest = min(lowest, float(sim.robot.body_pos[..., 2].min()))
    assert (_roll(sim).abs() > 1.0).all(), "an unpowered bicycle at rest must fall over"
    assert lowest > -0.02, "a body sank through the ground"
    assert sim.robot.root_lin_vel_w.norm(dim=1).max() < 0.5, "it should come to rest on its side"
    c = sim.contacts
    lying = c.peak[:, [c.column("head"), c.column("bike")]].sum(1)
    assert (lying > 0).all(), "fallen over, the head or frame must touch the ground"


def _airborne(sim, seconds: float, **targets: float) -> None:
    _place(sim, height=3.0)
    sim.set_joint_targets(*_targets(sim.num_envs, **targets))
    for _ in range(int(seconds / sim.step_dt)):
        sim.step()


def test_position_joints_hold_their_targets(fresh_sim):
    sim = fresh_sim
    _airborne(sim, 0.5, q_s=0.3, q_h=-0.5, q_n=0.6)
    r = sim.robot
    for joint, target in (("q_s", 0.3), ("q_h", -0.5), ("q_n", 0.6)):
        assert r.joint_pos[:, r.joint_index(joint)] == pytest.approx([target] * 3, abs=0.03), joint


def test_steering_turns_freely_to_both_sides(fresh_sim):
    sim = fresh_sim
    for target in (0.7, -0.7):
        _airborne(sim, 0.5, q_s=target)
        q = sim.robot.joint_pos[:, sim.robot.joint_index("q_s")]
        assert q == pytest.approx([target] * 3, abs=0.03), "the front end rubs something"


def test_rear_wheel_tracks_velocity_targets(fresh_sim):
    sim = fresh_sim
    for target in (20.0, -10.0):
        _airborne(sim, 0.5, q_w=target)
        qd = sim.robot.joint_vel[:, sim.robot.joint_index("q_w")]
        assert qd == pytest.approx([target] * 3, abs=1.0)


def test_drop_gives_wheel_force_spike_and_settles(fresh_sim):
    sim = fresh_sim
    _place(sim, height=0.3)
    peak = torch.zeros(3)
    c = sim.contacts
    for _ in range(60):
        sim.step()
        assert torch.isfinite(sim.robot.body_q).all()
        peak = torch.maximum(peak, c.peak[:, c.column("front_wheel")] + c.peak[:, c.column("rear_wheel")])
    weight = 23.5 * G
    assert (peak > 2.0 * weight).all(), f"landing from 0.3 m should spike well above the weight, got {peak}"
    assert (peak < 40 * weight).all()
    assert _wheel_force(sim) == pytest.approx([weight] * 3, rel=0.05)
    assert sim.robot.root_pos[:, 2] == pytest.approx([UMV.spawn_height] * 3, abs=0.02)


def test_masked_reset_restores_chosen_worlds_and_leaves_others(fresh_sim):
    sim = fresh_sim
    torch.manual_seed(0)
    pos, vel = _targets(3, q_s=0.2, q_w=15.0, q_h=-0.3, q_n=0.4)
    start_q = sim.robot.joint_q.clone()
    trajectory = []
    sim.set_joint_targets(pos, vel)
    for _ in range(15):
        sim.step()
        trajectory.append(sim.robot.joint_q.clone())
    before = sim.robot.joint_q.clone(), sim.robot.joint_qd.clone()
    mask = torch.tensor([False, True, False])
    sim.reset_envs(mask, start_q[:, 0:3], start_q[:, 3:7])
    q, qd = sim.robot.joint_q, sim.robot.joint_qd
    assert torch.equal(q[0], before[0][0]) and torch.equal(q[2], before[0][2]), "untouched worlds changed"
    assert torch.equal(qd[0], before[1][0]) and torch.equal(qd[2], before[1][2])
    assert torch.equal(q[1], start_q[1]) and torch.all(qd[1] == 0)
    sim.set_joint_targets(pos, vel)
    for k in range(15):  # the reset world replays its first 15 steps
        sim.step()
        assert sim.robot.joint_q[1] == pytest.approx(trajectory[k][1], abs=1e-4)


def _scenario(sim, steps: int = 15) -> torch.Tensor:
    """Drive off from rest with all joints moving; returns the final state of each world."""
    sim.reset_all_to_default()
    sim.set_joint_targets(*_targets(3, q_s=0.3, q_w=25.0, q_h=-0.4, q_n=0.5))
    peak = torch.zeros(3)
    for _ in range(steps):
        sim.step()
        peak = torch.maximum(peak, sim.contacts.peak.sum(1))
    r = sim.robot
    return torch.cat((r.joint_q, r.joint_qd, sim.actuator.tau, peak.unsqueeze(1) * 1e-3), dim=1)


RANDOMIZATIONS = {
    "friction": lambda r, m: r.set_friction(m, torch.tensor([1.0, 0.1, 1.0])),
    "mass": lambda r, m: r.set_mass_scale(m, torch.tensor([1.0, 1.1, 1.0]).unsqueeze(1)),
    "com": lambda r, m: r.set_com_offset(m, torch.tensor([0.0, 0.02, 0.0]).view(3, 1, 1).expand(3, 6, 3)),
    "motor_strength": lambda r, m: r.set_motor_strength(m, torch.tensor([1.0, 0.85, 1.0]).unsqueeze(1).expand(3, 4)),
    "pd_gains": lambda r, m: r.set_pd_gain_scale(m, *(torch.tensor([1.0, 1.15, 1.0]).unsqueeze(1).expand(3, 4),) * 2),
    "joint_friction": lambda r, m: r.set_joint_friction(m, torch.tensor([0.0, 0.04, 0.0]).unsqueeze(1).expand(3, 5)),
    "action_delay": lambda r, m: r.set_action_delay(m, torch.tensor([0, 1, 0])),
    "gear_ratios": lambda r, m: r.set_gear_ratios(
        m, r.sim.actuator.gear_nominal * torch.tensor([1.0, 0.8, 1.0]).unsqueeze(1)
    ),  # design studies: the envelope and the reflected rotor inertia
}


@pytest.mark.parametrize("name", list(RANDOMIZATIONS))
def test_each_randomisation_changes_only_its_world(fresh_sim, name):
    sim = fresh_sim
    baseline = _scenario(sim)
    assert torch.allclose(baseline[0], baseline[1], atol=1e-5) and torch.allclose(baseline[0], baseline[2], atol=1e-5)
    RANDOMIZATIONS[name](sim.randomizer, torch.tensor([False, True, False]))
    RANDOMIZATIONS[name](sim.randomizer, torch.tensor([False, True, False]))  # twice: scales must not compound
    changed = _scenario(sim)
    assert torch.allclose(changed[0], baseline[0], atol=1e-5), "world 0 changed"
    assert torch.allclose(changed[2], baseline[2], atol=1e-5), "world 2 changed"
    assert (changed[1] - baseline[1]).abs().max() > 1e-3, f"{name} did not reach the solver"


def test_torque_limit_falls_with_speed_along_the_curve(fresh_sim):
    from umv_lab.robot import transmission

    sim = fresh_sim
    groups = params.drive_groups()
    wheel = next(g for g in groups if g.ratio("q_w"))
    _place(sim, height=3.0)
    col = ACT.index("q_w")
    sim.set_joint_targets(*_targets(3, q_w=200.0))  # far beyond reach: always torque-limited
    speeds, limits, volts = [], [], []
    for _ in range(25):
        sim.step()
        speeds.append(float(sim.robot.joint_vel[0, sim.robot.joint_index("q_w")]))
        limits.append(float(sim.actuator.tau_limit[0, col]))
        volts.append(float(sim.actuator.bus_voltage[0]))
        assert float(sim.actuator.tau[0, col]) <= limits[-1] + 1e-4
    stall = transmission.stall_torque(groups, ACT, "q_w")
    corner = (max(volts) - wheel.motor.resistance * wheel.motor.current_limit) / wheel.torque_per_amp
    assert speeds[-1] > corner + 2.0, "the wheel should spin past the corner speed"
    assert min(volts) < UMV.battery.open_circuit_voltage - 0.5, "drawing current sags the bus"
    # the envelope is read at the last substep's speed and bus voltage, the joint speed at the end of the step
    for w, lim, v in zip(speeds[5:], limits[5:], volts[5:]):
        assert lim == pytest.approx(transmission.torque_limit(groups, ACT, "q_w", w, v), abs=0.05 * stall)
    assert limits[-1] < 0.5 * stall
    assert all(b <= a + 1e-3 for a, b in itertools.pairwise(limits[5:])), "limit must fall as speed rises"


def test_electrical_power_balances_mechanical_power_and_losses(fresh_sim):
    """Battery power = base load + sum over motors of (torque x speed + copper loss); the bus sags with it."""
    sim = fresh_sim
    act = sim.actuator
    _place(sim, height=3.0)
    sim.set_joint_targets(*_targets(3, q_w=60.0, q_n=1.5, q_h=-1.0))
    for _ in range(5):
        sim.step()
    i, w = act.current, act.motor_speed
    copper = (act.count * act.resistance * i.square()).sum(1)
    shaft = (act.count * act.torque_constant * i * w).sum(1)
    assert act.electrical_power == pytest.approx((UMV.battery.base_load + shaft + copper).tolist(), rel=1e-3)
    assert shaft == pytest.approx(act.mechanical_power.tolist(), rel=0.02, abs=5.0)  # same work, joint side
    v = act.bus_voltage
    expected = UMV.battery.open_circuit_voltage - UMV.battery.source_resistance * act.electrical_power / v
    assert v == pytest.approx(expected.tolist(), abs=0.02)
    assert (act.peak_power >= act.electrical_power - 1e-3).all() and (act.min_voltage <= v + 1e-4).all()


def test_obstacles_of_different_heights_support_the_robot_at_their_height():
    from umv_lab.sim.config import SimCfg
    from umv_lab.sim.simulation import Simulation

    sim = Simulation(SimCfg(num_envs=3, device="cpu", num_obstacles=1), log=False)
    tops = torch.tensor([0.1, 0.25, 0.4])
    everyone = torch.ones(3, dtype=torch.bool)
    center = torch.zeros(3, 1, 3)
    center[:, 0, 0] = 0.3  # under both wheels (wheelbase 0.6 m)
    center[:, 0, 2] = tops / 2 - 0.25  # a box from 0.25 m below the ground up to its top
    half = torch.zeros(3, 1, 3)
    half[:, 0] = torch.stack((torch.full((3,), 1.0), torch.full((3,), 0.5), tops / 2 + 0.25), dim=1)
    sim.obstacles.set_boxes(everyone, center, half)
    heights = sim.obstacles.height_at(torch.tensor([[[0.0, 0.0], [0.6, 0.0], [2.0, 0.0]]]).expand(3, 3, 2))
    assert heights[:, :2] == pytest.approx(tops.unsqueeze(1).expand(3, 2), abs=1e-6)
    assert (heights[:, 2] == 0).all()
    pos = torch.zeros(3, 3)
    pos[:, 2] = tops + UMV.spawn_height + 0.02
    sim.reset_envs(everyone, pos, torch.tensor([0.0, 0.0, 0.0, 1.0]).expand(3, 4))
    for _ in range(50):
        sim.step()
    assert sim.robot.root_pos[:, 2] == pytest.approx((tops + UMV.spawn_height).tolist(), abs=0.01)
    assert _wheel_force(sim) == pytest.approx([23.5 * G] * 3, rel=0.05), "each table carries its robot"


def test_mass_scale_reaches_mujoco_per_world(fresh_sim):
    sim = fresh_sim
    sim.randomizer.set_mass_scale(torch.tensor([False, True, False]), torch.tensor([1.0, 1.1, 1.0]).unsqueeze(1))
    per_world = sim.solver.mjw_model.body_mass.numpy().reshape(3, -1).sum(1)
    assert per_world == pytest.approx([23.5, 23.5 * 1.1, 23.5], abs=1e-3)
    sim.randomizer.set_mass_scale(torch.ones(3, dtype=torch.bool), torch.ones(3, 1))
    assert sim.solver.mjw_model.body_mass.numpy().reshape(3, -1).sum(1) == pytest.approx([23.5] * 3, abs=1e-3)


def test_yoll_joint_is_the_fin_motors_difference():
    """In the Yoll robot a q_y command drives A0 and A1 against each other, a q_n command with each other."""
    from umv_lab.sim.config import SimCfg
    from umv_lab.sim.simulation import Simulation

    sim = Simulation(SimCfg(num_envs=2, device="cpu", robot_version="yoll", formulation="twist"), log=False)
    act, r = sim.actuator, sim.robot
    assert act.group_names == ("A0", "A1", "A2+A3", "A4", "A5")
    pos = torch.zeros(2, 3)
    pos[:, 2] = 3.0  # airborne
    sim.reset_envs(torch.ones(2, dtype=torch.bool), pos, torch.tensor([0.0, 0.0, 0.0, 1.0]).expand(2, 4))
    targets = torch.zeros(2, 5)
    targets[0, act.joint_names.index("q_y")] = 0.3
    targets[1, act.joint_names.index("q_n")] = 0.5
    sim.set_joint_targets(targets, torch.zeros(2, 5))
    sim.step()
    a0, a1 = act.current[:, 0], act.current[:, 1]
    assert a0[0] * a1[0] < 0 and float(a0[0]) == pytest.approx(-float(a1[0]), rel=1e-3)
    assert a0[1] * a1[1] > 0 and float(a0[1]) == pytest.approx(float(a1[1]), rel=1e-3)
    for _ in range(24):
        sim.step()
    assert float(r.joint_pos[0, r.joint_index("q_y")]) == pytest.approx(0.3, abs=0.05)
    assert float(r.joint_pos[1, r.joint_index("q_n")]) == pytest.approx(0.5, abs=0.05)
