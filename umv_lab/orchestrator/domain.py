"""The domain check (beyond the paper, which chose its edges by hand): does each edge hand over inside the next
policy's domain?

For every edge ``A -> B`` of a repertoire: (1) the end states of ``A``, the states in which the edge fired, over
``runs`` runs of the repertoire; (2) ``B``'s domain, measured empirically: ``samples`` start states drawn around
those end states (the same poses; speed, yaw rate, pitch, roll, height and the head, neck and steering joints
drawn uniformly from the end states' range, widened), ``B`` run from each for ``seconds`` with its own
terminations as the failure test; a state is inside the domain where most of its ``k`` nearest samples
(features scaled by their range) survived; (3) the fraction of ``A``'s end states inside. Edges below
``min_inside`` are reported. The measured domains are saved (``domains.npz``) and read by the ``in_domain``
predicate, with which a guard delays (or, with ``not``, refuses) a switch until the state lies inside.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from umv_lab.orchestrator.fsm import FAILED
from umv_lab.orchestrator.graph import Repertoire, Success
from umv_lab.orchestrator.guards import All
from umv_lab.orchestrator.runner import prepare, run_batch, step_until_done
from umv_lab.orchestrator.state import Frame

FEATURES = ("speed", "yaw_rate", "pitch", "roll", "height", "q_h", "q_n", "q_s")
WIDEN = {"speed": 0.5, "yaw_rate": 0.4, "pitch": 0.15, "roll": 0.15, "height": 0.05, "q_h": 0.3, "q_n": 0.3, "q_s": 0.2}
K_NEAREST = 5


def features(frame: Frame) -> np.ndarray:
    """``(N, F)`` domain features of every robot (:data:`FEATURES`)."""
    st = frame.state
    joint = [st.joint_pos[:, frame.joint(j)] for j in ("q_h", "q_n", "q_s")]
    return np.stack((frame.lin_vel_b[:, 0], st.ang_vel_w[:, 2], frame.pitch, frame.roll, frame.height, *joint), 1)


@dataclass
class Domain:
    """A policy's measured domain: sampled start features ``(K, F)``, whether each survived, feature scales."""

    samples: np.ndarray
    survived: np.ndarray
    scale: np.ndarray

    def score_features(self, x: np.ndarray) -> np.ndarray:
        """Fraction ``(N,)`` of the k nearest samples (scaled features) that survived."""
        if len(self.samples) == 0:
            return np.zeros(len(x))
        d = np.linalg.norm((x[:, None] - self.samples[None]) / self.scale, axis=2)
        k = min(K_NEAREST, len(self.samples))
        nearest = np.argsort(d, axis=1)[:, :k]
        return self.survived[nearest].mean(axis=1)

    def score(self, frame: Frame) -> np.ndarray:
        return self.score_features(features(frame))


