"""Edge guards: trees of named predicates (``umv_lab/orchestrator/predicates.py``), parsed from a repertoire file.

```yaml
when: {timer: 0.8}                                   # one predicate, its main parameter given as a scalar
when: {waypoint_reached: {list: loop}, yaw_aligned: {target: table, symmetric: true}}   # a mapping: all hold
when: {any: [{trigger: kip_down}, {about_to_fall: {}}]}                               # all / any / not
```

A guard is refused at load time (one ConfigError naming what is valid) for an unknown predicate, an unknown or
missing parameter, or a reference to a waypoint list, box, region, trigger or node that the repertoire lacks.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from umv_lab.errors import ConfigError, did_you_mean
from umv_lab.orchestrator import schema
from umv_lab.orchestrator.predicates import PREDICATES, REQUIRED, Context, Predicate
from umv_lab.orchestrator.world import World

COMBINATORS = ("all", "any", "not")


@dataclass(frozen=True)
class Names:
    """What a guard may refer to: the world's waypoint lists and places, the triggers, the nodes."""

    world: World
    triggers: tuple[str, ...]
    nodes: tuple[str, ...]


class Guard:
    """A boolean function of the :class:`Context`, for all robots."""

    def __call__(self, ctx: Context) -> np.ndarray:
        raise NotImplementedError

    def triggers(self) -> set[str]:
        """The triggers this guard reads (consumed when its edge fires)."""
        return set()

    def describe(self) -> str:
        raise NotImplementedError


@dataclass
class Pred(Guard):
    predicate: Predicate
    params: dict[str, Any]

    def __call__(self, ctx: Context) -> np.ndarray:
        return np.asarray(self.predicate.fn(ctx, self.params), dtype=bool)

    def triggers(self) -> set[str]:
        return {self.params["name"]} if self.predicate.name == "trigger" else set()

    def describe(self) -> str:
        inner = ", ".join(f"{k}={v}" for k, v in self.params.items())
        return f"{self.predicate.name}({inner})"


@dataclass
class All(Guard):
    parts: list[Guard]

    def __call__(self, ctx: Context) -> np.ndarray:
        out = np.ones(ctx.frame.num_envs, dtype=bool)
        for g in self.parts:
            out &= g(ctx)
        return out

    def triggers(self) -> set[str]:
        return set().union(*(g.triggers() for g in self.parts))

    def describe(self) -> str:
        return " and ".join(g.describe() for g in self.parts) or "always"


@dataclass
class AnyOf(Guard):
    parts: list[Guard]

    def __call__(self, ctx: Context) -> np.ndarray:
        out = np.zeros(ctx.frame.num_envs, dtype=bool)
        for g in self.parts:
            out |= g(ctx)
        return out

    def triggers(self) -> set[str]:
        return set().union(*(g.triggers() for g in self.parts))

    def describe(self) -> str:
        return "(" + " or ".join(g.describe() for g in self.parts) + ")"


@dataclass
class Not(Guard):
    part: Guard

    def __call__(self, ctx: Context) -> np.ndarray:
        return ~self.part(ctx)

    def describe(self) -> str:
        return f"not {self.part.describe()}"


def _check_reference(where: str, pred: str, key: str, value: Any, names: Names) -> None:
    world = names.world
    if key == "list":
        schema.name_in(where, "waypoint list", value, list(world.waypoints))
    elif key in ("place", "box"):
        if isinstance(value, list):
            schema.floats(where, value, 2)
        else:
            valid = [b.name for b in world.boxes] if key == "box" else [*world.places, *world.waypoints]
            schema.name_in(where, "box" if key == "box" else "place", value, valid)
    elif key == "target" and not isinstance(value, int | float):
        schema.name_in(
            where, "yaw target (a number, box, region or waypoint list)", value, [*world.places, *world.waypoints]
        )
    elif key == "name" and pred == "trigger":
        schema.name_in(where, "trigger", value, list(names.triggers))
    elif key == "node":
        schema.name_in(where, "node", value, list(names.nodes))
    elif key == "bodies":
        for b in value if isinstance(value, list) else [value]:
            schema.name_in(where, "sensed body", b, ["bike", "head", "rear_wheel", "front_wheel"])
    elif key == "index" and value not in ("last", "any") and not isinstance(value, int):
        raise ConfigError(f"{where}: index must be last, any or a waypoint number, got {value!r}")


def _predicate(where: str, name: str, spec: Any, names: Names) -> Pred:
    pred = PREDICATES[name]
    if spec is not None and not isinstance(spec, dict):
        if pred.shorthand is None:
            raise ConfigError(f"{where}: {name} takes a mapping of {', '.join(pred.params)}, got {spec!r}")
        spec = {pred.shorthand: spec}
    given = schema.keys(where, spec, (), tuple(pred.params))
    params = {k: given.get(k, default) for k, default in pred.params.items()}
    missing = [k for k, v in params.items() if v is REQUIRED]
    if missing:
        raise ConfigError(f"{where}: {name} needs {', '.join(missing)} (parameters: {', '.join(pred.params)})")
    for key, value in params.items():
        default = pred.params[key]
        if isinstance(default, bool) and not isinstance(value, bool):
            raise ConfigError(f"{where}.{key} must be true or false, got {value!r}")
        if isinstance(default, list) and not isinstance(value, list):
            value = params[key] = [value]
        if isinstance(default, float) and not isinstance(value, bool) and not isinstance(value, int | float):
            raise ConfigError(f"{where}.{key} must be a number, got {value!r}")
        _check_reference(f"{where}.{key}", name, key, value, names)
    return Pred(pred, params)


def parse_guard(where: str, spec: Any, names: Names) -> Guard:
    """The guard of ``spec`` (a mapping of predicates, all of which must hold; ``all``/``any``/``not`` nest)."""
    if spec is None:
        return All([])
    if isinstance(spec, list):
        return All([parse_guard(f"{where}[{i}]", s, names) for i, s in enumerate(spec)])
    m = schema.mapping(where, spec)
    parts: list[Guard] = []
    for key, value in m.items():
        at = f"{where}.{key}"
        if key in ("all", "any"):
            if not isinstance(value, list):
                raise ConfigError(f"{at} must be a list of guards")
            sub = [parse_guard(f"{at}[{i}]", s, names) for i, s in enumerate(value)]
            parts.append(All(sub) if key == "all" else AnyOf(sub))
        elif key == "not":
            parts.append(Not(parse_guard(at, value, names)))
        elif key in PREDICATES:
            parts.append(_predicate(at, key, value, names))
        else:
            valid = [*PREDICATES, *COMBINATORS]
            raise ConfigError(
                f"{where}: unknown predicate '{key}'{did_you_mean(str(key), valid)}; valid: {', '.join(valid)}"
            )
    return parts[0] if len(parts) == 1 else All(parts)
