"""Training with umv_lab's runner (rsl-rl's OnPolicyRunner, subclassed): run directories, checkpoints, resume."""

from __future__ import annotations

import contextlib
import copy
import os
import signal
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import torch
import yaml

from umv_lab.config.loader import read_run_config
from umv_lab.envs.factory import make_env
from umv_lab.errors import ConfigError
from umv_lab.rl.checkpoints import checkpoints, load_latest_readable
from umv_lab.rl.distributed import DistInfo, barrier, broadcast_object, device_for_rank, init_process_group
from umv_lab.rl.widen import widen_checkpoint
from umv_lab.utils.seeding import seed_everything

if TYPE_CHECKING:
    from umv_lab.rl.logger import IterationHook
    from umv_lab.rl.runner import UmvRunner


class StopTraining(Exception):  # noqa: N818 (a request, not an error)
    """Raised by an ``on_iteration`` hook to end a run early: :func:`train` saves the iteration's checkpoint
    and returns normally."""


class StopRequest:
    """The signal (its name) that asked a run to stop, or ``None``; :meth:`check` raises ``KeyboardInterrupt``
    for it. :meth:`after` wraps an ``on_iteration`` hook so that the check runs after each logged iteration."""

    def __init__(self) -> None:
        self.signal: str | None = None

    def check(self) -> None:
        if self.signal is not None:
            raise KeyboardInterrupt(self.signal)

    def after(self, hook: IterationHook | None) -> IterationHook:
        def on_iteration(it: int, scalars: dict[str, float], logger: Any) -> None:
            if hook is not None:
                hook(it, scalars, logger)
            self.check()

        return on_iteration


