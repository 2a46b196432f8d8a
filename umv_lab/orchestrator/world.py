"""A repertoire's world: tables (boxes that the robot collides with), regions (drawn, not simulated: the foam
pile), waypoint lists, the start pose distribution and the occupancy grid's extent.

```yaml
world:
  boxes:     {table: {center: [4.0, 0.0], size: [1.5, 2.0], height: 0.75, yaw: 0.0}}   # size: x, y [m]; top [m]
  regions:   {foam_pile: {center: [5.0, 5.0], size: [1.5, 1.5]}}
  waypoints: {loop: [[2.0, 0.0], [4.0, 0.0], [7.0, 0.0]]}
  start:     {pose: [0.0, 0.0, 0.0], random: {x: [-0.1, 0.1], yaw: [-0.1, 0.1]}, state: kip_up, speed: 0.0}
  grid:      {bounds: [[-8, 8], [-8, 8]], resolution: 0.1, inflate: 0.5}
  parking:   {region: foam_pile, pose: [5.0, 5.0, 0.0]}
```

``start.state`` names a policy whose metadata's ``reset_robot_state`` event gives the body state (height above
the wheels-down pose, roll, pitch, joint ranges: the kips start upside down); ``start.region`` draws start
poses uniformly over the free cells of the occupancy grid (park from anywhere).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from umv_lab.errors import ConfigError
from umv_lab.orchestrator import schema


@dataclass(frozen=True)
class Rect:
    """A named rectangle on the ground: centre ``(x, y)``, full size ``(x, y)`` [m], yaw [rad]; height for boxes."""

    name: str
    center: tuple[float, float]
    size: tuple[float, float]
    yaw: float = 0.0
    height: float = 0.0

    def box(self) -> np.ndarray:
        """The box row ``(7,)``: centre xyz, half extents xyz, yaw (as ``deploy.mujoco_model.build_model``)."""
        h = self.height
        return np.array([self.center[0], self.center[1], h / 2, self.size[0] / 2, self.size[1] / 2, h / 2, self.yaw])

    def contains(self, xy: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """``(N,)``: points ``(N, 2)`` inside the rectangle grown by ``margin``."""
        d = xy - np.asarray(self.center)
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        lx, ly = c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]
        return (np.abs(lx) <= self.size[0] / 2 + margin) & (np.abs(ly) <= self.size[1] / 2 + margin)


@dataclass(frozen=True)
class Start:
    """Where runs start: a pose plus uniform offsets, or uniform over a region's free cells; the body state."""

    pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
    random: dict[str, tuple[float, float]] = field(default_factory=dict)  # x, y, yaw offsets
    region: dict[str, Any] | None = None  # x, y, yaw ranges; clearance [m]
    state: str | None = None  # a policy key: its reset_robot_state gives z, roll, pitch, joints
    speed: float = 0.0
    joint_pos: dict[str, tuple[float, float]] = field(default_factory=dict)


@dataclass(frozen=True)
class GridSpec:
    """The occupancy grid's extent ``((x0, x1), (y0, y1))``, cell size and obstacle inflation [m]."""

    bounds: tuple[tuple[float, float], tuple[float, float]] = ((-10.0, 10.0), (-10.0, 10.0))
    resolution: float = 0.1
    inflate: float = 0.5


@dataclass(frozen=True)
class World:
    """Everything of a repertoire's world (see the module docstring)."""

    boxes: tuple[Rect, ...] = ()
    regions: tuple[Rect, ...] = ()
    waypoints: dict[str, np.ndarray] = field(default_factory=dict)
    start: Start = field(default_factory=Start)
    grid: GridSpec = field(default_factory=GridSpec)
    parking: dict[str, Any] | None = None  # {region, pose (x, y, yaw)}

    def box_array(self) -> np.ndarray:
        """``(K, 7)`` rows of the boxes, for the simulators and the terrain heights."""
        return np.stack([b.box() for b in self.boxes]) if self.boxes else np.zeros((0, 7))

    def rect(self, name: str) -> Rect:
        """The box or region ``name``."""
        for r in (*self.boxes, *self.regions):
            if r.name == name:
                return r
        raise KeyError(name)

    @property
    def places(self) -> list[str]:
        """Names of the boxes and regions."""
        return [r.name for r in (*self.boxes, *self.regions)]


