"""A repertoire file (``repertoires/<name>.yaml``): the orchestrator's graph of exported policies, read and checked.

Nodes are policies (with their command sources), edges carry guards of named predicates, triggers are scripted
button presses standing in for the joystick, ``safety`` hands over to a node (drive) from any node, ``bail_out``
switches to a stabilising node and resumes the interrupted one. Everything that can be checked without the policy
files is checked here, each mistake one :class:`~umv_lab.errors.ConfigError` naming what is valid: a misspelt key,
an unknown policy, node, predicate, trigger, waypoint list or place, a node no edge reaches. The format and every
key: ``docs/orchestrator.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from umv_lab.config.paths import REPO_ROOT
from umv_lab.errors import ConfigError, did_you_mean
from umv_lab.orchestrator import schema
from umv_lab.orchestrator.guards import Guard, Names, parse_guard
from umv_lab.orchestrator.world import World, parse_world

REPERTOIRES_DIR = REPO_ROOT / "repertoires"
TOP_KEYS = (
    "name",
    "row",
    "title",
    "description",
    "paper",
    "hardware",
    "robot",
    "policies",
    "world",
    "nodes",
    "start",
    "edges",
    "triggers",
    "safety",
    "bail_out",
    "run",
    "success",
    "reseed",
    "check",
    "fail_when",
)
# default falls, besides the running policy's terminations: the frame touching anything, or the head touching with the
# robot on its side (a policy whose terminations the orchestrator does not evaluate still fails when it falls)
FAIL_WHEN = {"any": [{"body_contact": {"bodies": ["bike"]}}, {"on_side": {}, "body_contact": {"bodies": ["head"]}}]}
RESEED = ("setpoints", "zeros")


@dataclass(frozen=True)
class PolicyRef:
    """A policy of the repertoire: its ONNX file, the task that trains it, its symbol in the paper."""

    key: str
    file: Path
    task: str | None
    symbol: str

    @property
    def exists(self) -> bool:
        return self.file.is_file()

    def label(self) -> str:
        return (
            f"{self.file.relative_to(REPO_ROOT) if self.file.is_relative_to(REPO_ROOT) else self.file} ({self.symbol})"
        )


@dataclass(frozen=True)
class NodeSpec:
    name: str
    policy: str
    commands: dict[str, Any]  # command name -> source spec (parsed against the policy's metadata when loaded)
    description: str = ""


@dataclass(frozen=True)
class EdgeSpec:
    sources: tuple[str, ...]
    target: str
    guard: Guard
    restart: tuple[str, ...] = ()  # waypoint lists whose first waypoint becomes active
    count: str | None = None  # counter incremented when the edge fires

    @property
    def name(self) -> str:
        src = self.sources[0] if len(self.sources) == 1 else "{" + ",".join(self.sources) + "}"
        return f"{src}->{self.target}"


@dataclass(frozen=True)
class TriggerSpec:
    """Scripted presses of a button: at the given times [s] of the run, every ``every`` s from ``start``, and once
    when a state guard first holds (an operator pressing it on seeing the robot on the table)."""

    name: str
    at: tuple[float, ...] = ()
    every: float | None = None
    start: float = 0.0
    jitter: float = 0.0  # +-s, drawn per run and press
    when: Guard | None = None  # a scripted operator: pressed once, the first time this state guard holds


@dataclass(frozen=True)
class Override:
    """``safety`` (to a node from any other) or ``bail_out`` (to a stabilising node, then back): fired by a trigger
    or by a state guard; ``resume`` (bail_out) is the guard to return to the interrupted node."""

    kind: str
    target: str
    trigger: str | None
    guard: Guard | None
    sources: tuple[str, ...]
    resume: Guard | None = None


@dataclass(frozen=True)
class Success:
    """What a successful run needs, all of it: counters at least, a dwell (node, seconds, guard), a node reached."""

    counters: dict[str, int] = field(default_factory=dict)
    dwell: tuple[str, float, Guard] | None = None
    reach: str | None = None


@dataclass(frozen=True)
class Repertoire:
    """A parsed, checked repertoire file."""

    name: str
    path: Path
    row: int | None
    title: str
    description: str
    paper: str
    hardware: str
    robot: tuple[str, str]
    policies: dict[str, PolicyRef]
    world: World
    nodes: dict[str, NodeSpec]
    start: str
    edges: tuple[EdgeSpec, ...]
    triggers: dict[str, TriggerSpec]
    safety: Override | None
    bail_out: Override | None
    seconds: float
    success: Success
    reseed: str
    check: dict[str, Any]
    fail_when: Guard | None = None  # besides the running policy's terminations

    def missing(self) -> list[PolicyRef]:
        """The policies whose ONNX files do not exist (yet)."""
        return [p for p in self.policies.values() if not p.exists]

    def status(self) -> str:
        """``ready`` or ``waiting for <file> (<symbol>), ...``."""
        missing = self.missing()
        return "ready" if not missing else "waiting for " + ", ".join(p.label() for p in missing)


def available() -> list[str]:
    """Names of the repertoires in ``repertoires/``."""
    return sorted(p.stem for p in REPERTOIRES_DIR.glob("*.yaml"))


def repertoire_path(name: str) -> Path:
    """``repertoires/<name>.yaml``, or a YAML file's path; a ConfigError naming the repertoires otherwise."""
    p = Path(name)
    if p.suffix in (".yaml", ".yml") and p.is_file():
        return p
    names = available()
    if name not in names:
        raise ConfigError(f"unknown repertoire '{name}'{did_you_mean(name, names)}; valid: {', '.join(names)}")
    return REPERTOIRES_DIR / f"{name}.yaml"


