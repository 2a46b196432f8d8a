"""The one parameter file of the UMV bicycle robot (serial representation, paper Fig. 1 / S1).

Links: ``bike`` (root: frame, rear hub, drive, electronics, the neck mast), ``fork``, ``front_wheel``,
``rear_wheel``, ``neck``, ``head`` and, in the Yoll version, ``yoll`` between ``bike`` and ``neck``. The
paper's fins and tie rods (the spatial linkage between head and bike) are not links here: the serial
representation drives ``q_n`` and ``q_y`` directly, their masses are lumped into ``neck``, and their
effect on the motors is the linkage of the drive groups (``DriveGroup.linkage``, ``transmission.py``).

Sources, marked on each value: [P] the paper (``shared/paper``); [D] the companion system-design
paper's public data (``rai-opensource/umv_systems_design_data_s1``: masses of its design study, gear
ratios, the 1 m table-jump trace); [E] an estimate, with its reasoning. ``docs/robot_model.md``
explains the whole model and how it was validated (``umv robot check``).

The pose with every joint at zero is the fully crouched one [P: 0.8 m tall "when fully crouched";
Table S8 starts jumps at q_n ~ 0, q_h ~ 0 and drives q_n in [0, 1.2], q_h in [-1.2, 0]]: the neck lies
folded, sloping down and back from a pivot on a mast at the front of the frame, with the head over
the middle of the bike; q_n > 0 swings the neck up (the head rises 0.63 m by the time the neck is
vertical, q_n = 2.09) and q_h = -q_n keeps the head level. That stroke is what the hardware's 1 m
table jump needs: its CoM rises from 0.52 m to ~0.94 m before the wheels leave the ground [D].

Design frame: x forward, y left, z up, robot at rest at its default pose (all joints 0) with the
root at ``spawn_height``: rear axle at (0, 0, wheel_radius), both tyres touching z = 0. Every body
frame is parallel to the design frame at the default pose; its origin is the joint that connects it
to its parent (``bike``: the rear axle). Positions below are in the design frame, SI units, radians.
"""

from __future__ import annotations

import math

from umv_lab.robot import transmission
from umv_lab.robot.types import (
    Battery,
    Box,
    ContactParams,
    DriveGroup,
    HeadCageParams,
    JointParams,
    LinkParams,
    MotorParams,
    Part,
    PDGains,
    RobotParams,
    TyreParams,
)

VERSIONS = ("locked", "yoll")
HEADS = ("box", "mesh")
ACTUATED_JOINTS = ("q_s", "q_w", "q_h", "q_n")  # action order of the paper (Table S1 D: a_s, a_w, a_h, a_n)
POSITION_JOINTS = ("q_s", "q_h", "q_n")
VELOCITY_JOINTS = ("q_w",)
FORMULATIONS = ("waypoint", "pose", "twist", "guided", "imitation")


# ----------------------------------------------------------------------------- motors, drives, battery
# [D] the 1 m table-jump trace: 56.4 V at rest while the electronics draw 2.84 A (160 W); the bus sags
# to 37.6 V at 116 A at the push-off peak: (56.4 - 37.6) / (116 - 2.8) = 0.166 ohm of source resistance.
BATTERY = Battery(
    open_circuit_voltage=56.85,  # V: 56.4 V at rest + 0.16 ohm x 2.84 A [D]
    source_resistance=0.16,  # ohm [D, computed above]
    base_load=160.0,  # W: computer, drivers, sensors at rest [D]
)
# [E] The four jumping actuators A0..A3 sit in the head [P] and are taken as identical ~100 mm outrunners
# (Kv ~100 rpm/V; no motor data is published). 80 A each was chosen with `umv robot check`: the best
# standing jump then peaks at ~4.2 kW with the bus at ~40 V (hardware 1 m table jump: 4.55 kW, 37.6 V)
# and its CoM apex (1.77 m) lands next to the design study's 1.795 m; 60 A gave 1.68 m at 3.4 kW.
JUMP_MOTOR = MotorParams(
    name="jump",
    torque_constant=0.095,  # Nm/A: Kv 100 rpm/V [E]
    resistance=0.05,  # ohm: DC-equivalent winding resistance of such a motor [E]
    current_limit=80.0,  # A: driver peak current [E]
    rotor_inertia=2.5e-4,  # kg m^2: ~0.3 kg rotor ring at 45 mm [E]
)
# Rear wheel: no-load 56.85 / (0.055 * 12) = 86 rad/s (> the 77 rad/s limit [P]); stall 0.66 * 50 = 33 Nm,
# 220 N at the tyre, ~0.95 g for 23.5 kg [E].
WHEEL_MOTOR = MotorParams(
    name="wheel", torque_constant=0.055, resistance=0.10, current_limit=50.0, rotor_inertia=7e-5
)  # [E]
# Steering: stall 0.02 * 25 * 20 = 10 Nm, no-load 114 rad/s [E].
STEERING_MOTOR = MotorParams(
    name="steering", torque_constant=0.02, resistance=0.30, current_limit=20.0, rotor_inertia=5e-6
)  # [E]

