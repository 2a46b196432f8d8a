"""Compose a run configuration from a task file, a curriculum file and ``key=value`` overrides.

Overrides follow Hydra's syntax: ``task=drive`` and ``curriculum=<name>`` pick config-group files (or name
a YAML file anywhere: ``task=path/to/my_task.yaml``), ``a.b=value`` sets an existing key (a misspelt key is
an error naming the valid ones), ``+a.b=value`` adds a new key, ``~a.b`` removes one. Values are parsed by
OmegaConf like Hydra's (``1e-3``, ``[1, 2]``, ``true``).
"""

from __future__ import annotations

import copy
import os
from dataclasses import asdict, fields
from pathlib import Path
from typing import Any

import yaml
from omegaconf import OmegaConf

from umv_lab.cli.options import Command, Option, num_envs_option
from umv_lab.config.paths import CURRICULA_DIR, LOGS_DIR, TASKS_DIR
from umv_lab.errors import ConfigError, did_you_mean
from umv_lab.sim.config import SimCfg

RUN_DEFAULTS: dict[str, Any] = {
    "logdir": str(LOGS_DIR),  # runs go to <logdir>/<task>/<time>
    "run_name": None,
    "checkpoint": None,  # for play/export/eval: a run dir or a model_*.pt
    "stop_after_s": None,  # train: end with a checkpoint at the first iteration end this many seconds in
}


def available(directory: Path) -> list[str]:
    """Names of the YAML files in ``directory``."""
    return sorted(p.stem for p in directory.glob("*.yaml"))


def available_tasks() -> list[str]:
    """Registered task names (files ``tasks/<name>.yaml``)."""
    return available(TASKS_DIR)


def _read_yaml(path: Path) -> dict[str, Any]:
    with open(path) as f:
        data = yaml.safe_load(f)
    return data or {}


def is_file_name(name: str) -> bool:
    """Whether a task or curriculum is named by its file (``*.yaml``, ``*.yml`` or a path with a directory)."""
    return name.endswith((".yaml", ".yml")) or "/" in name or os.sep in name


def _pick(directory: Path, name: str, group: str, relative_to: Path | None = None) -> Path:
    """The file of ``name``: ``<directory>/<name>.yaml``, or ``name`` itself when it is a file name (a relative
    one taken from ``relative_to``, else from the working directory)."""
    if is_file_name(name):
        path = Path(name) if relative_to is None or Path(name).is_absolute() else relative_to / name
        if not path.is_file():
            raise ConfigError(f"{group} file '{path}' does not exist")
        return path
    names = available(directory)
    if name not in names:
        raise ConfigError(f"unknown {group} '{name}'{did_you_mean(name, names)}; valid: {', '.join(names)}")
    return directory / f"{name}.yaml"


def _merged(base: dict[str, Any], update: dict[str, Any]) -> dict[str, Any]:
    """``update`` laid over ``base``: mappings merge key by key, anything else is replaced."""
    out = copy.deepcopy(base)
    for key, value in update.items():
        out[key] = _merged(out[key], value) if isinstance(value, dict) and isinstance(out.get(key), dict) else value
    return out


def task_spec(task: str, _seen: tuple[Path, ...] = (), _relative_to: Path | None = None) -> dict[str, Any]:
    """The task file of ``task`` (a name in ``tasks/`` or a YAML file's path); a file with ``base: <task>``
    holds only what differs from that task (a relative ``base`` path is taken from the file's directory).
    ``name`` is the file's own (default: the file's stem), never its base's."""
    path = _pick(TASKS_DIR, task, "task", _relative_to)
    if path.resolve() in _seen:
        chain = " -> ".join(p.stem for p in (*_seen, path.resolve()))
        raise ConfigError(f"task {task}: circular base chain {chain}")
    spec = _read_yaml(path)
    if not isinstance(spec, dict):
        raise ConfigError(f"task file '{path}' must hold a mapping, got {type(spec).__name__}")
    curriculum = (spec.get("defaults") or {}).get("curriculum")
    if isinstance(curriculum, str) and is_file_name(curriculum) and not Path(curriculum).is_absolute():
        spec["defaults"]["curriculum"] = str(path.parent / curriculum)  # beside the task file
    base = spec.pop("base", None)
    name = spec.get("name", path.stem)
    merged = _merged(task_spec(str(base), (*_seen, path.resolve()), path.parent), spec) if base else spec
    merged["name"] = name
    return merged


