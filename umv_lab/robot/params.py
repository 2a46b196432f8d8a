"""The one parameter file of the UMV bicycle robot (serial representation, paper Fig. 1 / S1).

Links: ``bike`` (root: frame, rear hub, drive, electronics), ``fork``, ``front_wheel``, ``rear_wheel``,
``neck``, ``head`` and, in the Yoll version, ``yoll`` between ``bike`` and ``neck``. The paper's fins and
tie rods (the parallel linkage that drives the neck and the Yoll motion) are omitted: the serial
representation drives ``q_n`` and ``q_y`` directly, and their masses are lumped into ``head``/``neck``.

Published facts matched here: 23.5 kg; 0.8 m tall crouched (joints zero); CoM ~0.52 m at rest;
12-inch wheels (tyre radius 0.15 m); Specialized Hotwalk push-bike frame; rear-wheel velocity limit
77 rad/s; 14S battery (~56 V); ~130 A / 4.6 kW peak in a kip up; action scales and PD gains of
Table S2. Everything else (masses, lengths, limits, motor constants, contact) is a plausible choice,
commented where it is made.

Design frame: x forward, y left, z up, robot at rest at its default pose (all joints 0) with the
root at ``spawn_height``: rear axle at (0, 0, wheel_radius), both tyres touching z = 0. Every body
frame is parallel to the design frame at the default pose; its origin is the joint that connects it
to its parent (``bike``: the rear axle). Positions below are in the design frame, SI units, radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

Vec3 = tuple[float, float, float]

VERSIONS = ("locked", "yoll")
HEADS = ("box", "mesh")
ACTUATED_JOINTS = ("q_s", "q_w", "q_h", "q_n")  # action order of the paper (Table S1 D: a_s, a_w, a_h, a_n)
POSITION_JOINTS = ("q_s", "q_h", "q_n")
VELOCITY_JOINTS = ("q_w",)
FORMULATIONS = ("waypoint", "pose", "twist", "guided", "imitation")


# ----------------------------------------------------------------------------- motors and gains
@dataclass(frozen=True)
class MotorParams:
    """Electromechanical limits of one actuated joint (lumped: one motor + gearbox per serial joint)."""

    bus_voltage: float  # V (14S battery, ~56 V)
    current_limit: float  # A, peak phase current
    torque_constant: float  # Nm/A at the motor shaft (= back-EMF constant V*s/rad)
    gear_ratio: float  # joint speed = motor speed / gear_ratio
    resistance: float  # ohm, phase resistance
    velocity_limit: float  # rad/s at the joint

    @property
    def stall_torque(self) -> float:
        """Joint torque at zero speed [Nm]."""
        return self.gear_ratio * self.torque_constant * self.current_limit

    @property
    def no_load_speed(self) -> float:
        """Joint speed where back-EMF equals the bus voltage [rad/s]."""
        return self.bus_voltage / (self.torque_constant * self.gear_ratio)

    @property
    def corner_speed(self) -> float:
        """Joint speed where the voltage headroom starts to limit the current [rad/s]."""
        k = self.torque_constant * self.gear_ratio
        return (self.bus_voltage - self.resistance * self.current_limit) / k

    def torque_limit(self, joint_velocity):
        """Available joint torque at ``joint_velocity``: flat at the current limit, then linear to zero.

        Works on floats, numpy arrays and torch tensors.
        """
        k = self.torque_constant * self.gear_ratio
        current = (self.bus_voltage - k * abs(joint_velocity)) / self.resistance
        if hasattr(current, "clip"):
            current = current.clip(0.0, self.current_limit)
        else:
            current = min(max(current, 0.0), self.current_limit)
        return k * current


@dataclass(frozen=True)
class PDGains:
    """Joint PD gains: stiffness [Nm/rad], damping [Nm*s/rad]."""

    stiffness: float
    damping: float


BUS_VOLTAGE = 56.0  # V: 14S Li-ion pack at ~4.0 V/cell (paper: 14S battery)

# Rear wheel: no-load 56/(0.055*12) = 84.8 rad/s (> 77 rad/s limit); stall 0.66*50 = 33 Nm = 220 N at
# r=0.15 m, ~0.95 g for 23.5 kg; corner speed (56 - 0.1*50)/0.66 = 77.3 rad/s.
REAR_WHEEL_MOTOR = MotorParams(
    bus_voltage=BUS_VOLTAGE,
    current_limit=50.0,  # A: sized for ~1 g of wheel force at the tyre
    torque_constant=0.055,  # Nm/A: ~174 rpm/V outrunner (assumed)
    gear_ratio=12.0,  # belt + planetary reduction (assumed)
    resistance=0.10,  # ohm: typical of a 170 rpm/V, ~1 kW outrunner (assumed)
    velocity_limit=77.0,  # rad/s: paper's rear-wheel velocity limit
)
# Head / neck (each lumps two of the paper's actuators A0..A3): stall 0.1*20*60 = 120 Nm, no-load
# 28 rad/s, corner 23.5 rad/s; 2 joints x 120 A phase peak is consistent with ~130 A bus / 4.6 kW in a kip.
JUMP_MOTOR = MotorParams(
    bus_voltage=BUS_VOLTAGE,
    current_limit=60.0,  # A: peak phase current of a lumped joint (assumed)
    torque_constant=0.10,  # Nm/A: ~95 rpm/V high-torque outrunner (assumed)
    gear_ratio=20.0,  # planetary + belt (assumed)
    resistance=0.15,  # ohm (assumed)
    velocity_limit=25.0,  # rad/s: just below the 28 rad/s no-load speed (assumed)
)
# Steering: stall 0.02*25*20 = 10 Nm, no-load 112 rad/s.
STEERING_MOTOR = MotorParams(
    bus_voltage=BUS_VOLTAGE,
    current_limit=20.0,  # A (assumed)
    torque_constant=0.02,  # Nm/A: small ~480 rpm/V motor (assumed)
    gear_ratio=25.0,  # harmonic/planetary (assumed)
    resistance=0.30,  # ohm (assumed)
    velocity_limit=20.0,  # rad/s: steering speed limit (assumed)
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


# ----------------------------------------------------------------------------- rigid-body parts
@dataclass(frozen=True)
class Part:
    """A primitive mass element: a solid box, or a solid/hollow cylinder, centred at ``center``.

    ``size`` is (lx, ly, lz) edge lengths for a box, (outer radius, inner radius, length) for a
    cylinder whose axis is ``axis`` of the part frame. The part frame is the design frame rotated by
    ``pitch`` about y. Inertia formulas: box I_xx = m (ly^2 + lz^2) / 12 (and cyclic); cylinder
    I_axis = m (ro^2 + ri^2) / 2, I_transverse = m (3 (ro^2 + ri^2) + L^2) / 12.
    """

    name: str
    mass: float
    center: Vec3
    shape: str  # "box" or "cylinder"
    size: Vec3
    axis: str = "z"
    pitch: float = 0.0

    def inertia(self) -> np.ndarray:
        """3x3 inertia about the part's own centre, in design-frame axes [kg m^2]."""
        m = self.mass
        if self.shape == "box":
            a, b, c = self.size
            diag = np.array([b * b + c * c, a * a + c * c, a * a + b * b]) * m / 12.0
        elif self.shape == "cylinder":
            ro, ri, length = self.size
            r2 = ro * ro + ri * ri
            diag = np.full(3, m * (3.0 * r2 + length * length) / 12.0)
            diag["xyz".index(self.axis)] = m * r2 / 2.0
        else:
            raise ValueError(f"unknown part shape '{self.shape}'; valid: box, cylinder")
        rot = _rot_y(self.pitch)
        return rot @ np.diag(diag) @ rot.T