HEAD_GEAR = 450.0 / 22.0  # A2/A3 [D: the selected ratio, 20.45]
FIN_GEAR = 297.0 / 22.0  # A0/A1 [D: the selected ratio, 13.5]
# [E] Tie-rod linkage, linearised about the crouch: a neck rotation turns the fins 2.0x as much, a head
# rotation 0.7x (the fins ride on the head and push on the bike through the tie rods), and the Yoll
# motion is their difference, 1.5 rad of fin per rad of q_y. So the fins carry the neck
# (tau_n = 2.0 tau_fins) and the head pair carries q_h plus the fins' reaction on the head
# (tau_heads = tau_h - 0.35 tau_n): in a level-head push the fins give ~65 % of the work, the head
# pair ~35 %; with the fins at gear 1 the neck cannot lift the head, as the design study publishes [D].
FIN_NECK, FIN_HEAD, FIN_YOLL = 2.0, 0.7, 1.5


def _groups() -> tuple[DriveGroup, ...]:
    """The paper's six actuators A0..A5 as drive groups (Yoll version; the locked one merges A0+A1)."""
    return (
        DriveGroup("A0", JUMP_MOTOR, 1, FIN_GEAR, (("q_n", FIN_NECK), ("q_h", FIN_HEAD), ("q_y", FIN_YOLL))),
        DriveGroup("A1", JUMP_MOTOR, 1, FIN_GEAR, (("q_n", FIN_NECK), ("q_h", FIN_HEAD), ("q_y", -FIN_YOLL))),
        DriveGroup("A2+A3", JUMP_MOTOR, 2, HEAD_GEAR, (("q_h", 1.0),)),  # [P] A2, A3 move q_h directly
        DriveGroup("A4", STEERING_MOTOR, 1, 25.0, (("q_s", 1.0),)),  # harmonic/planetary [E]
        DriveGroup("A5", WHEEL_MOTOR, 1, 12.0, (("q_w", 1.0),)),  # belt + planetary [E]
    )


# Table S2 of the paper, copied exactly. q_y (Yoll) reuses the neck's values (the paper gives none).
ACTION_SCALES: dict[str, dict[str, float]] = {
    f: {"q_s": 1.0, "q_w": 15.0, "q_h": hn, "q_n": hn, "q_y": hn}
    for f, hn in (("waypoint", 0.1), ("pose", 1.5), ("twist", 0.1), ("guided", 0.1), ("imitation", 0.1))
}
PD_GAINS: dict[str, dict[str, PDGains]] = {
    f: {
        "q_s": PDGains(1.4, 0.15),
        "q_w": PDGains(0.0, 0.6),
        "q_h": PDGains(kp, kd),
        "q_n": PDGains(kp, kd),
        "q_y": PDGains(kp, kd),
    }
    for f, kp, kd in (
        ("waypoint", 140.0, 10.0),
        ("pose", 140.0, 10.0),
        ("twist", 120.0, 5.0),
        ("guided", 200.0, 5.0),
        ("imitation", 200.0, 5.0),
    )
}
NOMINAL_FORMULATION = "waypoint"  # the paper's "nominal PD gains"; these are authored in the USD drives


# ----------------------------------------------------------------------------- the robot
def _check_version(version: str) -> None:
    if version not in VERSIONS:
        raise ValueError(f"unknown robot version '{version}'; valid: {', '.join(VERSIONS)}")


def joint_names(version: str = "locked") -> tuple[str, ...]:
    """Non-root joint names of ``version``, in the paper's order (q_h, q_n, [q_y,] q_s, q_w) then q_f."""
    _check_version(version)
    return tuple(j.name for j in UMV.joints_for(version))


def actuated_joints(version: str = "locked") -> tuple[str, ...]:
    """Actuated joints in action order; the Yoll version appends q_y."""
    _check_version(version)
    return ACTUATED_JOINTS + (("q_y",) if version == "yoll" else ())


