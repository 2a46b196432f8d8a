"""Runs of a repertoire: N runs side by side, one robot each, on either backend; per-run success, time and the
failing edge.

:func:`prepare` resolves the policy files (a missing one: :class:`Waiting`, naming every missing export; with
``allow_untrained`` a task's untrained policy stands in), loads them for the robot model, builds the backend and
the FSM; :func:`run_batch` places the robots at their start states and steps until every run has ended.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from umv_lab.errors import ConfigError
from umv_lab.orchestrator.backends import Backend, make_backend
from umv_lab.orchestrator.fsm import FAILED, SUCCEEDED, TIMED_OUT, Fsm, build_nodes
from umv_lab.orchestrator.graph import Repertoire
from umv_lab.orchestrator.grid import OccupancyGrid, ParkingPlan
from umv_lab.orchestrator.policies import NodePolicy, load_policy

STATUS = {SUCCEEDED: "success", FAILED: "failed", TIMED_OUT: "timed out"}


class Waiting(ConfigError):  # noqa: N818 (a state, not an error of the user's)
    """A repertoire cannot run: some of its policies are not exported yet (the message names them)."""


@dataclass
class RunResult:
    """One run: whether it succeeded, when it ended, where (node, the edge that entered it) and why."""

    index: int
    success: bool
    status: str
    time: float
    node: str
    edge: str
    reason: str
    counters: dict[str, int] = field(default_factory=dict)
    switches: int = 0

    def line(self) -> str:
        counts = "".join(f", {k} {v}" for k, v in self.counters.items())
        if self.success:
            return f"run {self.index}: success in {self.time:.2f} s ({self.switches} switches{counts})"
        return (
            f"run {self.index}: {self.status} at {self.time:.2f} s in node {self.node}, failing edge {self.edge}: "
            f"{self.reason}{counts}"
        )


def policy_files(rep: Repertoire, allow_untrained: bool = False) -> dict[str, Path]:
    """The ONNX file of every policy; missing ones raise :class:`Waiting`, unless ``allow_untrained`` and the policy
    names a task that exists (its untrained export stands in, ``umv_lab/orchestrator/untrained.py``)."""
    files, missing = {}, []
    for key, ref in rep.policies.items():
        if ref.exists:
            files[key] = ref.file
        elif allow_untrained and ref.task:
            from umv_lab.orchestrator.untrained import untrained_policy

            path = untrained_policy(ref.task)
            if path is None:
                missing.append(ref.label() + f" (no task '{ref.task}' to stand in)")
            else:
                files[key] = path
        else:
            missing.append(ref.label())
    if missing:
        row = f"row {rep.row} " if rep.row else ""
        raise Waiting(f"{row}{rep.name}: waiting for {', '.join(missing)}")
    return files


@dataclass
class Prepared:
    rep: Repertoire
    backend: Backend
    fsm: Fsm
    policies: dict[str, NodePolicy]
    plan: ParkingPlan | None
    grid: OccupancyGrid | None


def prepare(
    rep: Repertoire,
    num_envs: int,
    backend: str = "mujoco",
    seed: int = 0,
    allow_untrained: bool = False,
    device: str = "cpu",
    domains: dict[str, Any] | None = None,
) -> Prepared:
    """Everything for ``num_envs`` runs of ``rep`` (policies loaded and checked, the backend built)."""
    from umv_lab.deploy.contract import load_contract

    files = policy_files(rep, allow_untrained)
    contracts = [load_contract(f) for f in files.values()]
    for key, c in zip(files, contracts):
        if c.robot[0] != rep.robot[0]:
            raise ConfigError(
                f"policy '{key}' ({files[key]}) is for the {c.robot[0]} robot, the repertoire's is {rep.robot[0]}"
            )
    sim = make_backend(backend, num_envs, rep.robot, rep.world.box_array(), contracts, device)
    policies = {k: load_policy(k, f, sim.joint_names, sim.motor_joints) for k, f in files.items()}
    for p in policies.values():
        if p.skipped:
            print(
                f"[orchestrate] policy {p.key}: termination terms not evaluated here: {', '.join(p.skipped)}",
                file=sys.stderr,
            )
    nodes = build_nodes(rep, policies, num_envs)
    grid = plan = None
    if rep.world.parking is not None or rep.world.start.region is not None:
        grid = OccupancyGrid.from_boxes(rep.world.grid, rep.world.boxes)
    if rep.world.parking is not None:
        plan = ParkingPlan.build(rep.world.grid, rep.world.boxes, rep.world.parking["pose"])
    fsm = Fsm(rep, nodes, num_envs, sim.motor_joints, np.random.default_rng(seed), plan, domains, sim.policy_dt)
    return Prepared(rep, sim, fsm, policies, plan, grid)


def _draw(rng: np.random.Generator, rng_range: Sequence[float] | None, n: int) -> np.ndarray:
    return rng.uniform(rng_range[0], rng_range[1], n) if rng_range else np.zeros(n)


def place_starts(p: Prepared, rng: np.random.Generator) -> None:
    """Every robot at a start state of the world's ``start``: pose (+ offsets, or uniform over the free cells of
    a region), body state from the named policy's reset event (the kips start upside down), speed, joints."""
    rep, sim, n = p.rep, p.backend, p.backend.num_envs
    st = rep.world.start
    x, y, yaw = (np.full(n, v) for v in st.pose)
    if st.region is not None:
        grid = p.grid
        gx, gy = np.meshgrid(np.arange(grid.shape[0]), np.arange(grid.shape[1]), indexing="ij")
        cells = np.stack((gx.reshape(-1), gy.reshape(-1)), 1)
        pts = grid.point(cells)
        ok = grid.clearance.reshape(-1) > st.region["clearance"]
        ok &= (pts[:, 0] >= st.region["x"][0]) & (pts[:, 0] <= st.region["x"][1])
        ok &= (pts[:, 1] >= st.region["y"][0]) & (pts[:, 1] <= st.region["y"][1])
        if rep.world.parking is not None:  # not already parked
            ok &= ~rep.world.rect(rep.world.parking["region"]).contains(pts, 1.0)
        if not ok.any():
            raise ConfigError("world.start.region: no free cell with that clearance inside the region")
        pick = pts[ok][rng.integers(0, int(ok.sum()), n)]
        x, y = pick[:, 0] + rng.uniform(-0.5, 0.5, n) * grid.resolution, pick[:, 1]
        yaw = _draw(rng, st.region["yaw"], n)
    x, y, yaw = (
        x + _draw(rng, st.random.get("x"), n),
        y + _draw(rng, st.random.get("y"), n),
        yaw + _draw(rng, st.random.get("yaw"), n),
    )
    body: dict[str, Any] = {}
    if st.state is not None:
        for ev in p.policies[st.state].contract.get("reset_events") or []:
            if ev["func"] == "reset_robot_state":
                body = ev.get("params") or {}
    q = np.zeros((n, len(sim.joint_names)))
    for j, r in {**(body.get("joint_pos") or {}), **st.joint_pos}.items():
        q[:, sim.joint_names.index(j)] = _draw(rng, r, n)
    everyone = np.ones(n, dtype=bool)
    sim.place(
        everyone,
        np.stack((x, y), 1),
        yaw,
        _draw(rng, body.get("z"), n),
        _draw(rng, body.get("roll"), n),
        _draw(rng, body.get("pitch"), n),
        np.full(n, st.speed),
        q,
    )