def _overlay(base: dict[str, Any], child: dict[str, Any]) -> dict[str, Any]:
    """``child`` laid over ``base``: mappings merge key by key, ``null`` removes a key, anything else replaces."""
    out = dict(base)
    for key, value in child.items():
        if value is None:
            out.pop(key, None)
        elif isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _overlay(out[key], value)
        else:
            out[key] = value
    return out


def _spec(path: Path, seen: tuple[Path, ...] = ()) -> dict[str, Any]:
    if path.resolve() in seen:
        raise ConfigError(f"repertoire {path.stem}: circular base chain")
    with open(path) as f:
        spec = yaml.safe_load(f)
    spec = schema.mapping(f"repertoire file {path}", spec)
    base = spec.pop("base", None)
    name = spec.get("name", path.stem)
    if base:
        base_path = path.parent / f"{base}.yaml" if not str(base).endswith(".yaml") else path.parent / base
        if not base_path.is_file():
            raise ConfigError(f"repertoire {path.stem}: base '{base}' not found beside it ({base_path})")
        spec = _overlay(_spec(base_path, (*seen, path.resolve())), spec)
    spec["name"] = name
    return spec


def _policies(spec: Any) -> dict[str, PolicyRef]:
    out = {}
    for key, value in schema.mapping("policies", spec).items():
        m = schema.keys(f"policies.{key}", value, ("file",), ("task", "symbol"))
        file = Path(m["file"])
        out[key] = PolicyRef(key, file if file.is_absolute() else REPO_ROOT / file, m.get("task"), m.get("symbol", key))
    if not out:
        raise ConfigError("policies: a repertoire needs at least one policy (name: {file: export/<task>.onnx})")
    return out


def _nodes(spec: Any, policies: dict[str, PolicyRef]) -> dict[str, NodeSpec]:
    out = {}
    for name, value in schema.mapping("nodes", spec).items():
        m = schema.keys(f"nodes.{name}", value, ("policy",), ("commands", "description"))
        schema.name_in(f"nodes.{name}.policy", "policy", m["policy"], list(policies))
        out[name] = NodeSpec(
            name,
            m["policy"],
            dict(schema.mapping(f"nodes.{name}.commands", m.get("commands"))),
            m.get("description", ""),
        )
    if not out:
        raise ConfigError("nodes: a repertoire needs at least one node")
    return out


