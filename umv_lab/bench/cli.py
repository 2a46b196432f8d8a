"""``umv bench physics|env|ppo|all``: env-steps/s against the number of worlds; ``umv bench train``: time to a skill.

Options (key=value, ``umv bench --help``): ``sim.device`` (cpu), ``env.num_envs`` (alias ``num_envs``; a list,
default 64,256 on CPU and 1024,4096,8192 on CUDA), ``task`` (drive, or a task YAML file), ``steps`` (policy
steps timed), ``iterations`` (PPO iterations timed), ``eager`` (also time without graph capture, default true
for physics), ``out`` (write the table as JSON), ``profile`` (time of each section of the env step: on CUDA GPU
time, kernels and costliest kernels; adds the physics section's rate and share to the row),
``env_states`` (also time the physics alone from the states the env produces, random actions).
``umv bench train task=<task> target=<metric>:<value> [minutes=..] [run=<dir>]``: training time and env-steps
until training-time metrics first reach their targets (``umv_lab/bench/time_to_skill.py``).
``umv bench contacts task=<task>``: what the solver is given in the env's states: contacts and constraint rows
per world against their buffers, broadphase pairs, solver iterations, contacts by geom pair.
``umv bench fidelity [sim.*=...]``: scripted drop and roll probes of the contacts (``umv_lab/bench/fidelity.py``),
the figures a physics change must keep.
Any other ``a.b=value`` / ``+a.b=value`` / ``~a.b`` argument overrides the task config, as in ``umv train``.
"""

from __future__ import annotations

import json
import platform
import time
from typing import Any

import torch

from umv_lab.cli.options import Command, Option, num_envs_option
from umv_lab.errors import ConfigError

MODES = ("physics", "env", "ppo", "all", "train", "contacts", "fidelity")
OPTIONS = Command(
    "bench",
    (
        Option("mode", help="what to time", choices=MODES, positional=True),
        Option("sim.device", default="cpu", help="cpu or cuda"),
        num_envs_option(
            "worlds, a list such as 64,256 [default 64,256 on CPU, 1024,4096,8192 on CUDA]", "ints", positive=True
        ),
        Option("task", default="drive", help="a task name or a task YAML file"),
        Option("steps", "int", 100, "policy steps timed", positive=True),
        Option("iterations", "int", 3, "PPO iterations timed", positive=True),
        Option("eager", "bool", True, "physics: also time the simulation without graph capture"),
        Option("out", help="write the table as JSON to this file"),
        Option("profile", "bool", False, "env: the time of each section of the env step"),
        Option("env_states", "bool", False, "physics: also time the physics from the states the env produces"),
        Option("target", help="train: <metric>:<value>[,...] (or >=, <=) that a training run must reach"),
        Option("minutes", "float", 60.0, "train: wall-clock limit of the training run", positive=True),
        Option("run", help="train: read this finished run's events instead of training"),
    ),
    overrides=True,
    usage="bench physics|env|ppo|all|train|contacts|fidelity [options] [overrides]",
)


def _parse(args: list[str]) -> tuple[str, dict[str, Any]]:
    opts, overrides = OPTIONS.parse(args)
    if not opts["mode"]:
        raise ConfigError(f"bench: first argument must be one of {', '.join(MODES)}")
    opts["overrides"] = overrides
    if opts["env.num_envs"] is None and opts["mode"] != "train":  # train: the task's own number
        opts["env.num_envs"] = [1024, 4096, 8192] if str(opts["sim.device"]).startswith("cuda") else [64, 256]
    opts["num_envs"] = opts.pop("env.num_envs")
    return opts["mode"], opts


def _sync(device: str) -> None:
    if device.startswith("cuda"):
        torch.cuda.synchronize()


def _cfg(task: str, device: str, n: int, use_graph: bool = True, overrides: list[str] | None = None) -> dict[str, Any]:
    from umv_lab.config.loader import apply_overrides, compose_task

    cfg = apply_overrides(compose_task(task), list(overrides or []))
    cfg["sim"]["device"] = device
    cfg["sim"]["use_graph"] = use_graph
    cfg["env"]["num_envs"] = n
    return cfg


def _timed_rate(device: str, n: int, steps: int, step: Any) -> float:
    """Env-steps/s of ``steps`` calls of ``step()`` for ``n`` envs, between two device synchronisations."""
    _sync(device)
    t0 = time.perf_counter()
    for _ in range(steps):
        step()
    _sync(device)
    return n * steps / (time.perf_counter() - t0)


def _env_and_action(task: str, device: str, n: int, overrides: list[str]) -> tuple[Any, torch.Tensor]:
    from umv_lab.envs.factory import make_env

    env = make_env(_cfg(task, device, n, overrides=overrides), log=False)
    return env, torch.zeros(n, env.action_manager.action_dim, device=env.device)