def run_batch(p: Prepared, rng: np.random.Generator, hooks: Sequence[Any] = (), progress: bool = True) -> None:
    """Place the robots at their start states and step until every run has ended."""
    place_starts(p, rng)
    step_until_done(p, hooks, progress)


def step_until_done(p: Prepared, hooks: Sequence[Any] = (), progress: bool = True) -> None:
    """Enter the start node and step until every run has ended (success, failure or the time limit)."""
    sim, fsm = p.backend, p.fsm
    frame = sim.frame()
    fsm.start(frame)
    steps = math.ceil(p.rep.seconds / sim.policy_dt) + 1
    t0 = time.perf_counter()
    for k in range(steps):
        fsm.decide(frame)
        fsm.act(frame)
        sim.step(fsm.q_des, fsm.qd_des, fsm.kp, fsm.kd)
        frame = sim.frame()
        fsm.after_step(frame, sim.finite())
        for h in hooks:
            h.capture(fsm, frame, sim)
        if progress and k % 50 == 0:
            done = int((~fsm.running).sum())
            t = k * sim.policy_dt
            sys.stderr.write(
                f"\r[orchestrate] {p.rep.name}: t = {t:6.1f} s, {done}/{fsm.n} runs ended, "
                f"{time.perf_counter() - t0:.0f} s   "
            )
            sys.stderr.flush()
        if not fsm.running.any():
            break
    if progress:
        sys.stderr.write("\n")


