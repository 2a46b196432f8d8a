"""The data types of the robot description: mass elements, links, joints, drives, collision, contact.

``umv_lab/robot/params.py`` holds the values; these classes hold the formulas that turn them into
what the simulator needs (link mass, CoM, inertia; joint envelopes come from ``transmission.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

Vec3 = tuple[float, float, float]


# ----------------------------------------------------------------------------- motors, drives, battery
@dataclass(frozen=True)
class MotorParams:
    """One brushless motor, electromechanical constants at the shaft (a DC-equivalent model).

    Torque ``kt * i``; back-EMF ``kt * w`` (SI: the same constant); phase voltage ``kt * w + R * i``,
    which the driver can raise no higher than the bus voltage.
    """

    name: str
    torque_constant: float  # Nm/A (= V s/rad)
    resistance: float  # ohm, DC-equivalent winding resistance
    current_limit: float  # A, peak current the driver allows
    rotor_inertia: float  # kg m^2, rotor about its axis


@dataclass(frozen=True)
class DriveGroup:
    """Identical motors that move one actuator coordinate together (the paper's A0..A5).

    The group coordinate is ``theta = sum_j linkage[j] * q_j`` over the serial joints ``q_j`` (the tie-rod
    geometry, linearised), each motor turns at ``gear_ratio * d(theta)/dt``, and the group's torque
    ``tau_g`` on ``theta`` reaches the serial joints as ``tau_j = linkage[j] * tau_g`` (virtual work).
    """

    name: str  # e.g. "A0", "A2+A3"
    motor: MotorParams
    count: int  # motors sharing the load equally
    gear_ratio: float  # motor angle per group-coordinate angle
    linkage: tuple[tuple[str, float], ...]  # (serial joint, d theta / d q_j)

    def ratio(self, joint: str) -> float:
        """d theta / d q_joint (0 for a joint this group does not move)."""
        return dict(self.linkage).get(joint, 0.0)

    @property
    def torque_per_amp(self) -> float:
        """Group torque on its coordinate per amp of each motor [Nm/A]."""
        return self.count * self.motor.torque_constant * self.gear_ratio


@dataclass(frozen=True)
class Battery:
    """Bus supply: an open-circuit voltage behind a source resistance, plus the electronics' own load."""

    open_circuit_voltage: float  # V
    source_resistance: float  # ohm (cells, wiring, BMS)
    base_load: float  # W drawn by the computer and drivers at rest

    def bus_voltage(self, power: float) -> float:
        """Bus voltage while the motors draw ``power`` [W] (on top of the base load); V_oc/2 at most power."""
        v = self.open_circuit_voltage
        disc = v * v - 4.0 * self.source_resistance * (power + self.base_load)
        return 0.5 * (v + math.sqrt(max(disc, 0.0)))

    @property
    def max_power(self) -> float:
        """Largest power the battery can deliver (at half its open-circuit voltage) [W]."""
        return self.open_circuit_voltage**2 / (4.0 * self.source_resistance)


@dataclass(frozen=True)
class PDGains:
    """Joint PD gains: stiffness [Nm/rad], damping [Nm*s/rad]."""

    stiffness: float
    damping: float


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
    """One joint: limits [rad], armature [kg m^2], Coulomb friction [Nm], velocity limit [rad/s].

    ``parent``/``child`` name links, ``anchor`` is the joint origin and ``axis`` the unit rotation
    axis, both in the design frame. ``velocity_limit`` is None for a passive joint; the joint's torque
    comes from the drive groups that move it (``RobotParams.drive_groups``), and ``armature`` is the
    reflected rotor inertia of those drives.
    """

    name: str
    lower: float
    upper: float
    armature: float
    friction: float
    velocity_limit: float | None
    parent: str
    child: str
    anchor: Vec3
    axis: Vec3

    @property
    def limited(self) -> bool:
        """True for a joint with finite limits."""
        return math.isfinite(self.lower) and math.isfinite(self.upper)

    @property
    def actuated(self) -> bool:
        """True for a joint that a drive moves."""
        return self.velocity_limit is not None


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
    """Everything about the UMV model; the frame convention is in ``params.py``'s docstring.

    ``links``, ``joints`` and ``drive_groups`` describe the Yoll version; ``*_for("locked")`` derive the
    physically locked one (q_y removed: the Yoll bracket is part of the bike, and the fin motors A0/A1,
    whose difference drives q_y, act as one common-mode group).
    """

    wheel_radius: float
    wheelbase: float
    head_angle: float
    fork_offset: float
    spawn_height: float
    tyre: TyreParams
    links: tuple[LinkParams, ...]
    joints: tuple[JointParams, ...]  # in the paper's order: q_h, q_n, q_y, q_s, q_w, then q_f
    drive_groups: tuple[DriveGroup, ...]
    battery: Battery
    frame_boxes: tuple[Box, ...]
    head_box: Box
    head_cage: HeadCageParams
    tyre_contact: ContactParams
    body_contact: ContactParams
    joint_stop_solref: tuple[float, float]  # MuJoCo solref (timeconst [s], dampratio) of joint-limit stops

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
    def com(self) -> np.ndarray:
        """Whole-robot CoM at the default (crouched) pose at rest (design frame) [m]."""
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
        if version == "yoll":
            return self.links
        bike = self.link("bike")
        merged = LinkParams("bike", bike.origin, bike.parts + self.link("yoll").parts)
        return tuple(merged if x.name == "bike" else x for x in self.links if x.name != "yoll")

    def joints_for(self, version: str) -> tuple[JointParams, ...]:
        """Joints of ``version`` in the paper's order; in the locked version the neck hangs on ``bike``."""
        if version == "yoll":
            return self.joints
        out = []
        for j in self.joints:
            if j.name == "q_y":
                continue
            if j.parent == "yoll":
                j = JointParams(
                    j.name,
                    j.lower,
                    j.upper,
                    j.armature,
                    j.friction,
                    j.velocity_limit,
                    "bike",
                    j.child,
                    j.anchor,
                    j.axis,
                )
            out.append(j)
        return tuple(out)

    def groups_for(self, version: str) -> tuple[DriveGroup, ...]:
        """Drive groups of ``version``; in the locked version groups that move alike merge (A0 + A1)."""
        if version == "yoll":
            return self.drive_groups
        names = {j.name for j in self.joints_for(version)}
        merged: list[DriveGroup] = []
        for g in self.drive_groups:
            linkage = tuple((j, r) for j, r in g.linkage if j in names)
            twin = next(
                (
                    k
                    for k, m in enumerate(merged)
                    if (m.motor, m.gear_ratio, m.linkage) == (g.motor, g.gear_ratio, linkage)
                ),
                None,
            )
            if twin is None:
                merged.append(DriveGroup(g.name, g.motor, g.count, g.gear_ratio, linkage))
            else:
                m = merged[twin]
                merged[twin] = DriveGroup(f"{m.name}+{g.name}", m.motor, m.count + g.count, m.gear_ratio, linkage)
        return tuple(merged)
