"""The orchestrator's finite-state machine, one state per robot, stepped for all robots at once.

Per policy step (:meth:`Fsm.decide`, then the physics, then :meth:`Fsm.after_step`):

1. scripted button presses become pending triggers; the active waypoint of every list advances within its
   tolerance for the robots whose node follows it;
2. transitions, first match wins: the safety override (to its node from any node), the bail-out (to the
   stabilising node, remembering the interrupted one), the resume from a bail-out, then the edges in file order;
   an edge consumes the triggers its guard read, may restart waypoint lists and count;
3. robots that switched enter their new node: clock reset, the new policy's ``last_action`` re-seeded from the
   setpoints now applied (``reseed: setpoints``; or zeros), its PD gains, its command sources' entry (the path
   planned, the guideline anchored);
4. every node with robots builds its policy's observation from that policy's metadata and acts: raw action ->
   setpoint with the policy's scales and offsets.

After the physics: clocks, the active policy's terminations (a failure, named with the edge that entered the
node), success (counters, dwell, reach) and the run's time limit. Nothing loops over robots: masks and
``np.where`` over ``(N, ...)`` arrays; the loops run over nodes and edges.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from umv_lab.errors import ConfigError
from umv_lab.orchestrator.commands import Source, Trigger, parse_source
from umv_lab.orchestrator.graph import Repertoire, trigger_times
from umv_lab.orchestrator.guards import Guard
from umv_lab.orchestrator.observations import ObsInputs
from umv_lab.orchestrator.policies import NodePolicy
from umv_lab.orchestrator.predicates import Context
from umv_lab.orchestrator.state import Frame

START, SAFETY, BAIL_OUT, RESUME = -1, -2, -3, -4  # entered_by codes other than an edge index
RUNNING, SUCCEEDED, FAILED, TIMED_OUT = 0, 1, 2, 3


@dataclass
class Node:
    """A node at run time: its policy and a command source per command of that policy."""

    name: str
    policy: NodePolicy
    sources: dict[str, Source]

    def anchors(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        return {k: (s.anchor_pos, s.anchor_yaw) for k, s in self.sources.items() if isinstance(s, Trigger)}


def build_nodes(rep: Repertoire, policies: dict[str, NodePolicy], num_envs: int) -> list[Node]:
    """Each node's policy and command sources, checked against the policy's metadata commands."""
    out = []
    for spec in rep.nodes.values():
        policy = policies[spec.policy]
        commands = {c["name"]: c for c in policy.contract["commands"]}
        unknown = [k for k in spec.commands if k not in commands]
        missing = [k for k in commands if k not in spec.commands]
        if unknown or missing:
            what = f"unknown {', '.join(unknown)}" if unknown else f"no source for {', '.join(missing)}"
            raise ConfigError(
                f"nodes.{spec.name}.commands: {what}; policy '{spec.policy}' takes {', '.join(commands) or 'none'}"
            )
        sources = {
            k: parse_source(f"nodes.{spec.name}.commands.{k}", v, commands[k], num_envs, rep.world)
            for k, v in spec.commands.items()
        }
        if any(s.needs_plan for s in sources.values()) and rep.world.parking is None:
            raise ConfigError(f"nodes.{spec.name}: a path source needs world.parking (region, pose)")
        out.append(Node(spec.name, policy, sources))
    return out


class Fsm:
    """The state machine of ``num_envs`` robots (one run each) over the repertoire's nodes."""

    def __init__(
        self,
        rep: Repertoire,
        nodes: list[Node],
        num_envs: int,
        motor_joints: tuple[str, ...],
        rng: np.random.Generator,
        plan: Any = None,
        domains: dict[str, Any] | None = None,
        dt: float = 0.02,
    ) -> None:
        n, m = num_envs, len(motor_joints)
        self.rep, self.nodes, self.n, self.dt, self.plan = rep, nodes, n, dt, plan
        self.names = [nd.name for nd in nodes]
        self.domains = domains or {}
        self.node = np.full(n, self.names.index(rep.start))
        self.entered_by = np.full(n, START)
        self.time_in_node = np.zeros(n)
        self.elapsed = np.zeros(n)
        self.return_node = np.full(n, -1)
        self.pending = {t: np.zeros(n, dtype=bool) for t in rep.triggers}
        self.presses = {t: self._presses(spec, rng) for t, spec in rep.triggers.items()}
        self.next_press = {t: np.zeros(n, dtype=int) for t in rep.triggers}
        self.pressed_by_state = {t: np.zeros(n, dtype=bool) for t, spec in rep.triggers.items() if spec.when}
        self.travelled = np.zeros(n)  # m driven since entering the node (horizontal)
        self.waypoint_index = {w: np.zeros(n, dtype=int) for w in rep.world.waypoints}
        self.counters = {e.count: np.zeros(n, dtype=int) for e in rep.edges if e.count}
        self.max_action = max(nd.policy.action_dim for nd in nodes)
        self.last_action = np.zeros((n, self.max_action))
        self.q_des, self.qd_des = np.zeros((n, m)), np.zeros((n, m))
        self.kp, self.kd = np.zeros((n, m)), np.zeros((n, m))
        self.status = np.full(n, RUNNING)
        self.end_time = np.full(n, np.nan)
        self.fail_node = np.full(n, -1)
        self.fail_edge = np.full(n, START)
        self.fail_term = np.full(n, -1)
        self.reasons: list[str] = []  # fail_term indexes this list
        self.dwell = np.zeros(n)
        self.reached = np.zeros(n, dtype=bool)
        self.dwelled = np.zeros(n, dtype=bool)
        self.commands: dict[str, np.ndarray] = {}  # the latest command values of each robot's node, by name
        self.switches = np.zeros(n, dtype=int)
        self.just_switched = np.zeros(n, dtype=bool)
        self.on_switch: list[Any] = []  # callables (mask, via, frame) called before the robots enter their nodes

    def _presses(self, spec: Any, rng: np.random.Generator) -> np.ndarray:
        times = np.asarray(trigger_times(spec, self.rep.seconds), dtype=np.float64)
        jitter = rng.uniform(-spec.jitter, spec.jitter, (self.n, len(times))) if spec.jitter else 0.0
        presses = np.sort(np.broadcast_to(times, (self.n, len(times))) + jitter, axis=1)
        return np.concatenate((presses, np.full((self.n, 1), np.inf)), axis=1)  # (N, P + 1): inf ends the row

    @property
    def running(self) -> np.ndarray:
        return self.status == RUNNING

    def context(self, frame: Frame) -> Context:
        return Context(
            frame,
            self.rep.world,
            self.time_in_node,
            self.elapsed,
            self.pending,
            self.waypoint_index,
            self.domains,
            self.travelled,
            self.commands,
        )

    def in_nodes(self, names: tuple[str, ...]) -> np.ndarray:
        """``(N,)``: the robot's node is one of ``names``."""
        return np.isin(self.node, [self.names.index(s) for s in names])

    # ----------------------------------------------------------------------------------------- start
    def start(self, frame: Frame) -> None:
        """Every robot enters the start node (its policy's gains, a zero ``last_action``)."""
        everyone = np.ones(self.n, dtype=bool)
        self._enter(everyone, self.node.copy(), frame, reseed=False)
        self.switches[:] = 0

    # ---------------------------------------------------------------------------------------- decide
    def _press_buttons(self, ctx: Context) -> None:
        rows = np.arange(self.n)
        for t, times in self.presses.items():
            due = times[rows, self.next_press[t]] <= self.elapsed + 1e-9
            self.pending[t] |= due & self.running
            self.next_press[t] += due
        for t, done in self.pressed_by_state.items():
            press = self.running & ~done & self.rep.triggers[t].when(ctx)
            self.pending[t] |= press
            self.pressed_by_state[t] = done | press

    def _advance_waypoints(self, ctx: Context) -> None:
        xy = ctx.frame.state.root_pos[:, :2]
        for k, node in enumerate(self.nodes):
            here = self.node == k
            for src in node.sources.values():
                if src.waypoint_list is None:
                    continue
                name, tol, loop = src.waypoint_list
                points, idx = self.rep.world.waypoints[name], self.waypoint_index[name]
                reached = np.linalg.norm(xy - points[np.clip(idx, 0, len(points) - 1)], axis=1) < tol
                last = idx >= len(points) - 1
                nxt = np.where(last, 0 if loop else idx, idx + 1)
                self.waypoint_index[name] = np.where(here & reached, nxt, idx)

    def _fire(self, ctx: Context, guard: Guard | None, trigger: str | None) -> np.ndarray:
        out = np.zeros(self.n, dtype=bool)
        if trigger is not None:
            out |= self.pending[trigger]
        if guard is not None:
            out |= guard(ctx)
        return out

    def _consume(self, mask: np.ndarray, triggers: set[str]) -> None:
        for t in triggers:
            self.pending[t] &= ~mask

    def decide(self, frame: Frame) -> None:
        """Triggers, waypoints, transitions and entries of this step (before the policies act)."""
        ctx = self.context(frame)
        self._press_buttons(ctx)
        self._advance_waypoints(ctx)
        free = self.running.copy()
        target, via = self.node.copy(), self.entered_by.copy()
        for o, code in ((self.rep.safety, SAFETY), (self.rep.bail_out, BAIL_OUT)):
            if o is None:
                continue
            fire = free & self.in_nodes(o.sources) & self._fire(ctx, o.guard, o.trigger)
            if code == BAIL_OUT:
                self.return_node = np.where(fire, self.node, self.return_node)
            target, via = np.where(fire, self.names.index(o.target), target), np.where(fire, code, via)
            self._consume(fire, {o.trigger} if o.trigger else set())
            free &= ~fire
        b = self.rep.bail_out
        if b is not None and b.resume is not None:
            back = free & (self.node == self.names.index(b.target)) & (self.return_node >= 0) & b.resume(ctx)
            target, via = np.where(back, self.return_node, target), np.where(back, RESUME, via)
            self.return_node = np.where(back, -1, self.return_node)
            free &= ~back
        for i, e in enumerate(self.rep.edges):
            fire = free & self.in_nodes(e.sources) & e.guard(ctx)
            if not fire.any():
                continue
            target, via = np.where(fire, self.names.index(e.target), target), np.where(fire, i, via)
            self._consume(fire, e.guard.triggers())
            for w in e.restart:
                self.waypoint_index[w] = np.where(fire, 0, self.waypoint_index[w])
            if e.count:
                self.counters[e.count] += fire
            free &= ~fire
        switched = self.running & ~free  # took a transition this step (a self-edge re-enters its node)
        self.entered_by = np.where(switched, via, self.entered_by)
        self.just_switched = switched
        for callback in self.on_switch:
            callback(switched, via, frame)
        if switched.any():
            self._enter(switched, target, frame, reseed=self.rep.reseed == "setpoints")

    def _enter(self, mask: np.ndarray, target: np.ndarray, frame: Frame, reseed: bool) -> None:
        self.node = np.where(mask, target, self.node)
        self.time_in_node = np.where(mask, 0.0, self.time_in_node)
        self.travelled = np.where(mask, 0.0, self.travelled)
        self.switches += mask
        ctx = self.context(frame)
        for k, node in enumerate(self.nodes):
            entering = mask & (self.node == k)
            if not entering.any():
                continue
            p = node.policy
            seed = p.reseed(self.q_des, self.qd_des) if reseed else np.zeros((self.n, p.action_dim))
            self.last_action[:, : p.action_dim] = np.where(entering[:, None], seed, self.last_action[:, : p.action_dim])
            self.last_action[:, p.action_dim :] = np.where(entering[:, None], 0.0, self.last_action[:, p.action_dim :])
            self.kp = np.where(entering[:, None], p.kp, self.kp)
            self.kd = np.where(entering[:, None], p.kd, self.kd)
            for src in node.sources.values():
                src.on_entry(entering, ctx, self.plan)

    # ------------------------------------------------------------------------------------------- act
    def act(self, frame: Frame) -> None:
        """Each node with robots runs its policy on them; the setpoints ``q_des``/``qd_des`` (motor order) follow."""
        ctx = self.context(frame)
        for k, node in enumerate(self.nodes):
            rows = self.node == k
            if not rows.any():
                continue
            p = node.policy
            commands = {name: src.value(ctx) for name, src in node.sources.items()}
            for name, value in commands.items():
                store = self.commands.setdefault(name, np.zeros((self.n, value.shape[1])))
                store[rows] = value[rows]
            x = ObsInputs(frame, self.last_action[:, : p.action_dim], commands, node.anchors())
            action = p.act(x, rows)
            self.last_action[rows, : p.action_dim] = action
            setpoint = action * p.scales + p.offsets
            cols = p.motor_columns
            qd = self.qd_des[rows]
            q = self.q_des[rows]
            q[:, cols] = np.where(p.is_velocity, 0.0, setpoint)
            qd[:, cols] = np.where(p.is_velocity, setpoint, 0.0)
            self.q_des[rows], self.qd_des[rows] = q, qd

    # ------------------------------------------------------------------------------------ after step
    def _reason(self, text: str) -> int:
        if text not in self.reasons:
            self.reasons.append(text)
        return self.reasons.index(text)

    def _end(self, mask: np.ndarray, status: int, reason: np.ndarray | None = None) -> None:
        self.status = np.where(mask, status, self.status)
        self.end_time = np.where(mask, self.elapsed, self.end_time)
        if status != SUCCEEDED:
            self.fail_node = np.where(mask, self.node, self.fail_node)
            self.fail_edge = np.where(mask, self.entered_by, self.fail_edge)
            if reason is not None:
                self.fail_term = np.where(mask, reason, self.fail_term)

    def after_step(self, frame: Frame, finite: np.ndarray) -> None:
        """Clocks, failures (the running policy's terminations, a non-finite state), success, the time limit."""
        live = self.running
        self.time_in_node += self.dt * live
        self.elapsed += self.dt * live
        self.travelled += self.dt * live * np.linalg.norm(frame.state.lin_vel_w[:, :2], axis=1)
        tau_cmd = frame.telemetry.get("tau_cmd", np.zeros_like(self.q_des))
        reason = np.full(self.n, -1)
        for k, node in enumerate(self.nodes):
            here = live & (self.node == k)
            if not here.any() or not node.policy.terminations:
                continue
            fired = node.policy.terminated(frame, tau_cmd) & here[:, None]
            codes = np.array([self._reason(f"termination {t[0]}") for t in node.policy.terminations])
            first = np.where(fired.any(1), codes[np.argmax(fired, axis=1)], -1)
            reason = np.where(reason < 0, first, reason)
        if self.rep.fail_when is not None:
            fell = live & (reason < 0) & self.rep.fail_when(self.context(frame))
            reason = np.where(fell, self._reason("fell (fail_when)"), reason)
        reason = np.where(~finite & live, self._reason("non-finite state"), reason)
        self._end(live & (reason >= 0), FAILED, reason)
        live = self.running
        s = self.rep.success
        if s.reach is not None:
            self.reached |= live & (self.node == self.names.index(s.reach))
        if s.dwell is not None:
            node, seconds, guard = s.dwell
            holding = live & (self.node == self.names.index(node)) & guard(self.context(frame))
            self.dwell = np.where(holding, self.dwell + self.dt, 0.0)
            self.dwelled |= self.dwell >= seconds - 1e-9
        ok = live.copy()
        if s.reach is not None:
            ok &= self.reached
        if s.dwell is not None:
            ok &= self.dwelled
        for name, least in s.counters.items():
            ok &= self.counters[name] >= least
        self._end(ok, SUCCEEDED)
        self._end(
            self.running & (self.elapsed >= self.rep.seconds - 1e-9),
            TIMED_OUT,
            np.full(self.n, self._reason("time limit")),
        )

    # ---------------------------------------------------------------------------------------- report
    def edge_name(self, code: int) -> str:
        return {START: "start", SAFETY: "safety", BAIL_OUT: "bail_out", RESUME: "resume"}.get(
            int(code), self.rep.edges[int(code)].name if code >= 0 else "?"
        )