def results(p: Prepared, first_index: int = 0) -> list[RunResult]:
    """The per-run results of a finished batch."""
    fsm = p.fsm
    out = []
    for i in range(fsm.n):  # reporting, after the runs
        status = int(fsm.status[i])
        ok = status == SUCCEEDED
        out.append(
            RunResult(
                index=first_index + i,
                success=ok,
                status=STATUS.get(status, "running"),
                time=float(fsm.end_time[i]) if np.isfinite(fsm.end_time[i]) else float(fsm.elapsed[i]),
                node="" if ok else fsm.names[int(fsm.fail_node[i])],
                edge="" if ok else fsm.edge_name(int(fsm.fail_edge[i])),
                reason="" if ok or fsm.fail_term[i] < 0 else fsm.reasons[int(fsm.fail_term[i])],
                counters={k: int(v[i]) for k, v in fsm.counters.items()},
                switches=int(fsm.switches[i]),
            )
        )
    return out


def summary(rep: Repertoire, res: list[RunResult]) -> dict[str, Any]:
    """Success rate, times and the failing edges of a list of runs."""
    ok = [r for r in res if r.success]
    fails: dict[str, int] = {}
    for r in res:
        if not r.success:
            key = f"{r.edge} ({r.reason})"
            fails[key] = fails.get(key, 0) + 1
    return {
        "repertoire": rep.name,
        "row": rep.row,
        "runs": len(res),
        "successes": len(ok),
        "success_rate": len(ok) / max(len(res), 1),
        "mean_time_s": float(np.mean([r.time for r in ok])) if ok else None,
        "failing_edges": dict(sorted(fails.items(), key=lambda kv: -kv[1])),
        "hardware": rep.hardware,
    }


def run_repertoire(
    rep: Repertoire,
    runs: int,
    backend: str = "mujoco",
    seed: int = 0,
    batch: int = 32,
    allow_untrained: bool = False,
    device: str = "cpu",
    hooks_for: Any = None,
    domains: dict[str, Any] | None = None,
    progress: bool = True,
) -> list[RunResult]:
    """``runs`` runs of ``rep`` in batches of at most ``batch`` robots; ``hooks_for(prepared, first_run)`` gives the
    hooks of a batch (the recorder of the first batch, the demand profile of all)."""
    rng = np.random.default_rng(seed)
    out: list[RunResult] = []
    first = 0
    while first < runs:
        n = min(batch, runs - first)
        p = prepare(rep, n, backend, int(rng.integers(1 << 30)), allow_untrained, device, domains)
        hooks = hooks_for(p, first) if hooks_for is not None else ()
        run_batch(p, rng, hooks, progress)
        out += results(p, first)
        first += n
    return out