def _triggers(spec: Any, world: World, nodes: tuple[str, ...]) -> dict[str, TriggerSpec]:
    out = {}
    raw = schema.mapping("triggers", spec)
    names = Names(world, tuple(raw), nodes)
    for name, value in raw.items():
        m = schema.keys(f"triggers.{name}", value, (), ("at", "every", "start", "jitter", "when"))
        at = tuple(schema.floats(f"triggers.{name}.at", m.get("at", [])))
        every = m.get("every")
        out[name] = TriggerSpec(
            name,
            at,
            None if every is None else schema.number(f"triggers.{name}.every", every, positive=True),
            schema.number(f"triggers.{name}.start", m.get("start", 0.0)),
            schema.number(f"triggers.{name}.jitter", m.get("jitter", 0.0)),
            parse_guard(f"triggers.{name}.when", m["when"], names) if m.get("when") is not None else None,
        )
    return out


def _edges(spec: Any, nodes: dict[str, NodeSpec], names: Names) -> tuple[EdgeSpec, ...]:
    if not isinstance(spec, list):
        raise ConfigError("edges must be a list of {from, to, when} mappings")
    out = []
    for i, value in enumerate(spec):
        where = f"edges[{i}]"
        m = schema.keys(where, value, ("from", "to"), ("when", "then"))
        src = m["from"] if isinstance(m["from"], list) else [m["from"]]
        src = list(nodes) if src == ["any"] else src
        for s in src:
            schema.name_in(f"{where}.from", "node", s, list(nodes))
        schema.name_in(f"{where}.to", "node", m["to"], list(nodes))
        then = schema.keys(f"{where}.then", m.get("then"), (), ("restart_waypoints", "count"))
        restart = then.get("restart_waypoints") or []
        for r in restart:
            schema.name_in(f"{where}.then.restart_waypoints", "waypoint list", r, list(names.world.waypoints))
        guard = parse_guard(f"{where}.when", m.get("when"), names)
        out.append(EdgeSpec(tuple(src), m["to"], guard, tuple(restart), then.get("count")))
    return tuple(out)


def _override(kind: str, spec: Any, nodes: dict[str, NodeSpec], names: Names) -> Override | None:
    if spec is None:
        return None
    optional = ("trigger", "when", "from") + (("resume",) if kind == "bail_out" else ())
    m = schema.keys(kind, spec, ("to",), optional)
    target = schema.name_in(f"{kind}.to", "node", m["to"], list(nodes))
    trigger = m.get("trigger")
    if trigger is not None:
        schema.name_in(f"{kind}.trigger", "trigger", trigger, list(names.triggers))
    guard = parse_guard(f"{kind}.when", m["when"], names) if m.get("when") is not None else None
    if trigger is None and guard is None:
        raise ConfigError(f"{kind}: give a trigger, a state guard (when), or both")
    sources = m.get("from") or [n for n in nodes if n != target]
    for s in sources:
        schema.name_in(f"{kind}.from", "node", s, list(nodes))
    resume = parse_guard(f"{kind}.resume", m.get("resume"), names) if kind == "bail_out" else None
    return Override(kind, target, trigger, guard, tuple(sources), resume)


def _reachable(start: str, edges: tuple[EdgeSpec, ...], overrides: list[Override]) -> set[str]:
    seen, todo = {start}, [start]
    while todo:
        node = todo.pop()
        nxt = [e.target for e in edges if node in e.sources]
        nxt += [o.target for o in overrides if node in o.sources]
        for n in nxt:
            if n not in seen:
                seen.add(n)
                todo.append(n)
    return seen


def _success(spec: Any, nodes: dict[str, NodeSpec], edges: tuple[EdgeSpec, ...], names: Names) -> Success:
    m = schema.keys("success", spec, (), ("counter", "dwell", "reach"))
    counters = {}
    counted = {e.count for e in edges if e.count}
    if m.get("counter") is not None:
        c = schema.keys("success.counter", m["counter"], ("name", "at_least"))
        schema.name_in("success.counter.name", "counter (an edge's then.count)", c["name"], sorted(counted))
        counters[c["name"]] = int(schema.number("success.counter.at_least", c["at_least"], positive=True))
    dwell = None
    if m.get("dwell") is not None:
        d = schema.keys("success.dwell", m["dwell"], ("node", "seconds"), ("when",))
        schema.name_in("success.dwell.node", "node", d["node"], list(nodes))
        guard = parse_guard("success.dwell.when", d.get("when"), names)
        dwell = (d["node"], schema.number("success.dwell.seconds", d["seconds"], positive=True), guard)
    reach = m.get("reach")
    if reach is not None:
        schema.name_in("success.reach", "node", reach, list(nodes))
    if not (counters or dwell or reach):
        raise ConfigError("success: give at least one of counter, dwell, reach")
    return Success(counters, dwell, reach)