def bench_physics(task: str, device: str, n: int, steps: int, use_graph: bool, overrides: list[str]) -> float:
    """Policy steps/s of the simulation alone: from rest, zero setpoints, no managers."""
    from umv_lab.config.loader import sim_cfg
    from umv_lab.sim.simulation import Simulation

    sim = Simulation(sim_cfg(_cfg(task, device, n, use_graph, overrides)), log=False)
    n_act = len(sim.actuator.joint_names)
    pos = torch.zeros(n, n_act, device=sim.torch_device)
    for _ in range(5):
        sim.step()
    return _timed_rate(device, n, steps, lambda: (sim.set_joint_targets(pos, pos), sim.step()))


def bench_physics_in_env_states(task: str, device: str, n: int, steps: int, overrides: list[str]) -> float:
    """Policy steps/s of the simulation alone from the states the full env produces: 100 env steps with
    random actions first (falls, resets, pushes), then only the action terms and the captured substeps,
    with random actions. Contact work depends on the states; this separates it from the managers' cost."""
    env, act = _env_and_action(task, device, n, overrides)
    with torch.inference_mode():
        for _ in range(100):
            env.step(act.uniform_(-1, 1))
        return _timed_rate(device, n, steps, lambda: (env.action_manager.process(act.uniform_(-1, 1)), env.sim.step()))


def bench_env(
    task: str, device: str, n: int, steps: int, overrides: list[str], profile: bool = False
) -> tuple[float, dict[str, float]]:
    """Policy steps/s of the full environment step with every manager of ``task``; with ``profile``, also the
    section profile's figures (the physics section's rate in the env's own states and its share)."""
    env, act = _env_and_action(task, device, n, overrides)
    for _ in range(5):
        env.step(act)
    with torch.inference_mode():
        rate = _timed_rate(device, n, steps, lambda: env.step(act.uniform_(-1, 1)))
    extra: dict[str, float] = {}
    if profile:
        from umv_lab.bench.profile import print_section_profile

        extra = print_section_profile(env, act, steps=min(steps, 50))
    return rate, extra


def bench_ppo(task: str, device: str, n: int, iterations: int, overrides: list[str]) -> tuple[float, float]:
    """Env steps/s of full PPO iterations (collection and update), after two warm-up iterations, and the
    seconds per iteration spent in the update (timed between two device synchronisations)."""
    from umv_lab.envs.factory import make_env
    from umv_lab.rl.train import make_runner

    cfg = _cfg(task, device, n, overrides=overrides)
    env = make_env(cfg, log=False)
    runner = make_runner(env, cfg, log_dir=None)
    runner.learn(2)  # the first update is eager, the second captures the graphed update
    update, spent = runner.alg.update, [0.0]

    def timed_update() -> Any:
        _sync(device)
        t = time.perf_counter()
        out = update()
        _sync(device)
        spent[0] += time.perf_counter() - t
        return out

    runner.alg.update = timed_update
    _sync(device)
    t0 = time.perf_counter()
    runner.learn(iterations)
    _sync(device)
    rate = n * int(cfg["agent"]["num_steps_per_env"]) * iterations / (time.perf_counter() - t0)
    return rate, spent[0] / iterations


def bench_contacts(o: dict[str, Any], device: str) -> int:
    """``umv bench contacts``: contacts, constraint rows, broadphase pairs and solver iterations of the task's
    physics in its own env states (``umv_lab/bench/physics_counts.py``), per number of worlds."""
    from umv_lab.bench.physics_counts import format_counts, physics_counts
    from umv_lab.envs.factory import make_env

    results = []
    for n in o["num_envs"]:
        env = make_env(_cfg(o["task"], device, n, overrides=o["overrides"]), log=False)
        counts = physics_counts(env, steps=o["steps"])
        print(
            format_counts(counts, f"physics counts of task {o['task']}, {n} worlds, {o['steps']} random-action steps")
        )
        results.append(counts)
    if o["out"]:
        with open(o["out"], "w") as f:
            json.dump({"task": o["task"], "device": device, "overrides": o["overrides"], "rows": results}, f, indent=2)
    return 0


def bench_fidelity(o: dict[str, Any], device: str) -> int:
    """``umv bench fidelity``: the drop and roll probes on the task's simulation settings and the overrides."""
    from dataclasses import asdict

    from umv_lab.bench.fidelity import format_fidelity, run_fidelity
    from umv_lab.config.loader import sim_cfg

    sim = asdict(sim_cfg(_cfg(o["task"], device, 1, overrides=o["overrides"])))
    keep = {k: sim[k] for k in sim if k not in ("num_envs", "device", "num_obstacles", "use_graph")}
    result = run_fidelity(keep, device=device)
    result["hardware"] = hardware(device)
    print(format_fidelity(result))
    if o["out"]:
        with open(o["out"], "w") as f:
            json.dump({"task": o["task"], "overrides": o["overrides"], **result}, f, indent=2)
    return 0