def joint_params(version: str = "locked") -> dict[str, JointParams]:
    """Joint name -> JointParams of ``version``."""
    _check_version(version)
    return {j.name: j for j in UMV.joints_for(version)}


def drive_groups(version: str = "locked") -> tuple[DriveGroup, ...]:
    """The drive groups of ``version`` (A0, A1 separate in the Yoll version, one group when locked)."""
    _check_version(version)
    return UMV.groups_for(version)


def pd_gains(formulation: str, names: tuple[str, ...] = ACTUATED_JOINTS) -> dict[str, PDGains]:
    """Joint name -> PD gains of ``formulation`` (Table S2) for ``names``."""
    if formulation not in PD_GAINS:
        raise ValueError(f"unknown formulation '{formulation}'; valid: {', '.join(FORMULATIONS)}")
    return {n: PD_GAINS[formulation][n] for n in names}


def _build() -> RobotParams:
    r = 0.15  # m: 12-inch wheel, tyre outer radius [P: 12-inch Hotwalk wheels]
    wheelbase = 0.60  # m: Specialized Hotwalk-like push bike [E]
    head_angle = math.radians(70.0)  # from horizontal: typical push-bike head angle [E]
    fork_offset = 0.02  # m: fork rake; a trail of ~3.3 cm (self-centring steering) [E]
    trail = (r * math.cos(head_angle) - fork_offset) / math.sin(head_angle)
    cot = math.cos(head_angle) / math.sin(head_angle)

    rear_axle = (0.0, 0.0, r)
    front_axle = (wheelbase, 0.0, r)
    steer_z = 0.42  # m: steering joint origin at the top of the head tube [E]
    steer = (wheelbase + trail - steer_z * cot, 0.0, steer_z)  # on the steering axis

    # Neck [E]: 0.42 m from the pivot to the head joint, folded 30 deg below the horizontal at q_n = 0.
    # A 0.63 m head stroke (hardware: CoM 0.52 -> ~0.94 m before lift-off [D]) needs
    # L (1 + sin 30 deg) = 0.63 m; the head must sit over the middle of the bike when crouched (the
    # crouched inertia [D] allows ~0.15 m off the middle): so the pivot stands on a mast at the front.
    neck_len, neck_fold = 0.42, math.radians(30.0)
    head_pivot = (0.20, 0.0, 0.53)  # m: head joint, at the bottom centre of the head when crouched
    neck_pivot = (
        head_pivot[0] + neck_len * math.cos(neck_fold),
        0.0,
        head_pivot[2] + neck_len * math.sin(neck_fold),
    )  # m: (0.564, 0, 0.74), on the mast above the head tube (and the Yoll pivot)
    # Head envelope [E]: 0.34 x 0.26 x 0.27 m, top at 0.80 m when crouched [P: 0.8 m tall], its CoM on
    # the head joint's vertical so that the head hangs level on its joint.
    head_size = (0.34, 0.26, 0.27)
    head_center = (head_pivot[0], 0.0, 0.80 - head_size[2] / 2.0)
    hx, _, hz = head_center

    neck_mid = tuple((a + b) / 2.0 for a, b in zip(neck_pivot, head_pivot))
    neck_pitch = -neck_fold  # pitch that turns a part's x axis along the neck (x down-back -> up-front)
    crown = (wheelbase + trail - 0.32 * cot, 0.0, 0.32)  # fork crown on the steering axis
    legs_mid = ((crown[0] + front_axle[0]) / 2, 0.0, (crown[2] + front_axle[2]) / 2)
    legs_len = math.hypot(crown[0] - front_axle[0], crown[2] - front_axle[2])
    legs_pitch = -math.atan2(front_axle[0] - crown[0], crown[2] - front_axle[2])  # z axis along the legs
    mast_top = neck_pivot[2] - 0.03
    mast_mid = ((neck_pivot[0] + steer[0]) / 2.0, 0.0, (mast_top + steer[2]) / 2.0)

    wheel_tyre = (r, 0.10, 0.05)  # m: tyre + rim annulus, rim radius 0.10, width 0.05 (12 x 2" tyre)
    # Masses [D: design-study defaults m_0 = 13.416 (head), m_1 = 1.635 (neck, tie rods, fins),
    # m_2 = 5.727 (bike: frame, drive, electronics, steering motor, mast, Yoll bracket)]; the rest of the
    # 23.5 kg [P], 2.722 kg, is read as fork (0.72) and wheels (0.85 front, 1.152 rear with the driven
    # pulley) [E: that reading, rather than wheels alone, puts the crouched inertia within 20 % of the
    # hardware's]. How each link's mass splits into parts is [E].
    links = (
        LinkParams(
            "bike",
            rear_axle,
            (
                Part("frame", 1.75, (0.30, 0.0, 0.40), "box", (0.40, 0.05, 0.10)),  # carbon frame + reinforcement
                Part(
                    "drive", 1.35, (0.18, 0.0, 0.37), "cylinder", (0.055, 0.0, 0.08), "y"
                ),  # rear motor, belt to the hub
                Part("rear_hub", 0.35, (0.0, 0.0, r), "box", (0.10, 0.12, 0.04)),  # dropouts, axle, belt tensioner
                Part("electronics", 1.1, (0.34, 0.0, 0.40), "box", (0.18, 0.07, 0.08)),  # motor drivers, BMS
                Part(
                    "steer_motor",
                    0.6,
                    (steer[0] - 0.02, 0.0, 0.46),
                    "cylinder",
                    (0.04, 0.0, 0.08),
                    "z",
                    -(math.pi / 2 - head_angle),
                ),  # steering actuator on the head tube
                Part("mast", 0.3, mast_mid, "box", (0.05, 0.06, mast_top - steer[2])),  # carries the neck pivot
            ),
        ),
        LinkParams(
            "yoll",
            neck_pivot,
            (Part("bracket", 0.277, neck_pivot, "box", (0.08, 0.12, 0.06)),),  # neck mount with bearings
        ),
        LinkParams(
            "fork",
            steer,
            (
                Part(
                    "steerer",
                    0.25,
                    ((steer[0] + crown[0]) / 2, 0.0, (steer[2] + crown[2]) / 2),
                    "cylinder",
                    (0.018, 0.0, 0.14),
                    "z",
                    -(math.pi / 2 - head_angle),
                ),  # steerer tube + crown
                Part("legs", 0.47, legs_mid, "box", (0.03, 0.10, legs_len), "z", legs_pitch),  # fork legs
            ),
        ),
        LinkParams(
            "front_wheel",
            front_axle,
            (
                Part("tyre_rim", 0.7, front_axle, "cylinder", wheel_tyre, "y"),  # 12" wheel: tyre, tube, rim
                Part("hub", 0.15, front_axle, "cylinder", (0.03, 0.0, 0.08), "y"),  # front hub + bearings
            ),
        ),
        LinkParams(
            "rear_wheel",
            rear_axle,
            (
                Part("tyre_rim", 0.7, rear_axle, "cylinder", wheel_tyre, "y"),  # 12" wheel: tyre, tube, rim
                Part("drive_hub", 0.452, rear_axle, "cylinder", (0.06, 0.0, 0.06), "y"),  # driven pulley, hub
            ),
        ),
        LinkParams(
            "neck",
            neck_pivot,
            (
                Part("tube", 0.85, neck_mid, "cylinder", (0.03, 0.026, neck_len), "x", neck_pitch),  # hollow neck
                Part("tie_rods", 0.45, neck_mid, "box", (neck_len, 0.16, 0.02), "x", neck_pitch),  # two tie rods
                Part("fins", 0.335, (head_pivot[0] + 0.04, 0.0, head_pivot[2] + 0.03), "box", (0.10, 0.22, 0.05)),
            ),
        ),
        LinkParams(
            "head",
            head_pivot,
            (
                Part("housing", 5.216, head_center, "box", head_size),  # roll cage, shell, harness (solid box)
                *(
                    Part(
                        f"actuator_{i}",
                        1.1,
                        (hx + sx * 0.085, sy * 0.085, hz - 0.085),
                        "cylinder",
                        (0.05, 0.0, 0.06),
                        "y",
                    )  # jump actuators A0..A3 with their gearboxes
                    for i, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1)))
                ),
                Part("battery", 2.9, (hx, 0.0, hz - 0.085), "box", (0.20, 0.10, 0.09)),  # the pack [P: in the head]
                Part("computer", 0.9, (hx, 0.0, hz + 0.08), "box", (0.12, 0.10, 0.04)),  # UP Xtreme i12, IMU [P]
            ),
        ),
    )
    groups = _groups()
    yoll_order = ("q_s", "q_w", "q_h", "q_n", "q_y")

    friction = 0.0  # Nm: nominal joint friction (the paper randomises a coefficient in U[0, 0.04])

    def _arm_fric_vel(name: str) -> tuple[float, float, float]:
        """(armature, friction, velocity limit) of an actuated joint, from the motors that move it."""
        speed = transmission.no_load_speed(groups, name, BATTERY.open_circuit_voltage)
        limit = 77.0 if name == "q_w" else round(0.95 * speed, 1)  # [P] 77 rad/s rear wheel; else 95 % no-load
        return transmission.reflected_inertia(groups, name), friction, limit

    assert set(yoll_order) == {j for g in groups for j, _ in g.linkage}
    ninf, inf = -math.inf, math.inf
    y_axis = (0.0, 1.0, 0.0)
    yoll_tilt = math.radians(30.0)  # Yoll axis: roll axis tilted up 30 deg ("partly yaws, partly rolls") [E]
    joints = (
        # head: 0 is folded (level at the crouch), q_h = -q_n keeps it level; 0.7 rad more to pitch it back [E]
        JointParams("q_h", -2.8, 0.0, *_arm_fric_vel("q_h"), "neck", "head", head_pivot, y_axis),
        # neck: 0 folded on its stop, 2.09 vertical, 2.2 a little past [E]
        JointParams("q_n", 0.0, 2.2, *_arm_fric_vel("q_n"), "yoll", "neck", neck_pivot, y_axis),
        # Yoll: +-0.5 rad [E]; the difference of A0/A1 [P]
        JointParams(
            "q_y",
            -0.5,
            0.5,
            *_arm_fric_vel("q_y"),
            "bike",
            "yoll",
            neck_pivot,
            (math.cos(yoll_tilt), 0.0, math.sin(yoll_tilt)),
        ),
        # steering: +-0.8 rad (push-bike stops) [E]; axis tilted back by 90 deg - head angle
        JointParams(
            "q_s",
            -0.8,
            0.8,
            *_arm_fric_vel("q_s"),
            "bike",
            "fork",
            steer,
            (-math.cos(head_angle), 0.0, math.sin(head_angle)),
        ),
        # rear wheel: continuous, velocity-controlled
        JointParams("q_w", ninf, inf, *_arm_fric_vel("q_w"), "bike", "rear_wheel", rear_axle, y_axis),
        # front wheel: continuous, passive (bearing friction neglected)
        JointParams("q_f", ninf, inf, 0.0, friction, None, "fork", "front_wheel", front_axle, y_axis),
    )
    return RobotParams(
        wheel_radius=r,
        wheelbase=wheelbase,
        head_angle=head_angle,
        fork_offset=fork_offset,
        spawn_height=r,  # root origin is the rear axle: wheels just touch z = 0
        tyre=TyreParams(
            radius=r,
            profile_radius=0.025,  # m: 5 cm wide tread (12 x 2" tyre)
            sections=64,  # around the wheel: ~64 measured to roll well (stack-facts)
            profile_points=9,  # across the tread: 64 x 9 = 576 hull vertices, all extreme points
        ),
        links=links,
        joints=joints,
        drive_groups=groups,
        battery=BATTERY,
        frame_boxes=(
            Box("frame", (0.30, 0.0, 0.40), (0.36, 0.06, 0.10)),  # top tube / main beam envelope
            Box("housing", (0.26, 0.0, 0.38), (0.26, 0.08, 0.08)),  # drive + electronics housing
        ),
        head_box=Box("head", head_center, head_size),
        head_cage=HeadCageParams(
            pod_width=0.085,  # m: leaves a 9 cm slot between the pods for the neck
            pod_height=0.20,  # m: pods fill the lower 3/4 of the head (actuators, battery)
            chamfer=0.03,  # m: rounded-off front/back edges that the head rolls over in a kip
            deck_thickness=0.03,  # m: top plate carrying the computer
            hoop_bar=0.025,  # m: 25 mm square roll-cage tube
            hoop_inset=0.06,  # m: hoop top rail 0.22 m long, posts slope down to the deck edges
        ),
        # Stand-ins for the paper's drop-test identification (values not published): softer than
        # MuJoCo's default solref (0.02, 1) -> solref (0.04, 0.79); priority 1 so the tyre's values win.
        tyre_contact=ContactParams(friction=1.0, ke=1000.0, kd=50.0, solimp=(0.9, 0.95, 0.005, 0.5, 2.0), priority=1),
        body_contact=ContactParams(friction=0.8),  # frame and head on ground: plastic/aluminium [E]
        # Hard stops [E]: the stiffest critically damped limit MuJoCo allows at 200 Hz (timeconst 2 dt).
        # Newton's USD default (force-space ke 1e4, kd 10) let a full-effort neck swing 1.2 rad past its stop.
        joint_stop_solref=(0.01, 1.0),
    )


UMV: RobotParams = _build()