def _sim_defaults() -> dict[str, Any]:
    """``SimCfg``'s defaults as a run configuration's ``sim`` section (``num_envs`` and ``formulation`` come
    from ``env.num_envs`` and the task's formulation)."""
    sim = asdict(SimCfg())
    del sim["num_envs"], sim["formulation"]
    return sim


def compose_task(task: str, curriculum: str | None = None) -> dict[str, Any]:
    """The full configuration of ``task`` with its (or the given) curriculum, before overrides."""
    spec = task_spec(task)
    missing = [k for k in ("formulation", "env", "agent") if k not in spec]
    if missing:
        raise ConfigError(f"task {task}: missing {', '.join(missing)} (give them, or base: <task> to start from one)")
    curriculum = curriculum or (spec.get("defaults") or {}).get("curriculum") or "none"
    terms = _read_yaml(_pick(CURRICULA_DIR, curriculum, "curriculum"))
    sim = {**_sim_defaults(), **(spec.get("sim") or {})}
    unknown = set(sim) - {f.name for f in fields(SimCfg)} | ({"num_envs", "formulation"} & set(spec.get("sim") or {}))
    if unknown:
        raise ConfigError(
            f"task {task}: unknown sim keys {sorted(unknown)}; valid: {', '.join(f.name for f in fields(SimCfg))}"
        )
    env = copy.deepcopy(spec["env"])
    env["curriculum"] = {**terms, **(env.get("curriculum") or {})}  # a task's own terms add to (or replace) the file's
    return {
        "task": spec["name"],
        "formulation": spec["formulation"],
        "description": spec.get("description", ""),
        "curriculum": curriculum,
        "sim": sim,
        "env": env,
        "agent": spec["agent"],
        "run": dict(RUN_DEFAULTS),
    }


def _split(override: str) -> tuple[str, str, Any]:
    if override.startswith("~"):
        return "~", override[1:], None
    if "=" not in override:
        raise ConfigError(f"bad override '{override}': expected key=value, +key=value or ~key")
    key, raw = override.split("=", 1)
    op = "+" if key.startswith("+") else "="
    key = key.lstrip("+")
    try:  # OmegaConf's YAML grammar, as Hydra parses override values ("3e-4" is a float)
        value = OmegaConf.to_container(OmegaConf.from_dotlist([f"v={raw}"]))["v"]
    except Exception as e:
        raise ConfigError(f"bad value in '{override}': {e.__class__.__name__}") from None
    return op, key, value


def _walk(cfg: dict[str, Any], key: str, create: bool) -> tuple[dict[str, Any], str]:
    parts = key.split(".")
    node = cfg
    for i, p in enumerate(parts[:-1]):
        if not isinstance(node, dict):
            raise ConfigError(f"cannot set '{key}': '{'.'.join(parts[:i])}' is not a mapping")
        if p not in node:
            if create:
                node[p] = {}
            else:
                raise ConfigError(
                    f"unknown key '{'.'.join(parts[: i + 1])}'{did_you_mean(p, list(node))}; "
                    f"valid under '{'.'.join(parts[:i]) or '<root>'}': {', '.join(map(str, node))}"
                )
        node = node[p]
    if not isinstance(node, dict):
        raise ConfigError(f"cannot set '{key}': '{'.'.join(parts[:-1])}' is not a mapping")
    return node, parts[-1]


# counts that must be positive whatever the task says
POSITIVE_COUNTS = ("env.num_envs", "agent.max_iterations", "agent.num_steps_per_env", "agent.save_interval")
POSITIVE = (*POSITIVE_COUNTS, "env.episode_length_s")
# counts: an override must give an integer (other numbers may be written either way)
INTEGER = (
    *POSITIVE_COUNTS,
    "agent.seed",
    "sim.decimation",
    "sim.num_obstacles",
    "sim.nconmax",
    "sim.njmax",
    "sim.solver_iterations",
    "sim.ls_iterations",
)