def save_domains(domains: dict[str, Domain], path: str | Path) -> Path:
    """Write ``{node: Domain}`` as one ``.npz``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays = {}
    for node, d in domains.items():
        arrays[f"{node}.samples"], arrays[f"{node}.survived"], arrays[f"{node}.scale"] = d.samples, d.survived, d.scale
    np.savez_compressed(path, **arrays)
    return path


def load_domains(path: str | Path) -> dict[str, Domain]:
    """The domains written by :func:`save_domains`."""
    with np.load(Path(path), allow_pickle=False) as data:
        nodes = sorted({k.rsplit(".", 1)[0] for k in data.files})
        return {n: Domain(data[f"{n}.samples"], data[f"{n}.survived"], data[f"{n}.scale"]) for n in nodes}


class EndStates:
    """Collects, per edge index, the features and poses of the robots at the moment the edge fired."""

    def __init__(self) -> None:
        self.features: dict[int, list[np.ndarray]] = {}
        self.poses: dict[int, list[np.ndarray]] = {}

    def __call__(self, mask: np.ndarray, via: np.ndarray, frame: Frame) -> None:
        if not mask.any():
            return
        f = features(frame)
        pose = np.concatenate((frame.state.root_pos[:, :2], frame.yaw[:, None]), 1)
        for e in np.unique(via[mask]):
            if e < 0:
                continue
            rows = mask & (via == e)
            self.features.setdefault(int(e), []).append(f[rows])
            self.poses.setdefault(int(e), []).append(pose[rows])

    def of(self, edge: int) -> tuple[np.ndarray, np.ndarray]:
        if edge not in self.features:
            return np.zeros((0, len(FEATURES))), np.zeros((0, 3))
        return np.concatenate(self.features[edge]), np.concatenate(self.poses[edge])


def _box(ends: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    widen = np.array([WIDEN[f] for f in FEATURES])
    lo, hi = ends.min(0), ends.max(0)
    pad = np.maximum(0.5 * (hi - lo), widen)
    lo, hi = lo - pad, hi + pad
    lo[FEATURES.index("height")] = max(lo[FEATURES.index("height")], 0.0)  # never below the wheels-down pose
    return lo, hi


def probe(
    rep: Repertoire, node: str, starts: np.ndarray, poses: np.ndarray, seconds: float, seed: int, **kw: Any
) -> np.ndarray:
    """Run ``node``'s policy from each start state (features ``(K, F)`` at poses ``(K, 3)``) for ``seconds``; whether
    each survived ``(K,)`` (none of its terminations fired)."""
    alone = dataclasses.replace(
        rep,
        start=node,
        edges=(),
        safety=None,
        bail_out=None,
        seconds=seconds,
        success=Success(dwell=(node, 10.0 * seconds, All([]))),
    )
    p = prepare(alone, len(starts), seed=seed, **kw)
    sim = p.backend
    col = {f: FEATURES.index(f) for f in FEATURES}
    q = np.zeros((len(starts), len(sim.joint_names)))
    for j in ("q_h", "q_n", "q_s"):
        q[:, sim.joint_names.index(j)] = starts[:, col[j]]
    ang = np.zeros((len(starts), 3))
    ang[:, 2] = starts[:, col["yaw_rate"]]
    every = np.ones(len(starts), dtype=bool)
    c = starts.T
    sim.place(
        every, poses[:, :2], poses[:, 2], c[col["height"]], c[col["roll"]], c[col["pitch"]], c[col["speed"]], q, ang
    )
    step_until_done(p, progress=False)
    return p.fsm.status != FAILED


def check(
    rep: Repertoire,
    runs: int = 8,
    samples: int = 32,
    seconds: float = 2.0,
    min_inside: float = 0.9,
    seed: int = 0,
    **kw: Any,
) -> tuple[list[dict[str, Any]], dict[str, Domain]]:
    """The per-edge report (end states, domain success, fraction inside) and the measured domains by node."""
    rng = np.random.default_rng(seed)
    p = prepare(rep, runs, seed=seed, **kw)
    ends = EndStates()
    p.fsm.on_switch.append(ends)
    run_batch(p, rng, progress=False)
    report, domains = [], {}
    for i, e in enumerate(rep.edges):
        f, poses = ends.of(i)
        row: dict[str, Any] = {"edge": e.name, "end_states": len(f)}
        if len(f) == 0:
            row.update(status="never fired", inside=None, domain_success=None)
            report.append(row)
            continue
        lo, hi = _box(f)
        starts = rng.uniform(lo, hi, (samples, len(FEATURES)))
        pick = poses[rng.integers(0, len(poses), samples)]
        survived = probe(rep, e.target, starts, pick, seconds, int(rng.integers(1 << 30)), **kw)
        dom = Domain(starts, survived.astype(np.float64), np.maximum(hi - lo, 1e-6))
        old = domains.get(e.target)
        if old is not None:  # a node entered by several edges: one domain from all their samples
            dom = Domain(np.concatenate((old.samples, starts)), np.concatenate((old.survived, dom.survived)), old.scale)
        domains[e.target] = dom
        inside = float((dom.score_features(f) >= 0.5).mean())  # against every sample of the node so far
        row.update(
            inside=inside,
            domain_success=float(survived.mean()),
            status="ok" if inside >= min_inside else f"end states outside the domain of {e.target}",
            end_mean={k: float(v) for k, v in zip(FEATURES, f.mean(0))},
        )
        report.append(row)
    return report, domains


def report_lines(rep: Repertoire, report: list[dict[str, Any]]) -> list[str]:
    """Human-readable lines of :func:`check`'s report."""
    lines = [f"domain check of {rep.name} ({rep.status()}):"]
    if not report:
        lines.append("  no edges")
    for r in report:
        if r["inside"] is None:
            lines.append(f"  {r['edge']:<28} {r['status']} ({r['end_states']} end states)")
        else:
            lines.append(
                f"  {r['edge']:<28} {r['end_states']:4d} end states, {100 * r['inside']:5.1f}% inside; the next "
                f"policy survives {100 * r['domain_success']:5.1f}% of its samples: {r['status']}"
            )
    return lines


def write_report(report: list[dict[str, Any]], path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(report, indent=2))
    return path