def _rect(where: str, name: str, spec: Any, box: bool) -> Rect:
    required = ("center", "size", "height") if box else ("center", "size")
    m = schema.keys(where, spec, required, ("yaw",) if box else ("yaw", "height"))
    height = schema.number(f"{where}.height", m.get("height", 0.0))
    if box and height <= 0:
        raise ConfigError(f"{where}.height must be > 0 m, got {height}")
    size = schema.floats(f"{where}.size", m["size"], 2)
    if min(size) <= 0:
        raise ConfigError(f"{where}.size must be two positive lengths [m], got {size}")
    return Rect(
        name,
        tuple(schema.floats(f"{where}.center", m["center"], 2)),
        tuple(size),
        schema.number(f"{where}.yaw", m.get("yaw", 0.0)),
        height,
    )


def _start(where: str, spec: Any) -> Start:
    m = schema.keys(where, spec, (), ("pose", "random", "region", "state", "speed", "joint_pos"))
    random = schema.keys(f"{where}.random", m.get("random"), (), ("x", "y", "yaw"))
    region = m.get("region")
    if region is not None:
        region = dict(schema.keys(f"{where}.region", region, ("x", "y"), ("yaw", "clearance")))
        for k in ("x", "y", "yaw"):
            if k in region:
                region[k] = schema.interval(f"{where}.region.{k}", region[k])
        region.setdefault("yaw", (-math.pi, math.pi))
        region["clearance"] = schema.number(f"{where}.region.clearance", region.get("clearance", 1.0))
    joints = schema.mapping(f"{where}.joint_pos", m.get("joint_pos"))
    return Start(
        pose=tuple(schema.floats(f"{where}.pose", m.get("pose", [0.0, 0.0, 0.0]), 3)),
        random={k: schema.interval(f"{where}.random.{k}", v) for k, v in random.items()},
        region=region,
        state=m.get("state"),
        speed=schema.number(f"{where}.speed", m.get("speed", 0.0)),
        joint_pos={j: schema.interval(f"{where}.joint_pos.{j}", v) for j, v in joints.items()},
    )


def parse_world(spec: Any) -> World:
    """The ``world:`` mapping of a repertoire file as a :class:`World` (one ConfigError per mistake)."""
    m = schema.keys("world", spec, (), ("boxes", "regions", "waypoints", "start", "grid", "parking"))
    boxes = tuple(
        _rect(f"world.boxes.{k}", k, v, True) for k, v in schema.mapping("world.boxes", m.get("boxes")).items()
    )
    regions = tuple(
        _rect(f"world.regions.{k}", k, v, False) for k, v in schema.mapping("world.regions", m.get("regions")).items()
    )
    names = [r.name for r in (*boxes, *regions)]
    if len(set(names)) != len(names):
        raise ConfigError(f"world: boxes and regions need distinct names, got {names}")
    waypoints = {}
    for k, v in schema.mapping("world.waypoints", m.get("waypoints")).items():
        if not isinstance(v, list) or not v:
            raise ConfigError(f"world.waypoints.{k} must be a non-empty list of [x, y] points")
        waypoints[k] = np.array([schema.floats(f"world.waypoints.{k}[{i}]", p, 2) for i, p in enumerate(v)])
    g = schema.keys("world.grid", m.get("grid"), (), ("bounds", "resolution", "inflate"))
    bounds = g.get("bounds", [[-10.0, 10.0], [-10.0, 10.0]])
    if not isinstance(bounds, list) or len(bounds) != 2:
        raise ConfigError("world.grid.bounds must be [[x0, x1], [y0, y1]] [m]")
    grid = GridSpec(
        (schema.interval("world.grid.bounds[0]", bounds[0]), schema.interval("world.grid.bounds[1]", bounds[1])),
        schema.number("world.grid.resolution", g.get("resolution", 0.1), positive=True),
        schema.number("world.grid.inflate", g.get("inflate", 0.5)),
    )
    parking = m.get("parking")
    if parking is not None:
        p = schema.keys("world.parking", parking, ("region", "pose"))
        schema.name_in("world.parking.region", "box or region", p["region"], names)
        parking = {"region": p["region"], "pose": tuple(schema.floats("world.parking.pose", p["pose"], 3))}
    return World(boxes, regions, waypoints, _start("world.start", m.get("start")), grid, parking)