@contextlib.contextmanager
def stops_as_keyboard_interrupt(deferred: bool = False) -> Iterator[StopRequest]:
    """SIGINT and SIGTERM raise KeyboardInterrupt inside the block, so the interrupt checkpoint is written
    however a run is stopped: Ctrl-C, ``timeout``, ``kill``, or a job scheduler. A process started in the
    background by a non-interactive shell inherits SIGINT *ignored*, which would otherwise lose the
    iterations since the last periodic checkpoint. ``deferred``: the first signal only sets the yielded
    :class:`StopRequest` (raised where it is checked: between iterations, outside any CUDA-graph capture or
    replay); a second one raises at once. Outside the main thread nothing changes."""
    request = StopRequest()
    if threading.current_thread() is not threading.main_thread():
        yield request
        return

    def interrupt(signum: int, frame: object) -> None:
        name = signal.Signals(signum).name
        if deferred and request.signal is None:
            request.signal = name
            print(f"\n[umv_lab] {name}: stopping after this iteration (again to stop at once)", flush=True)
            return
        raise KeyboardInterrupt(name)

    saved = {sig: signal.signal(sig, interrupt) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield request
    finally:
        for sig, handler in saved.items():
            signal.signal(sig, handler)


def stop_after(
    seconds: float | None, hook: IterationHook | None, what: str = "run.stop_after_s"
) -> IterationHook | None:
    """``hook`` followed by a wall-clock limit: the first iteration that ends ``seconds`` after this call raises
    :class:`StopTraining` (a checkpoint, a normal return). For chunked runs under a hard time limit, where a
    stop by signal depends on the signal being delivered and handled in time; ``what`` names the limit in messages."""
    if seconds is None:
        return hook
    try:
        limit = float(seconds)
    except (TypeError, ValueError):
        limit = 0.0
    if not limit > 0:
        raise ConfigError(f"{what} must be a positive number of seconds, got {seconds!r}")
    deadline = time.monotonic() + limit

    def on_iteration(it: int, scalars: dict[str, float], logger: Any) -> None:
        if hook is not None:
            hook(it, scalars, logger)
        if time.monotonic() >= deadline:
            raise StopTraining(f"{what}={limit:g} s reached")

    return on_iteration


def runner_cfg(cfg: dict[str, Any]) -> dict[str, Any]:
    """The rsl-rl runner configuration (a copy: rsl-rl mutates it)."""
    agent = copy.deepcopy(cfg["agent"])
    agent.setdefault("logger", "tensorboard")
    agent["run_name"] = cfg["run"].get("run_name")
    agent["check_for_nan"] = False  # RslRlVecEnv checks on the device, once per iteration (see its docstring)
    return agent


def new_run_dir(cfg: dict[str, Any]) -> Path:
    """``<logdir>/<task>/<YYYY-mm-dd_HH-MM-SS>[_<run_name>]``, created."""
    stamp = time.strftime("%Y-%m-%d_%H-%M-%S")
    name = f"{stamp}_{cfg['run']['run_name']}" if cfg["run"].get("run_name") else stamp
    path = Path(cfg["run"]["logdir"]) / cfg["task"] / name
    path.mkdir(parents=True, exist_ok=False)
    return path


def saved_observations(run_dir: Path) -> dict[str, Any] | None:
    """A run directory's observation groups and ``agent.obs_groups`` as saved (None without a config.yaml)."""
    path = run_dir / "config.yaml"
    if not path.is_file():
        return None
    saved = read_run_config(path)
    return {
        "observations": (saved.get("env") or {}).get("observations") or {},
        "obs_groups": (saved.get("agent") or {}).get("obs_groups") or {},
    }


def observation_layout(env: Any) -> dict[str, list[tuple[str, int]]]:
    """Each observation group's terms (name, width) in order."""
    manager = env.observation_manager
    return {g: [(t["name"], int(t["dim"])) for t in manager.layout(g)] for g in manager.groups}


def make_runner(env: Any, cfg: dict[str, Any], log_dir: Path | None) -> UmvRunner:
    """A :class:`~umv_lab.rl.runner.UmvRunner` on the env's device (data-parallel under torchrun)."""
    from umv_lab.rl.runner import UmvRunner
    from umv_lab.rl.vecenv import RslRlVecEnv

    log = str(log_dir) if log_dir else None
    vec = RslRlVecEnv(env, cfg)
    return UmvRunner(
        vec,
        runner_cfg(cfg),
        log_dir=log,
        device=str(env.device),
        task_state=env.task_state,
        observation_layout=observation_layout(env),
    )


def train(cfg: dict[str, Any], on_iteration: IterationHook | None = None) -> Path:
    """Train (or resume) the task of ``cfg``; returns the run directory.

    A new run writes ``config.yaml`` (the resolved configuration), TensorBoard events and
    ``model_<it>.pt`` every ``agent.save_interval`` iterations and at the end. ``resume`` continues
    the same directory from its latest checkpoint up to ``agent.max_iterations`` in total; Ctrl-C
    saves a checkpoint of the iteration in progress before exiting.

    Under torchrun (``WORLD_SIZE`` > 1) every rank simulates ``env.num_envs`` environments (the number
    is per rank) on its own device (``cuda`` -> ``cuda:<local_rank>``) with seed ``agent.seed + rank``;
    only rank 0 creates the run directory, writes ``config.yaml``, logs and saves checkpoints; all
    ranks resume from the checkpoint rank 0 picks (docs/multi_gpu.md).

    ``on_iteration`` (a single process only) is called after each logged iteration (``umv_lab.rl.logger``); raising
    :class:`StopTraining` in it ends the run there, with a checkpoint.
    """
    os.environ.setdefault("GIT_PYTHON_REFRESH", "quiet")
    info = DistInfo.from_env()
    device = device_for_rank(str(cfg["sim"]["device"]), info)
    created = init_process_group(device, info)
    try:
        return _train(cfg, info, device, on_iteration)
    finally:
        if created:
            torch.distributed.destroy_process_group()


def _train(cfg: dict[str, Any], info: DistInfo, device: str, on_iteration: IterationHook | None) -> Path:
    resume_dir = cfg["run"].pop("resume_dir", None)
    seconds = cfg["run"].pop("stop_after_s", None)  # this command's limit, not the run's: not saved
    if seconds is not None and info.is_distributed:
        raise ConfigError("run.stop_after_s works in one process; under torchrun stop the run with a signal")
    on_iteration = stop_after(seconds, on_iteration)
    found = broadcast_object(checkpoints(Path(resume_dir)) if resume_dir else [])  # the checkpoints rank 0 sees
    saved_run = saved_observations(Path(resume_dir)) if found else None  # read before config.yaml is rewritten
    seed = int(cfg["agent"].get("seed", 0))
    seed_everything(seed + len(found) + info.rank)
    saved_cfg = yaml.safe_dump(cfg, sort_keys=False)  # as requested (device "cuda", not this rank's cuda:N)
    if info.is_distributed:
        cfg["sim"]["device"] = device
        print(f"[umv_lab] rank {info.rank}/{info.world_size}: {cfg['env']['num_envs']} envs on {device}", flush=True)
    env = make_env(cfg, log=info.is_main)  # validates every term: a bad config fails before a run dir exists
    run_dir = Path(resume_dir) if resume_dir else (new_run_dir(cfg) if info.is_main else None)
    run_dir = Path(broadcast_object(str(run_dir) if run_dir else None))  # rank 0's directory on every rank
    if info.is_main:
        (run_dir / "config.yaml").write_text(saved_cfg)
        print(f"[umv_lab] run directory: {run_dir}", flush=True)
    runner = make_runner(env, cfg, run_dir if info.is_main else None)
    start = 0
    if found:
        latest, loaded = load_latest_readable(found, map_location=str(env.device))
        for note in widen_checkpoint(loaded, runner.alg, saved_run, runner.observation_layout):
            if info.is_main:
                print(f"[umv_lab] resume: {note}", flush=True)
        restored = runner.resume(loaded)
        start = runner.current_learning_iteration + 1
        runner.current_learning_iteration = start
        env.common_step_counter = start * env.num_steps_per_env
        if info.is_main:
            kept = f" with its task state ({', '.join(restored)})" if restored else ""
            print(f"[umv_lab] resumed from {latest.name}{kept}: iteration {start}", flush=True)
    remaining = int(cfg["agent"]["max_iterations"]) - start
    if remaining <= 0:
        if info.is_main:
            print(f"[umv_lab] nothing to do: {start} of {cfg['agent']['max_iterations']} iterations done", flush=True)
        return run_dir
    try:
        # one process: the stop waits for the iteration's end (checked after the iteration hook); under torchrun
        # every rank must leave the same iteration, and only rank 0 logs, so each raises at once
        with stops_as_keyboard_interrupt(deferred=not info.is_distributed) as request:
            runner.logger.on_iteration = request.after(on_iteration)
            runner.learn(remaining, init_at_random_ep_len=start == 0)
    except StopTraining as stop:
        it = runner.current_learning_iteration
        runner.save(str(run_dir / f"model_{it}.pt"))
        runner.logger.stop_logging_writer()
        print(f"[umv_lab] stopped at iteration {it}: {stop}; saved model_{it}.pt", flush=True)
        return run_dir
    except KeyboardInterrupt:
        it = runner.current_learning_iteration
        if info.is_main:
            runner.save(str(run_dir / f"model_{it}.pt"))
            print(f"\n[umv_lab] interrupted: saved model_{it}.pt; resume with: umv train resume={run_dir}", flush=True)
        raise SystemExit(130) from None
    barrier()  # rank 0 has written its last checkpoint when any rank returns
    return run_dir