def _rot_y(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


@dataclass(frozen=True)
class LinkParams:
    """One rigid link: its frame origin (design frame) and its mass elements."""

    name: str
    origin: Vec3
    parts: tuple[Part, ...]

    @property
    def mass(self) -> float:
        """Total mass [kg]."""
        return float(sum(p.mass for p in self.parts))

    @property
    def com(self) -> np.ndarray:
        """Centre of mass in the design frame [m]."""
        return sum(p.mass * np.asarray(p.center) for p in self.parts) / self.mass

    @property
    def com_local(self) -> np.ndarray:
        """Centre of mass in the link frame [m]."""
        return self.com - np.asarray(self.origin)

    @property
    def inertia(self) -> np.ndarray:
        """3x3 inertia about the CoM (parallel-axis sum of the parts), link axes [kg m^2]."""
        total = np.zeros((3, 3))
        for p in self.parts:
            d = np.asarray(p.center) - self.com
            total += p.inertia() + p.mass * (float(d @ d) * np.eye(3) - np.outer(d, d))
        return total

    def principal_inertia(self) -> tuple[np.ndarray, np.ndarray]:
        """(diagonal inertia, quaternion wxyz of the principal axes in the link frame)."""
        inertia = self.inertia
        off = abs(inertia[0, 1]) + abs(inertia[0, 2]) + abs(inertia[1, 2])
        if off < 1e-12 * np.trace(inertia):
            return np.diag(inertia).copy(), np.array([1.0, 0.0, 0.0, 0.0])
        values, vectors = np.linalg.eigh(inertia)
        order = np.argsort(np.argmax(np.abs(vectors), axis=0))  # principal axis k closest to link axis k
        if sorted(np.argmax(np.abs(vectors), axis=0).tolist()) == [0, 1, 2]:
            values, vectors = values[order], vectors[:, order]
        for k in range(3):  # deterministic signs: dominant component of each axis positive
            if vectors[np.argmax(np.abs(vectors[:, k])), k] < 0.0:
                vectors[:, k] *= -1.0
        if np.linalg.det(vectors) < 0.0:
            vectors[:, 2] *= -1.0
        return values, _matrix_to_quat(vectors)


def _matrix_to_quat(m: np.ndarray) -> np.ndarray:
    """Rotation matrix to unit quaternion (w, x, y, z), w >= 0."""
    w = math.sqrt(max(0.0, 1.0 + m[0, 0] + m[1, 1] + m[2, 2])) / 2.0
    x = math.copysign(math.sqrt(max(0.0, 1.0 + m[0, 0] - m[1, 1] - m[2, 2])) / 2.0, m[2, 1] - m[1, 2])
    y = math.copysign(math.sqrt(max(0.0, 1.0 - m[0, 0] + m[1, 1] - m[2, 2])) / 2.0, m[0, 2] - m[2, 0])
    z = math.copysign(math.sqrt(max(0.0, 1.0 - m[0, 0] - m[1, 1] + m[2, 2])) / 2.0, m[1, 0] - m[0, 1])
    q = np.array([w, x, y, z])
    return q / np.linalg.norm(q)


@dataclass(frozen=True)
class JointParams:
    """One joint: limits [rad], armature [kg m^2], Coulomb friction [Nm], motor (None: passive).

    ``parent``/``child`` name links, ``anchor`` is the joint origin and ``axis`` the unit rotation
    axis, both in the design frame.
    """

    name: str
    lower: float
    upper: float
    armature: float
    friction: float
    motor: MotorParams | None
    parent: str
    child: str
    anchor: Vec3
    axis: Vec3

    @property
    def limited(self) -> bool:
        """True for a joint with finite limits."""
        return math.isfinite(self.lower) and math.isfinite(self.upper)


# ----------------------------------------------------------------------------- collision and contact
@dataclass(frozen=True)
class Box:
    """An axis-aligned collision box (design frame at the default pose)."""

    name: str
    center: Vec3
    size: Vec3


@dataclass(frozen=True)
class ContactParams:
    """Contact of one material; ``ke``/``kd`` map to MuJoCo solref = (2/kd, kd/(2 sqrt ke)) as in Newton."""

    friction: float  # Coulomb friction coefficient
    ke: float | None = None  # contact stiffness (MuJoCo reference-acceleration gain, 1/s^2); None: default
    kd: float | None = None  # contact damping (1/s); None: solver default
    solimp: tuple[float, ...] | None = None  # MuJoCo solimp (dmin, dmax, width, midpoint, power)
    priority: int = 0  # MuJoCo geom priority: the higher one's contact parameters win

    @property
    def solref(self) -> tuple[float, float] | None:
        """MuJoCo solref (timeconst [s], dampratio) equivalent to (ke, kd), or None."""
        if self.ke is None or self.kd is None:
            return None
        return 2.0 / self.kd, self.kd / (2.0 * math.sqrt(self.ke))


@dataclass(frozen=True)
class TyreParams:
    """Convex tyre mesh: a torus's outer half (tread profile) and its two flat sides."""

    radius: float  # m, outer radius (tread centre line)
    profile_radius: float  # m, radius of the tread's circular cross-section (half the tyre width)
    sections: int  # vertices around the wheel
    profile_points: int  # vertices across the tread, from one side wall to the other


@dataclass(frozen=True)
class HeadCageParams:
    """Roll-cage head for kips (mesh head): two side pods, a deck, two roll hoops (head-centre frame).

    The union is non-convex (a slot under the deck where the neck enters, a valley between the
    hoops); each element is convex, so the set of parts is its exact convex decomposition.
    """

    pod_width: float  # m, y width of each side pod
    pod_height: float  # m, pods span z in [-h/2, -h/2 + pod_height]
    chamfer: float  # m, 45-degree chamfer of the pods' and deck's front/back edges
    deck_thickness: float  # m, deck on top of the pods
    hoop_bar: float  # m, square section of the roll-hoop bars
    hoop_inset: float  # m, x inset of the hoop's top rail ends from the head's front/back faces


# ----------------------------------------------------------------------------- the robot
@dataclass(frozen=True)
class RobotParams:
    """Everything about the UMV model; see the module docstring for the frame convention."""

    wheel_radius: float
    wheelbase: float
    head_angle: float
    fork_offset: float
    spawn_height: float
    tyre: TyreParams
    links: tuple[LinkParams, ...]  # Yoll version's links; the locked version merges yoll into bike
    joints: tuple[JointParams, ...]  # Yoll version's joints; the locked version drops q_y
    frame_boxes: tuple[Box, ...]
    head_box: Box
    head_cage: HeadCageParams
    tyre_contact: ContactParams
    body_contact: ContactParams

    @property
    def trail(self) -> float:
        """Mechanical trail [m]: ground point of the steering axis ahead of the front contact."""
        return (self.wheel_radius * math.cos(self.head_angle) - self.fork_offset) / math.sin(self.head_angle)

    @property
    def steering_axis(self) -> Vec3:
        """Unit steering axis (up, tilted back by 90 deg - head angle)."""
        return (-math.cos(self.head_angle), 0.0, math.sin(self.head_angle))

    @property
    def total_mass(self) -> float:
        """Total mass [kg]."""
        return float(sum(link.mass for link in self.links))

    @property
    def masses(self) -> dict[str, float]:
        """Link name -> mass [kg] (Yoll version)."""
        return {link.name: link.mass for link in self.links}

    @property
    def inertias(self) -> dict[str, np.ndarray]:
        """Link name -> 3x3 inertia about the link CoM [kg m^2] (Yoll version)."""
        return {link.name: link.inertia for link in self.links}

    @property
    def com(self) -> np.ndarray:
        """Whole-robot CoM at the default pose at rest (design frame) [m]."""
        return sum(link.mass * link.com for link in self.links) / self.total_mass

    @property
    def head_top(self) -> float:
        """Height of the top of the head at the default pose [m]."""
        return self.head_box.center[2] + self.head_box.size[2] / 2.0

    def link(self, name: str) -> LinkParams:
        """The link called ``name`` (Yoll version's set)."""
        for link in self.links:
            if link.name == name:
                return link
        raise KeyError(f"unknown link '{name}'; valid: {', '.join(x.name for x in self.links)}")

    def links_for(self, version: str) -> tuple[LinkParams, ...]:
        """Links of ``version``: the locked version has the Yoll bracket rigidly inside ``bike``."""
        _check_version(version)
        if version == "yoll":
            return self.links
        bike = self.link("bike")
        merged = LinkParams("bike", bike.origin, bike.parts + self.link("yoll").parts)
        return tuple(merged if x.name == "bike" else x for x in self.links if x.name != "yoll")

    def joints_for(self, version: str) -> tuple[JointParams, ...]:
        """Joints of ``version`` in joint_names order; in the locked version the neck hangs on ``bike``."""
        by_name = {j.name: j for j in self.joints}
        out = []
        for name in joint_names(version):
            j = by_name[name]
            if version == "locked" and j.parent == "yoll":
                j = JointParams(
                    j.name, j.lower, j.upper, j.armature, j.friction, j.motor, "bike", j.child, j.anchor, j.axis
                )
            out.append(j)
        return tuple(out)


def _check_version(version: str) -> None:
    if version not in VERSIONS:
        raise ValueError(f"unknown robot version '{version}'; valid: {', '.join(VERSIONS)}")


def joint_names(version: str = "locked") -> tuple[str, ...]:
    """Non-root joint names of ``version``, in the paper's order (q_h, q_n, [q_y,] q_s, q_w) then q_f."""
    _check_version(version)
    yoll = ("q_y",) if version == "yoll" else ()
    return ("q_h", "q_n", *yoll, "q_s", "q_w", "q_f")


def actuated_joints(version: str = "locked") -> tuple[str, ...]:
    """Actuated joints in action order; the Yoll version appends q_y."""
    _check_version(version)
    return ACTUATED_JOINTS + (("q_y",) if version == "yoll" else ())


def joint_params(version: str = "locked") -> dict[str, JointParams]:
    """Joint name -> JointParams of ``version``."""
    return {j.name: j for j in UMV.joints_for(version)}


def pd_gains(formulation: str, names: tuple[str, ...] = ACTUATED_JOINTS) -> dict[str, PDGains]:
    """Joint name -> PD gains of ``formulation`` (Table S2) for ``names``."""
    if formulation not in PD_GAINS:
        raise ValueError(f"unknown formulation '{formulation}'; valid: {', '.join(FORMULATIONS)}")
    return {n: PD_GAINS[formulation][n] for n in names}


def _build() -> RobotParams:
    r = 0.15  # m: 12-inch wheel, tyre outer radius (paper: 12-inch Hotwalk wheels)
    wheelbase = 0.60  # m: Specialized Hotwalk-like push bike (~0.6 m)
    head_angle = math.radians(70.0)  # from horizontal: typical push-bike head angle
    fork_offset = 0.02  # m: fork rake; gives a trail of ~3.3 cm (positive: self-centring steering)
    trail = (r * math.cos(head_angle) - fork_offset) / math.sin(head_angle)
    cot = math.cos(head_angle) / math.sin(head_angle)

    rear_axle = (0.0, 0.0, r)
    front_axle = (wheelbase, 0.0, r)
    steer_z = 0.42  # m: steering joint origin at the top of the head tube (assumed)
    steer = (wheelbase + trail - steer_z * cot, 0.0, steer_z)  # on the steering axis
    # Neck and head pivots sit under the head's CoM at the default pose, so that q_n = q_h = 0 is a
    # static equilibrium: with the paper's head/neck action scale of 0.1 rad the policy could not hold
    # a pose that gravity pulls away from zero (a 13.6 kg head 0.12 m off the pivot sagged 0.2 rad).
    neck_pivot = (0.30, 0.0, 0.44)  # m: neck (and Yoll) pivot on top of the frame, mid-wheelbase
    head_pivot = (0.30, 0.0, 0.60)  # m: head joint; the neck stands upright at q_n = 0
    head_center = (0.309, 0.0, 0.68)  # m: head box centre (head CoM x = 0.30); top at 0.80 m (paper: 0.8 m)
    head_size = (0.38, 0.26, 0.24)  # m: head envelope (houses 4 actuators, battery, computer; assumed)
    hx, _, hz = head_center

    neck_dx, neck_dz = head_pivot[0] - neck_pivot[0], head_pivot[2] - neck_pivot[2]
    neck_len = math.hypot(neck_dx, neck_dz)
    neck_mid = ((neck_pivot[0] + head_pivot[0]) / 2, 0.0, (neck_pivot[2] + head_pivot[2]) / 2)
    neck_pitch = math.atan2(neck_dz, -neck_dx)  # pitch that turns a part's x axis along the neck
    crown = (wheelbase + trail - 0.32 * cot, 0.0, 0.32)  # fork crown on the steering axis
    legs_mid = ((crown[0] + front_axle[0]) / 2, 0.0, (crown[2] + front_axle[2]) / 2)
    legs_len = math.hypot(crown[0] - front_axle[0], crown[2] - front_axle[2])
    legs_pitch = -math.atan2(front_axle[0] - crown[0], crown[2] - front_axle[2])  # z axis along the legs

    wheel_tyre = (r, 0.10, 0.05)  # m: tyre + rim annulus, rim radius 0.10, width 0.05 (12 x 2" tyre)
    links = (
        LinkParams(
            "bike",
            rear_axle,
            (
                Part("frame", 1.6, (0.27, 0.0, 0.35), "box", (0.40, 0.05, 0.08)),  # carbon frame + reinforcement
                Part("drive", 1.0, (0.22, 0.0, 0.25), "cylinder", (0.05, 0.0, 0.07), "y"),  # rear motor + gearbox
                Part("rear_hub", 0.4, (0.0, 0.0, r), "box", (0.10, 0.12, 0.04)),  # dropouts, axle, belt tensioner
                Part("electronics", 0.9, (0.32, 0.0, 0.25), "box", (0.16, 0.07, 0.08)),  # motor drivers, BMS
                Part(
                    "steer_motor",
                    0.6,
                    (0.47, 0.0, 0.45),
                    "cylinder",
                    (0.04, 0.0, 0.08),
                    "z",
                    -(math.pi / 2 - head_angle),
                ),  # steering actuator on the head tube
            ),
        ),
        LinkParams(
            "yoll",
            neck_pivot,
            (
                Part("bracket", 0.5, neck_pivot, "box", (0.08, 0.12, 0.05)),  # neck mount with bearings
            ),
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
                Part("legs", 0.45, legs_mid, "box", (0.03, 0.10, legs_len), "z", legs_pitch),  # fork legs
            ),
        ),
        LinkParams(
            "front_wheel",
            front_axle,
            (
                Part("tyre_rim", 0.8, front_axle, "cylinder", wheel_tyre, "y"),  # 12" wheel: tyre, tube, rim
                Part("hub", 0.1, front_axle, "cylinder", (0.03, 0.0, 0.08), "y"),  # front hub + bearings
            ),
        ),
        LinkParams(
            "rear_wheel",
            rear_axle,
            (
                Part("tyre_rim", 0.8, rear_axle, "cylinder", wheel_tyre, "y"),  # 12" wheel: tyre, tube, rim
                Part("drive_hub", 1.0, rear_axle, "cylinder", (0.06, 0.0, 0.06), "y"),  # driven pulley, hub
            ),
        ),
        LinkParams(
            "neck",
            neck_pivot,
            (
                Part("tube", 1.1, neck_mid, "cylinder", (0.03, 0.026, neck_len), "x", neck_pitch),  # hollow neck
                Part("tie_rods", 0.4, neck_mid, "box", (neck_len, 0.14, 0.02), "x", neck_pitch),  # tie rods
            ),
        ),
        LinkParams(
            "head",
            head_pivot,
            (
                Part("housing", 4.2, head_center, "box", head_size),  # roll cage, shell, harness (solid box)
                *(
                    Part(
                        f"actuator_{i}",
                        1.3,
                        (hx + sx * 0.08, sy * 0.085, hz - 0.01),
                        "cylinder",
                        (0.05, 0.0, 0.06),
                        "y",
                    )  # jump actuators A0..A3 (assumed 1.3 kg each)
                    for i, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1)))
                ),
                Part("battery", 2.4, (hx, 0.0, hz + 0.01), "box", (0.20, 0.10, 0.08)),  # 14S2P Li-ion pack
                Part("computer", 0.8, (hx, 0.0, hz + 0.08), "box", (0.12, 0.10, 0.04)),  # UP Xtreme i12, IMU
                Part("fins", 1.0, (hx - 0.12, 0.0, hz - 0.06), "box", (0.08, 0.24, 0.06)),  # omitted fin links
            ),
        ),
    )
    ninf, inf = -math.inf, math.inf
    y_axis = (0.0, 1.0, 0.0)
    yoll_tilt = math.radians(30.0)  # Yoll axis: roll axis tilted up 30 deg ("partly yaws, partly rolls")
    jump_arm = 20.0**2 * 1.5e-4  # kg m^2: G^2 * J_rotor, rotor inertia 1.5e-4 assumed
    steer_arm = 25.0**2 * 5e-6  # kg m^2: G^2 * J_rotor, rotor inertia 5e-6 assumed
    wheel_arm = 12.0**2 * 7e-5  # kg m^2: G^2 * J_rotor, rotor inertia 7e-5 assumed
    friction = 0.0  # Nm: nominal joint friction (the paper randomises a coefficient in U[0, 0.04])
    joints = (
        # head: paper initialises q_h in U[-1.2, 0]; range leaves room to tuck and to counter the neck
        JointParams("q_h", -1.6, 0.4, jump_arm, friction, JUMP_MOTOR, "neck", "head", head_pivot, y_axis),
        # neck: paper initialises q_n in U[0, 1.2]; positive raises the folded neck
        JointParams("q_n", -0.4, 1.6, jump_arm, friction, JUMP_MOTOR, "yoll", "neck", neck_pivot, y_axis),
        # Yoll: +-0.5 rad assumed; driven like the neck (the paper's differential of A0/A1)
        JointParams(
            "q_y",
            -0.5,
            0.5,
            jump_arm,
            friction,
            JUMP_MOTOR,
            "bike",
            "yoll",
            neck_pivot,
            (math.cos(yoll_tilt), 0.0, math.sin(yoll_tilt)),
        ),
        # steering: +-0.8 rad (assumed, push-bike stops); axis tilted back by 90 deg - head angle
        JointParams(
            "q_s",
            -0.8,
            0.8,
            steer_arm,
            friction,
            STEERING_MOTOR,
            "bike",
            "fork",
            steer,
            (-math.cos(head_angle), 0.0, math.sin(head_angle)),
        ),
        # rear wheel: continuous, velocity-controlled
        JointParams("q_w", ninf, inf, wheel_arm, friction, REAR_WHEEL_MOTOR, "bike", "rear_wheel", rear_axle, y_axis),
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
        frame_boxes=(
            Box("frame", (0.27, 0.0, 0.35), (0.34, 0.06, 0.10)),  # top tube / main beam envelope
            Box("housing", (0.285, 0.0, 0.245), (0.23, 0.08, 0.11)),  # drive + electronics housing
        ),
        head_box=Box("head", head_center, head_size),
        head_cage=HeadCageParams(
            pod_width=0.085,  # m: leaves a 9 cm slot between the pods for the neck
            pod_height=0.18,  # m: pods fill the lower 3/4 of the head (actuators, battery)
            chamfer=0.03,  # m: rounded-off front/back edges that the head rolls over in a kip
            deck_thickness=0.03,  # m: top plate carrying the computer
            hoop_bar=0.025,  # m: 25 mm square roll-cage tube
            hoop_inset=0.06,  # m: hoop top rail 0.26 m long, posts slope down to the deck edges
        ),
        # Stand-ins for the paper's drop-test identification (values not published): softer than
        # MuJoCo's default solref (0.02, 1) -> solref (0.04, 0.79); priority 1 so the tyre's values win.
        tyre_contact=ContactParams(friction=1.0, ke=1000.0, kd=50.0, solimp=(0.9, 0.95, 0.005, 0.5, 2.0), priority=1),
        body_contact=ContactParams(friction=0.8),  # frame and head on ground: plastic/aluminium (assumed)
    )


UMV: RobotParams = _build()