def _checked(key: str, old: Any, value: Any) -> Any:
    """``value`` for a key that held ``old``: a boolean for a boolean, a number for a number (an integer
    for a count, ``INTEGER``), positive for ``POSITIVE``; text and containers take anything."""
    is_number = isinstance(value, int | float) and not isinstance(value, bool)
    if isinstance(old, bool) and not isinstance(value, bool):
        raise ConfigError(f"'{key}={value}': expected true or false, as the task's value {old!r} is")
    if isinstance(old, int | float) and not isinstance(old, bool):
        if key in INTEGER and not (is_number and isinstance(value, int)):
            raise ConfigError(f"'{key}={value}': expected an integer, as the task's value {old!r} is")
        if not is_number:
            raise ConfigError(f"'{key}={value}': expected a number, as the task's value {old!r} is")
        if isinstance(old, float):
            value = float(value)
    if key in POSITIVE and is_number and value <= 0:
        raise ConfigError(f"'{key}={value}': must be positive")
    return value


def apply_overrides(cfg: dict[str, Any], overrides: list[str]) -> dict[str, Any]:
    """Apply ``key=value`` / ``+key=value`` / ``~key`` overrides to ``cfg`` in place."""
    for ov in overrides:
        op, key, value = _split(ov)
        node, leaf = _walk(cfg, key, create=(op == "+"))
        if op == "~":
            if leaf not in node:
                raise ConfigError(f"cannot remove '{key}': no such key")
            del node[leaf]
        elif op == "=" and leaf not in node:
            where = key.rsplit(".", 1)[0] if "." in key else "<root>"
            raise ConfigError(
                f"unknown key '{key}'{did_you_mean(leaf, list(node))}; valid under '{where}': "
                f"{', '.join(map(str, node))} (use +{key}=... to add a key)"
            )
        else:
            node[leaf] = _checked(key, node[leaf], value) if op == "=" else value
    return cfg


TRAIN_OPTIONS = Command(
    "train",
    (
        Option("task", help="a task name (tasks/<name>.yaml) or the path of a task YAML file"),
        Option("curriculum", help="a curriculum name (curricula/<name>.yaml) or a YAML path [default: the task's]"),
        Option("resume", help="a run directory to continue (its config.yaml, then the overrides)"),
        num_envs_option("environments (per process under torchrun) [default: the task's]", override=True),
    ),
    overrides=True,
    usage="train task=<name|file.yaml> | resume=<run dir> [options] [overrides]",
)


def read_run_config(path: Path) -> dict[str, Any]:
    """A run's saved ``config.yaml``, with the simulation settings added since it was written at their defaults
    (each new ``SimCfg`` field defaults to the behaviour before it existed)."""
    cfg = _read_yaml(path)
    cfg["sim"] = {**_sim_defaults(), **(cfg.get("sim") or {})}
    return cfg


def load_run_config(args: list[str]) -> dict[str, Any]:
    """Configuration for ``umv train``: from ``resume=<run dir>`` or ``task=<name | file.yaml>``, then overrides."""
    opts, overrides = TRAIN_OPTIONS.parse(args)
    if opts["resume"]:
        run_dir = Path(opts["resume"])
        path = run_dir / "config.yaml"
        if not path.is_file():
            raise ConfigError(f"resume: '{run_dir}' is not a run directory (no config.yaml there)")
        cfg = read_run_config(path)
        # keys of this command that a run's config does not keep (stop_after_s) or that came after it was written
        cfg["run"] = {**RUN_DEFAULTS, **(cfg.get("run") or {}), "resume_dir": str(run_dir)}
    elif opts["task"]:
        cfg = compose_task(opts["task"], opts["curriculum"])
    else:
        raise ConfigError(f"missing task=<name | file.yaml>; valid names: {', '.join(available_tasks())}")
    return apply_overrides(cfg, overrides)


def sim_cfg(cfg: dict[str, Any]) -> SimCfg:
    """The SimCfg of a run configuration (``env.num_envs`` and ``formulation`` included)."""
    s = dict(cfg["sim"])
    s["num_envs"] = int(cfg["env"]["num_envs"])
    s["formulation"] = cfg["formulation"]
    valid = {f.name for f in fields(SimCfg)}
    for k in s:
        if k not in valid:
            raise ConfigError(
                f"unknown key 'sim.{k}'{did_you_mean(k, sorted(valid))}; valid: {', '.join(sorted(valid))}"
            )
    try:
        return SimCfg(**s)
    except ValueError as e:
        raise ConfigError(str(e)) from None
