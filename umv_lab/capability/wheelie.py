"""Wheelie feasibility on the Yoll robot, before any training: scripted motions on the simulator.

Four probes, all on the twist formulation's PD gains (Table S2, q_y with the neck's) and the full motor model:

- ``statics``: the balance pitch over head/neck poses: the nose-up pitch that puts the whole-body CoM over the
  rear axle (and so over the rear tyre's contact), ``atan2(x_com, z_com)`` from the axle in the bike frame.
- ``lift``: from driving on both wheels at 1, 1.5 and 2 m/s, a held neck swing, head swing or rear-wheel
  speed-up (or a combination) at 0.5 s: does the front wheel leave the ground, how far does the bike pitch up?
- ``yoll``: in a wheelie at the balance pitch, a step of the q_y setpoint: the roll and yaw rates it gives.
- ``balance``: linear state feedback found by a batched cross-entropy search (``cem.py``): the rear wheel's
  torque on the pitch error (or the head's swing, in a second search with the wheel servoed at the
  commanded speed), the q_y setpoint on roll, roll rate, yaw rate, q_y and its rate, with a roll reference
  that leans into the commanded turn. The seed and the two best controllers are then run over the drive's
  tracking grid (``eval/tracking_grid.py``) from a wheelie start with a small roll offset, the wheel loop also with
  q_y held at zero and from driving on both wheels (lifted by a rear-wheel speed-up, then caught).

``python -m umv_lab.capability.wheelie [probes=statics,lift,yoll,balance] [population=24] [iterations=10]
[out=<file.json>]``. ``docs/wheelie_tasks.md`` gives the figures (2-core CPU: 14 s without ``balance``; 21 min with
population=32 iterations=16).
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass
from typing import Any

import torch

from umv_lab.capability.cli import print_json
from umv_lab.cli.options import Command, Option
from umv_lab.robot import params as robot_params
from umv_lab.sim.config import SimCfg
from umv_lab.sim.simulation import Simulation
from umv_lab.utils.math import quat_from_euler_xyz

R = robot_params.UMV.wheel_radius
CONTACT_N = 1.0  # N: a wheel or body touches something
PROBES = ("statics", "lift", "yoll", "balance")
# (name, neck setpoint [rad], head setpoint [rad] or None for level (-q_n), rear-wheel speed-up [m/s])
MANEUVERS = (
    ("neck 1.0", 1.0, None, 0.0),
    ("neck 2.0", 2.0, None, 0.0),
    ("head back -1.5", 0.0, -1.5, 0.0),
    ("neck 1.0 + head back -3.0", 1.0, -3.0, 0.0),
    ("neck 2.0 + head back -3.0", 2.0, -3.0, 0.0),
    ("wheel +4 m/s", 0.0, 0.0, 4.0),
    ("wheel +6 m/s", 0.0, 0.0, 6.0),
    ("wheel +8 m/s", 0.0, 0.0, 8.0),
    ("neck 1.0 + wheel +4 m/s", 1.0, None, 4.0),
)
LIFT_SPEEDS = (1.0, 1.5, 2.0)
# Feedback gains: (name, low, high) of each entry of a controller's parameter vector (cem.py searches [-1, 1]).
GAINS = (
    ("wheel_pitch", 0.0, 400.0),  # rad/s of rear-wheel speed setpoint above its speed per rad of pitch error
    ("wheel_pitch_rate", 0.0, 40.0),  # per rad/s of pitch rate
    ("pitch_per_speed", -0.3, 0.3),  # rad of pitch reference per m/s of forward-speed error (leans back to brake)
    ("head_pitch", -4.0, 4.0),  # rad of head setpoint per rad of pitch error
    ("head_pitch_rate", -0.6, 0.6),
    ("yoll_roll", -20.0, 20.0),  # rad of q_y setpoint per rad of roll error
    ("yoll_roll_rate", -3.0, 3.0),
    ("yoll_yaw_rate", -3.0, 3.0),  # per rad/s of yaw-rate error
    ("yoll_q", -3.0, 3.0),  # per rad of q_y itself
    ("yoll_q_rate", -0.5, 0.5),
)
# Seed: what a first, single-condition search found (wheel pitch loop 200 / 10, q_y on roll and its rate).
SEED = {"wheel_pitch": 200.0, "wheel_pitch_rate": 10.0, "yoll_roll": 6.24, "yoll_roll_rate": 1.63}
SEED.update({"yoll_yaw_rate": -0.54, "yoll_q": 1.88, "yoll_q_rate": 0.23})
WHEEL_GAINS = ("wheel_pitch", "wheel_pitch_rate", "pitch_per_speed")
YOLL_GAINS = ("yoll_roll", "yoll_roll_rate", "yoll_yaw_rate", "yoll_q", "yoll_q_rate")
SEARCH_CONDITIONS = ((1.0, -0.4), (1.0, 0.4), (1.5, 0.0), (2.0, -0.4), (2.0, 0.4), (2.5, 0.0))  # (v_c, w_c)
START_ROLL = 0.04  # rad of roll at the wheelie start (a disturbance the controller must catch)
CATCH = 0.15  # rad below the balance pitch at which a lift-up from driving hands over to the controller
LIFT_BOOST = 6.0  # m/s: the rear wheel's speed-up of the lift (``lift``: +4 m/s does not lift, +6 m/s held flips)
ENDINGS = ("held", "front down", "fell back", "fell sideways", "no lift")


def to_gains(p: torch.Tensor) -> torch.Tensor:
    """Gains ``(N, len(GAINS))`` from search parameters in ``[-1, 1]``."""
    lo = torch.tensor([g[1] for g in GAINS], device=p.device)
    hi = torch.tensor([g[2] for g in GAINS], device=p.device)
    return lo + (p + 1.0) / 2.0 * (hi - lo)


def to_params(gains: dict[str, float]) -> torch.Tensor:
    """Search parameters ``(len(GAINS),)`` of named gains (others at zero gain)."""
    out = []
    for name, lo, hi in GAINS:
        out.append(2.0 * (gains.get(name, 0.0) - lo) / (hi - lo) - 1.0)
    return torch.tensor(out).clamp(-1.0, 1.0)


def gain_index(name: str) -> int:
    return [g[0] for g in GAINS].index(name)


class WheelieRig:
    """``n`` worlds of the Yoll robot (twist gains) with scripted setpoints and the state a wheelie needs; another
    ``robot_version`` / ``formulation`` for other scripted probes (``slow_balance.py``: locked, guided)."""

    def __init__(
        self, n: int, device: str = "cpu", log: bool = False, robot_version: str = "yoll", formulation: str = "twist"
    ) -> None:
        cfg = SimCfg(num_envs=n, device=device, robot_version=robot_version, formulation=formulation)
        self.sim = Simulation(cfg, log=log)
        self.n, self.dev = n, self.sim.torch_device
        self.joints = robot_params.actuated_joints(robot_version)
        self.step_dt = self.sim.step_dt

    def _col(self, joint: str) -> int:
        return self.sim.robot.joint_index(joint)

    def reset(self, pitch: Any, roll: Any, speed: Any, q_n: Any = 0.0, q_h: Any = 0.0) -> None:
        """All worlds on the rear wheel at nose-up ``pitch`` [rad] (0: on both wheels), ``roll``, rolling at
        ``speed`` [m/s], head/neck at ``q_n``, ``q_h``; scalars or ``(n,)`` tensors."""
        n, dev = self.n, self.dev

        def full(x: Any) -> torch.Tensor:
            return torch.as_tensor(x, dtype=torch.float, device=dev).expand(n).clone()

        pitch, roll, speed = full(pitch), full(roll), full(speed)
        r = self.sim.robot
        q = torch.zeros(n, len(r.joint_names), device=dev)
        qd = torch.zeros_like(q)
        q[:, self._col("q_n")], q[:, self._col("q_h")] = full(q_n), full(q_h)
        qd[:, self._col("q_w")] = speed / R
        qd[:, self._col("q_f")] = torch.where(pitch.abs() < 1e-6, speed / R, torch.zeros_like(speed))
        pos = torch.zeros(n, 3, device=dev)
        pos[:, 2] = R
        quat = quat_from_euler_xyz(roll, -pitch, torch.zeros(n, device=dev))  # nose-up is a negative pitch
        vel = torch.stack((speed, torch.zeros_like(speed), torch.zeros_like(speed)), 1)
        self.sim.reset_envs(torch.ones(n, dtype=torch.bool, device=dev), pos, quat, vel, joint_pos=q, joint_vel=qd)

    def state(self) -> dict[str, torch.Tensor]:
        """Nose-up pitch, roll (right side down positive) and their rates, yaw rate, speeds, joints (q_y only on
        the Yoll robot), contacts."""
        r, c = self.sim.robot, self.sim.contacts
        g = r.projected_gravity
        yoll = (
            {"q_y": r.joint_pos[:, self._col("q_y")], "q_y_vel": r.joint_vel[:, self._col("q_y")]}
            if "q_y" in r.joint_names
            else {}
        )
        return {
            "pitch": torch.asin((-g[:, 0]).clamp(-1.0, 1.0)),
            "roll": torch.asin((-g[:, 1]).clamp(-1.0, 1.0)),
            "pitch_rate": -r.root_ang_vel_b[:, 1],
            "roll_rate": r.root_ang_vel_b[:, 0],
            "yaw_rate": r.root_ang_vel_w[:, 2],
            "v_x": r.root_lin_vel_b[:, 0],
            "q_w_vel": r.joint_vel[:, self._col("q_w")],
            "q_n": r.joint_pos[:, self._col("q_n")],
            "q_h": r.joint_pos[:, self._col("q_h")],
            **yoll,
            "front": c.peak[:, c.column("front_wheel")],
            "rear": c.peak[:, c.column("rear_wheel")],
            "body": torch.maximum(c.peak[:, c.column("bike")], c.peak[:, c.column("head")]),
        }

    def step(self, **setpoints: torch.Tensor | float) -> dict[str, torch.Tensor]:
        """One policy step with position setpoints of q_s, q_h, q_n, q_y and the rear wheel's speed setpoint
        ``q_w`` [rad/s] (joints not named: 0); returns the state after it."""
        pos = torch.zeros(self.n, len(self.joints), device=self.dev)
        vel = torch.zeros_like(pos)
        for joint, value in setpoints.items():
            target = vel if joint in robot_params.VELOCITY_JOINTS else pos
            target[:, self.joints.index(joint)] = torch.as_tensor(value, dtype=torch.float, device=self.dev)
        self.sim.set_joint_targets(pos, vel)
        self.sim.step()
        return self.state()

    def com_from_axle(self) -> torch.Tensor:
        """Whole-body CoM relative to the rear axle in the bike frame ``(n, 3)``."""
        from umv_lab.utils.math import quat_rotate_inverse

        r = self.sim.robot
        com = self.sim.whole_body.com(r.body_q)
        return quat_rotate_inverse(r.root_quat, com - r.root_pos)


# --------------------------------------------------------------------------------------------- statics
def statics(rig: WheelieRig) -> list[dict[str, float]]:
    """Balance pitch (CoM over the rear axle) over head/neck poses: neck 0-2.09 rad, head level or pitched."""
    poses = [(qn, qh) for qn in (0.0, 0.5, 1.0, 1.5, 2.09) for qh in (0.0, -qn, -qn - 0.7)]
    poses = list(dict.fromkeys((round(a, 2), round(b, 2)) for a, b in poses))[: rig.n]
    k = len(poses)
    pad = [poses[-1]] * (rig.n - k)
    q_n = torch.tensor([p[0] for p in poses + pad])
    q_h = torch.tensor([p[1] for p in poses + pad]).clamp(min=-2.8)
    rig.reset(0.0, 0.0, 0.0, q_n, q_h)
    com = rig.com_from_axle()
    rows = []
    for i, (qn, _) in enumerate(poses):
        x, _, z = com[i].tolist()
        rows.append(
            {"q_n": qn, "q_h": float(q_h[i]), "com_x": x, "com_z": z, "pitch_deg": math.degrees(math.atan2(x, z))}
        )
    return rows


# ------------------------------------------------------------------------------------------------ lift
def lift(rig: WheelieRig, seconds: float = 2.5, start_s: float = 0.5) -> list[dict[str, Any]]:
    """Each maneuver of :data:`MANEUVERS` at each speed of :data:`LIFT_SPEEDS`, held from ``start_s`` (crouched,
    wheel at the driving speed before): when the front wheel first left the ground with the rear wheel down,
    how long the bike stayed on its rear wheel alone (pitched up > 3 deg) and how long both wheels were off the
    ground (a hop), the peak nose-up and nose-down pitch, and whether the bike or head touched the ground."""
    cases = [(v, m) for v in LIFT_SPEEDS for m in MANEUVERS][: rig.n]
    cases += [cases[-1]] * (rig.n - len(cases))
    dev = rig.dev
    speed = torch.tensor([c[0] for c in cases], device=dev)
    neck = torch.tensor([c[1][1] for c in cases], device=dev)
    level = torch.tensor([c[1][2] is None for c in cases], device=dev)
    head = torch.tensor([c[1][2] or 0.0 for c in cases], device=dev)
    boost = torch.tensor([c[1][3] for c in cases], device=dev)
    rig.reset(0.0, 0.0, speed)
    s = rig.state()
    lifted_at = torch.full((rig.n,), -1.0, device=dev)
    peak = torch.zeros(rig.n, device=dev)
    dive = torch.zeros(rig.n, device=dev)
    up_time = torch.zeros(rig.n, device=dev)
    air_time = torch.zeros(rig.n, device=dev)
    hit = torch.zeros(rig.n, dtype=torch.bool, device=dev)
    for k in range(round(seconds / rig.step_dt)):
        t = k * rig.step_dt
        on = t >= start_s
        q_h = torch.where(level, -s["q_n"], head) if on else 0.0
        s = rig.step(q_n=neck if on else 0.0, q_h=q_h, q_w=(speed + (boost if on else 0.0)) / R)
        up = (s["front"] < CONTACT_N) & (s["rear"] > CONTACT_N) & (s["pitch"] > 0.05)
        lifted_at = torch.where(up & (lifted_at < 0), torch.full_like(lifted_at, t + rig.step_dt), lifted_at)
        up_time += up.float() * rig.step_dt
        air_time += ((s["front"] < CONTACT_N) & (s["rear"] < CONTACT_N)).float() * rig.step_dt
        peak = torch.maximum(peak, s["pitch"])
        dive = torch.minimum(dive, s["pitch"])
        hit |= s["body"] > CONTACT_N
    k = len(LIFT_SPEEDS) * len(MANEUVERS)
    return [
        {
            "speed": c[0],
            "maneuver": c[1][0],
            "front_up_at_s": round(float(lifted_at[i]), 2),
            "rear_wheel_only_s": round(float(up_time[i]), 2),
            "airborne_s": round(float(air_time[i]), 2),
            "peak_pitch_deg": round(math.degrees(float(peak[i])), 1),
            "peak_nose_down_deg": round(-math.degrees(float(dive[i])), 1),
            "body_or_head_hit": bool(hit[i]),
        }
        for i, c in enumerate(cases[:k])
    ]


# ------------------------------------------------------------------------------------------------ yoll
def yoll_step(rig: WheelieRig, balance_pitch: float, window_s: float = 0.1) -> list[dict[str, float]]:
    """In a wheelie at ``balance_pitch`` (1.5 m/s, the seed's wheel pitch loop holding it), a q_y setpoint step
    at 0.2 s: bike roll angle, peak roll and yaw rates within ``window_s`` of the step, and q_y then."""
    steps = (0.1, 0.25, 0.5)
    target = torch.tensor([steps[i % len(steps)] for i in range(rig.n)], device=rig.dev)
    rig.reset(balance_pitch, 0.0, 1.5)
    s = rig.state()
    kp, kd = SEED["wheel_pitch"], SEED["wheel_pitch_rate"]
    peak_roll_rate = torch.zeros(rig.n, device=rig.dev)
    peak_yaw_rate = torch.zeros(rig.n, device=rig.dev)
    start, end = round(0.2 / rig.step_dt), round((0.2 + window_s) / rig.step_dt)
    for k in range(end):
        wheel = s["q_w_vel"] + kp * (balance_pitch - s["pitch"]) - kd * s["pitch_rate"]
        s = rig.step(q_w=wheel, q_y=target if k >= start else 0.0)
        if k >= start:
            peak_roll_rate = torch.where(s["roll_rate"].abs() > peak_roll_rate.abs(), s["roll_rate"], peak_roll_rate)
            peak_yaw_rate = torch.where(s["yaw_rate"].abs() > peak_yaw_rate.abs(), s["yaw_rate"], peak_yaw_rate)
    return [
        {
            "q_y_step": steps[i],
            "roll_deg": round(math.degrees(float(s["roll"][i])), 2),
            "peak_roll_rate": round(float(peak_roll_rate[i]), 2),
            "peak_yaw_rate": round(float(peak_yaw_rate[i]), 2),
            "q_y": round(float(s["q_y"][i]), 2),
        }
        for i in range(min(len(steps), rig.n))
    ]


# --------------------------------------------------------------------------------------------- balance
@dataclass
class BalanceRun:
    """Per-world outcome of :func:`run_controller`: hold time, mean tracking errors after 2 s, the reason."""

    held_s: torch.Tensor
    lin_vel_error: torch.Tensor
    yaw_rate_error: torch.Tensor
    ended: list[str]


def controller(
    s: dict[str, torch.Tensor], g: torch.Tensor, cmd: torch.Tensor, pitch0: float, wheel_servo: torch.Tensor
):
    """Setpoints of the linear wheelie controller with gains ``g (N, len(GAINS))`` for commands ``cmd (N, 2)``.

    Pitch: the rear wheel's speed setpoint is its speed plus ``k_p (theta_ref - theta) - k_d theta_dot`` (a
    torque through the wheel's PD), ``theta_ref = pitch0 + k_v (v_x - v_c)``; where ``wheel_servo`` the wheel
    is instead servoed at the commanded speed and only the head swings on the pitch error. Roll: the q_y
    setpoint is linear in the roll error against ``phi_ref = -atan(v_c w_c / g)`` (leaning into the turn),
    roll rate, yaw-rate error, q_y and its rate."""
    col = {name: g[:, i] for i, (name, _, _) in enumerate(GAINS)}
    v_c, w_c = cmd[:, 0], cmd[:, 1]
    ref = pitch0 + (col["pitch_per_speed"] * (s["v_x"] - v_c)).clamp(-0.2, 0.2)
    err = ref - s["pitch"]
    torque = s["q_w_vel"] + col["wheel_pitch"] * err - col["wheel_pitch_rate"] * s["pitch_rate"]
    wheel = torch.where(wheel_servo, v_c / R, torque)
    head = -(col["head_pitch"] * err - col["head_pitch_rate"] * s["pitch_rate"])
    roll_ref = -torch.atan(v_c * w_c / 9.81)
    q_y = (
        col["yoll_roll"] * (s["roll"] - roll_ref)
        + col["yoll_roll_rate"] * s["roll_rate"]
        + col["yoll_yaw_rate"] * (s["yaw_rate"] - w_c)
        + col["yoll_q"] * s["q_y"]
        + col["yoll_q_rate"] * s["q_y_vel"]
    )
    return {"q_w": wheel, "q_h": head.clamp(-2.8, 0.0), "q_y": q_y.clamp(-0.7, 0.7)}


def run_controller(
    rig: WheelieRig,
    gains: torch.Tensor,
    cmd: torch.Tensor,
    wheel_servo: torch.Tensor,
    pitch0: float,
    seconds: float,
    roll0: torch.Tensor | float = START_ROLL,
    settle_s: float = 2.0,
    lift_boost: float | None = None,
    lift_s: float = 2.0,
) -> BalanceRun:
    """Every world from a wheelie at ``pitch0`` rolling at its commanded speed, under :func:`controller`, until
    the front wheel comes down, the bike pitches past 1.2 rad or rolls past 0.6 rad, or the bike/head touch.

    With ``lift_boost`` [m/s] every world starts driving on both wheels instead: the rear wheel's speed setpoint
    is the command plus ``lift_boost`` until the bike has pitched up to ``pitch0 - CATCH`` (the front wheel down
    until then is no failure), then the controller takes over; no catch by ``lift_s`` ends the world too."""
    lifting = lift_boost is not None
    rig.reset(0.0 if lifting else pitch0, roll0, cmd[:, 0])
    s = rig.state()
    caught = torch.full((rig.n,), not lifting, dtype=torch.bool, device=rig.dev)
    alive = torch.ones(rig.n, dtype=torch.bool, device=rig.dev)
    held = torch.zeros(rig.n, device=rig.dev)
    err = torch.zeros(rig.n, 2, device=rig.dev)
    count = torch.zeros(rig.n, device=rig.dev)
    reason = torch.zeros(rig.n, dtype=torch.long, device=rig.dev)  # index into ENDINGS
    settle = round(settle_s / rig.step_dt)
    for k in range(round(seconds / rig.step_dt)):
        setpoints = controller(s, gains, cmd, pitch0, wheel_servo)
        if lifting:
            setpoints["q_w"] = torch.where(caught, setpoints["q_w"], (cmd[:, 0] + lift_boost) / R)
            setpoints["q_y"] = torch.where(caught, setpoints["q_y"], torch.zeros_like(setpoints["q_y"]))
        s = rig.step(**setpoints)
        caught |= s["pitch"] >= pitch0 - CATCH
        front, back = (s["front"] > CONTACT_N) & caught, s["pitch"] > 1.2
        side = (s["roll"].abs() > 0.6) | (s["body"] > CONTACT_N)
        late = ~caught & ((k + 1) * rig.step_dt >= lift_s)
        why = torch.where(front, 1, torch.where(back, 2, torch.where(side, 3, torch.where(late, 4, 0))))
        reason = torch.where(alive & (why > 0), why, reason)
        alive &= why == 0
        held += (alive & caught).float() * rig.step_dt
        if k >= settle:
            measured = torch.stack((s["v_x"], s["yaw_rate"]), 1)
            err += (measured - cmd).abs() * alive.unsqueeze(1)
            count += alive.float()
    err = err / count.clamp(min=1).unsqueeze(1)
    return BalanceRun(held, err[:, 0], err[:, 1], [ENDINGS[i] for i in reason.tolist()])


def search_balance(rig: WheelieRig, pitch0: float, iterations: int, seconds: float = 4.0, seed: int = 0) -> dict:
    """Two cross-entropy searches in one simulation: design 0 balances pitch with the rear wheel, design 1 with
    the head alone (wheel servoed at the commanded speed); both roll through q_y. Every candidate runs the
    :data:`SEARCH_CONDITIONS`; its score is the mean hold time less the tracking errors."""
    from umv_lab.capability.cem import cross_entropy_search

    conds = torch.tensor(SEARCH_CONDITIONS, device=rig.dev)
    c = conds.shape[0]
    per = rig.n // (2 * c)
    if per < 4:
        raise ValueError(f"balance search: population {rig.n} too small for 2 designs x {c} conditions x 4")
    used = 2 * per * c
    wheel_idx = torch.tensor([gain_index(n) for n in WHEEL_GAINS], device=rig.dev)
    servo = torch.zeros(rig.n, dtype=torch.bool, device=rig.dev)
    servo[per * c : used] = True
    cmd = torch.zeros(rig.n, 2, device=rig.dev)
    cmd[:used] = conds.repeat(2 * per, 1)

    def evaluate(p: torch.Tensor) -> torch.Tensor:  # (2 * per, dim), design-major
        g = to_gains(p)
        g[per:, wheel_idx] = 0.0  # design 1: no wheel pitch loop
        full = torch.zeros(rig.n, len(GAINS), device=rig.dev)
        full[:used] = g.repeat_interleave(c, 0)
        run = run_controller(rig, full, cmd, servo, pitch0, seconds)
        score = run.held_s - 0.5 * run.lin_vel_error - 0.5 * run.yaw_rate_error
        return score[:used].view(2 * per, c).mean(1)

    init = to_params(SEED).to(rig.dev).expand(2, -1).clone()
    init[1, wheel_idx] = to_params({})[wheel_idx.cpu()].to(rig.dev)
    res = cross_entropy_search(
        evaluate, 2, len(GAINS), per, iterations, max(3, per // 4), 0.3, seed=seed, device=rig.dev, init_mean=init
    )
    gains = to_gains(res.best_params)
    gains[1, wheel_idx] = 0.0
    return {"gains": gains, "scores": res.best_score.tolist(), "seconds": seconds}


def grid_check(rig: WheelieRig, gains: torch.Tensor, pitch0: float, seconds: float = 8.0) -> dict[str, Any]:
    """The searched controllers ``(2, len(GAINS))`` over the drive's tracking grid, from a wheelie start at
    ``pitch0`` with a roll of +-:data:`START_ROLL`: the seed, the wheel pitch loop, the head pitch loop, the wheel
    pitch loop with q_y held at zero, and the wheel pitch loop from driving on both wheels (lifted by
    :data:`LIFT_BOOST`)."""
    from umv_lab.eval import tracking_grid

    grid = torch.tensor(tracking_grid.grid(), device=rig.dev)
    no_yoll = gains[0].clone()
    no_yoll[[gain_index(n) for n in YOLL_GAINS]] = 0.0
    seed = to_gains(to_params(SEED).to(rig.dev)[None])[0]
    variants = [
        ("seed (searched straight ahead at 1.5 m/s)", seed, False, None),
        ("wheel pitch loop", gains[0], False, None),
        ("head pitch loop", gains[1], True, None),
        ("wheel pitch loop, q_y held at 0", no_yoll, False, None),
        ("wheel pitch loop, from driving", gains[0], False, LIFT_BOOST),
    ]
    cells = grid.shape[0]
    per = rig.n // cells
    if per < 1:
        raise ValueError(f"grid check: population {rig.n} < the grid's {cells} cells")
    used = per * cells
    cmd = torch.zeros(rig.n, 2, device=rig.dev)
    cmd[:used] = grid.repeat(per, 1)
    roll0 = START_ROLL * (1 - 2 * (torch.arange(rig.n, device=rig.dev) % 2)).float()
    out: dict[str, Any] = {}
    for name, g, servo, boost in variants:
        run = run_controller(
            rig,
            g.expand(rig.n, -1),
            cmd,
            torch.full((rig.n,), servo, dtype=torch.bool, device=rig.dev),
            pitch0,
            seconds,
            roll0,
            lift_boost=boost,
        )
        held, ended = run.held_s[:used], run.ended[:used]
        ok = torch.tensor([e == "held" for e in ended], device=rig.dev)
        cube = held.view(per, len(tracking_grid.SPEEDS), len(tracking_grid.YAW_RATES))
        by_speed, by_yaw = cube.mean((0, 2)), cube.mean((0, 1))
        out[name] = {
            "held_full_episode": float(ok.float().mean()),
            "mean_held_s": float(held.mean()),
            "mean_held_s_by_speed": dict(zip(map(str, tracking_grid.SPEEDS), [round(float(x), 2) for x in by_speed])),
            "mean_held_s_by_yaw_rate": dict(
                zip(map(str, tracking_grid.YAW_RATES), [round(float(x), 2) for x in by_yaw])
            ),
            "lin_vel_error_of_held": float(run.lin_vel_error[:used][ok].mean()) if ok.any() else None,
            "yaw_rate_error_of_held": float(run.yaw_rate_error[:used][ok].mean()) if ok.any() else None,
            "ended": {k: ended.count(k) for k in sorted(set(ended))},
        }
    out["seconds"] = seconds
    out["episodes_per_variant"] = used
    return out


def run_probe(
    probes: tuple[str, ...] = PROBES, population: int = 24, iterations: int = 10, device: str = "cpu"
) -> dict:
    """The chosen probes' figures (printed as JSON by ``__main__``)."""
    t0 = time.time()
    out: dict[str, Any] = {}
    small = WheelieRig(max(population, len(LIFT_SPEEDS) * len(MANEUVERS), 15), device)
    rows = statics(small)
    out["statics"] = rows if "statics" in probes else None
    pitch0 = math.radians(rows[0]["pitch_deg"])  # crouched: the pose the wheelie tasks start from
    if "lift" in probes:
        out["lift"] = lift(small)
    if "yoll" in probes:
        out["yoll"] = yoll_step(small, pitch0)
    if "balance" in probes:
        big = WheelieRig(max(2 * len(SEARCH_CONDITIONS) * population, 75), device)
        found = search_balance(big, pitch0, iterations)
        out["balance_search"] = {
            "designs": ["wheel pitch loop", "head pitch loop (wheel servoed at v_c)"],
            "scores": found["scores"],
            "gains": [dict(zip([g[0] for g in GAINS], [round(float(x), 3) for x in row])) for row in found["gains"]],
        }
        out["balance_grid"] = grid_check(big, found["gains"], pitch0)
    out["balance_pitch_deg"] = math.degrees(pitch0)
    out["seconds"] = round(time.time() - t0, 1)
    return {k: v for k, v in out.items() if v is not None}


OPTIONS = Command(
    "wheelie probe",
    (
        Option("probes", "strs", list(PROBES), f"which probes: {', '.join(PROBES)}"),
        Option("population", "int", 24, "balance search: candidates per design", positive=True),
        Option("iterations", "int", 10, "balance search iterations", positive=True),
        Option("out", help="also write the figures to this JSON file"),
    ),
    usage="[name=value ...]",
    program="python -m umv_lab.capability.wheelie",
)


def main(argv: list[str]) -> int:
    """Print the probes' figures as JSON (and write them to ``out``)."""
    opts = OPTIONS.parse_or_usage(argv)
    if opts is None:
        return 2
    unknown = sorted(set(opts["probes"]) - set(PROBES))
    if unknown:
        print(f"wheelie probe: unknown probes {unknown}; valid: {', '.join(PROBES)}", file=sys.stderr)
        return 2
    result = run_probe(tuple(opts["probes"]), opts["population"], opts["iterations"])
    print_json(result, opts["out"])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