def bench_train(o: dict[str, Any], device: str) -> int:
    """``umv bench train``: time to a skill, from a new training run or a finished run's events."""
    from pathlib import Path

    from umv_lab.bench.time_to_skill import parse_targets, report, train_until, watch_run

    targets = parse_targets(o["target"] or "")
    if o["run"]:
        watch = watch_run(Path(o["run"]), targets)
        unknown = watch.unknown_metrics()
        if unknown:
            raise ConfigError(f"bench train: {o['run']} logged no metric named {', '.join(unknown)}")
        print(report(watch, f"events of {o['run']}", "the run's own hardware"))
        return 0
    from umv_lab.config.loader import load_run_config

    worlds = o["num_envs"] or []
    if len(worlds) > 1:
        raise ConfigError(f"bench train: give one env.num_envs, got {worlds}")
    args = [f"task={o['task']}", f"sim.device={device}", *[f"env.num_envs={n}" for n in worlds], *o["overrides"]]
    cfg = load_run_config(args)
    watch, run_dir, wall = train_until(cfg, targets, float(o["minutes"]))
    where = f"task {o['task']}, {cfg['env']['num_envs']} worlds, run {run_dir}"
    print(report(watch, where, hardware(device), wall))
    return 0


def hardware(device: str) -> str:
    """A one-line description of the machine that ran the benchmark."""
    if device.startswith("cuda"):
        return f"{torch.cuda.get_device_name(device)} (torch {torch.__version__})"
    import os

    return f"{platform.processor() or platform.machine()} CPU, {os.cpu_count()} cores (torch {torch.__version__})"


def run_bench(args: list[str]) -> int:
    """Run the benchmarks and print a table of env-steps/s."""
    mode, o = _parse(args)
    from umv_lab.sim.backend import resolve_device

    device = resolve_device(str(o["sim.device"]))
    if mode == "train":
        return bench_train(o, device)
    if mode == "contacts":
        return bench_contacts(o, device)
    if mode == "fidelity":
        return bench_fidelity(o, device)
    rows = []
    ov = o["overrides"]
    for n in o["num_envs"]:
        row: dict[str, Any] = {"num_envs": n}
        if mode in ("physics", "all"):
            row["physics_graph"] = bench_physics(o["task"], device, n, o["steps"], True, ov)
            if o["env_states"]:
                row["physics_env_states"] = bench_physics_in_env_states(o["task"], device, n, o["steps"], ov)
            if o["eager"]:
                row["physics_eager"] = bench_physics(o["task"], device, n, max(o["steps"] // 5, 5), False, ov)
        if mode in ("env", "all"):
            row["env"], profiled = bench_env(o["task"], device, n, o["steps"], ov, bool(o["profile"]))
            row.update(profiled)
        if mode in ("ppo", "all"):
            row["ppo"], row["ppo_update_s"] = bench_ppo(o["task"], device, n, o["iterations"], ov)
        # (b)/(a) and (c)/(a) against the at-rest physics and, when profiled, the physics inside the env (the
        # profile's own env/physics_in_env, a share of the step's time, is kept)
        for suffix, base in (("physics", row.get("physics_graph")), ("physics_in_env", row.get("physics_in_env"))):
            for k in ("env", "ppo"):
                if base and k in row:
                    row.setdefault(f"{k}/{suffix}", row[k] / base)
        rows.append(row)
        print(json.dumps({k: (round(v, 3) if isinstance(v, float) else v) for k, v in row.items()}), flush=True)
    keys = [k for k in rows[0] if k not in ("num_envs", "ppo_update_s")]
    print(f"\nenv-steps/s on {hardware(device)}, task {o['task']}, {device}" + (f", overrides {ov}" if ov else ""))
    print("| worlds | " + " | ".join(keys) + " |")
    print("|---" * (len(keys) + 1) + "|")
    for r in rows:
        cells = [f"{r[k]:.2f}" if "/" in k else f"{r[k]:,.0f}" for k in keys]
        print(f"| {r['num_envs']} | " + " | ".join(cells) + " |")
    if o["out"]:
        with open(o["out"], "w") as f:
            info = {"hardware": hardware(device), "device": device, "task": o["task"], "overrides": ov, "rows": rows}
            json.dump(info, f, indent=2)
    return 0