def parse_repertoire(spec: dict[str, Any], path: Path) -> Repertoire:
    """Check a repertoire mapping (after ``base:``) and build the :class:`Repertoire`."""
    m = schema.keys(
        f"repertoire {spec.get('name', path.stem)}", spec, ("policies", "nodes", "edges", "success"), TOP_KEYS
    )
    policies = _policies(m["policies"])
    world = parse_world(m.get("world"))
    nodes = _nodes(m["nodes"], policies)
    triggers = _triggers(m.get("triggers"), world, tuple(nodes))
    names = Names(world, tuple(triggers), tuple(nodes))
    start = schema.name_in("start", "node", m.get("start", next(iter(nodes))), list(nodes))
    edges = _edges(m["edges"], nodes, names)
    safety = _override("safety", m.get("safety"), nodes, names)
    bail_out = _override("bail_out", m.get("bail_out"), nodes, names)
    overrides = [o for o in (safety, bail_out) if o is not None]
    unreachable = [n for n in nodes if n not in _reachable(start, edges, overrides)]
    if unreachable:
        raise ConfigError(
            f"nodes {', '.join(unreachable)} unreachable from the start node '{start}': no edge, safety or bail_out "
            f"leads there (edges: {', '.join(e.name for e in edges) or 'none'})"
        )
    robot = schema.keys("robot", m.get("robot"), (), ("version", "head"))
    version = schema.name_in("robot.version", "robot version", robot.get("version", "locked"), ["locked", "yoll"])
    head = schema.name_in("robot.head", "head", robot.get("head", "box"), ["box", "mesh"])
    run = schema.keys("run", m.get("run"), (), ("seconds",))
    if world.start.state is not None:
        schema.name_in("world.start.state", "policy", world.start.state, list(policies))
    row = m.get("row")
    if row is not None and not isinstance(row, int):
        raise ConfigError(f"row must be a Table 1 row number, got {row!r}")
    return Repertoire(
        name=str(m["name"]),
        path=path,
        row=row,
        title=str(m.get("title", m["name"])),
        description=str(m.get("description", "")),
        paper=str(m.get("paper", "")),
        hardware=str(m.get("hardware", "")),
        robot=(version, head),
        policies=policies,
        world=world,
        nodes=nodes,
        start=start,
        edges=edges,
        triggers=triggers,
        safety=safety,
        bail_out=bail_out,
        seconds=schema.number("run.seconds", run.get("seconds", 30.0), positive=True),
        success=_success(m["success"], nodes, edges, names),
        reseed=schema.name_in("reseed", "reseed mode", m.get("reseed", "setpoints"), list(RESEED)),
        check=dict(schema.mapping("check", m.get("check"))),
        fail_when=parse_guard("fail_when", m.get("fail_when", FAIL_WHEN), names)
        if m.get("fail_when", FAIL_WHEN)
        else None,
    )


def load_repertoire(name: str) -> Repertoire:
    """Read and check ``repertoires/<name>.yaml`` (or a YAML file)."""
    path = repertoire_path(name)
    return parse_repertoire(_spec(path), path)


def trigger_times(spec: TriggerSpec, seconds: float) -> list[float]:
    """The press times [s] of a trigger over a run of ``seconds`` (before jitter)."""
    times = list(spec.at)
    if spec.every is not None:
        times += [spec.start + k * spec.every for k in range(math.floor((seconds - spec.start) / spec.every) + 1)]
    return sorted(t for t in times if t <= seconds)
