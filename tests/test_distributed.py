"""Data-parallel training under torchrun: 2 CPU ranks with gloo train, save once, resume, stay identical.

One launch (``tests/helpers/dist_train.py``) trains the drive task for 2 iterations with 8 envs per
rank and then resumes that run to 3 iterations in the same two processes; each rank dumps its
actor/critic state when learning starts and ends. Importing and building the simulation dominate
(about 20 s of CPU per rank).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch

from umv_lab.rl.checkpoints import checkpoints
from umv_lab.rl.distributed import DistInfo, backend_for, device_for_rank

ROOT = Path(__file__).resolve().parents[1]
HELPER = ROOT / "tests" / "helpers" / "dist_train.py"
RANKS = 2
ENVS, STEPS, ITERATIONS, RESUME_TO = 8, 8, 2, 3
TORCHRUN_VARS = ("WORLD_SIZE", "RANK", "LOCAL_RANK", "MASTER_ADDR", "MASTER_PORT", "TORCHELASTIC_RUN_ID")


@pytest.fixture(scope="module")
def job(tmp_path_factory) -> dict:
    """Run the 2-rank job once; the per-rank records of both phases and the log directory."""
    root = tmp_path_factory.mktemp("dist")
    out, logdir = root / "out", root / "logs"
    out.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in TORCHRUN_VARS}
    env.update(OMP_NUM_THREADS="1", GIT_PYTHON_REFRESH="quiet", PYTHONPATH=str(ROOT))
    cmd = [sys.executable, "-m", "torch.distributed.run", "--standalone", f"--nproc-per-node={RANKS}", str(HELPER)]
    cmd += [str(out), str(logdir), str(ITERATIONS), str(RESUME_TO)]
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, f"torchrun failed ({proc.returncode}):\n{(proc.stdout + proc.stderr)[-6000:]}"
    records = {
        phase: [torch.load(out / f"{phase}_rank{r}.pt", weights_only=False) for r in range(RANKS)]
        for phase in ("train", "resume")
    }
    return {"logdir": logdir, "out": out, **records}


def _same(a: dict[str, torch.Tensor], b: dict[str, torch.Tensor]) -> bool:
    return a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


def _tensorboard_steps(run_dir: Path, tag: str) -> list[int]:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    acc = EventAccumulator(str(run_dir))
    acc.Reload()
    return [e.step for e in acc.Scalars(tag)]


def test_rank_helpers(monkeypatch):
    for k in TORCHRUN_VARS:
        monkeypatch.delenv(k, raising=False)
    assert DistInfo.from_env() == DistInfo(1, 0, 0) and DistInfo().is_main and not DistInfo().is_distributed
    assert device_for_rank("cuda:1") == "cuda:1" and device_for_rank("cpu") == "cpu"
    monkeypatch.setenv("WORLD_SIZE", "4")
    monkeypatch.setenv("RANK", "3")
    monkeypatch.setenv("LOCAL_RANK", "1")
    info = DistInfo.from_env()
    assert info == DistInfo(4, 3, 1) and info.is_distributed and not info.is_main
    assert device_for_rank("cuda") == "cuda:1" and device_for_rank("cuda:0") == "cuda:1"
    assert device_for_rank("cpu") == "cpu"
    assert backend_for("cuda:1") == "nccl" and backend_for("cpu") == "gloo"
    monkeypatch.setenv("RANK", "4")
    with pytest.raises(ValueError, match="RANK=4"):
        DistInfo.from_env()


def test_ranks_hold_identical_parameters_after_updates(job):
    r0, r1 = job["train"]
    assert r0["distributed"] and r0["world_size"] == RANKS
    assert not _same(r0["before"], r1["before"]), "each rank initialises with its own seed (seed + rank)"
    assert _same(r0["after"], r1["after"]), "the broadcast and the gradient all-reduce keep the ranks in step"
    changed = [k for k in r0["after"] if not torch.equal(r0["after"][k], r0["before"][k])]
    assert any(k.startswith("actor.mlp.") for k in changed) and any(k.startswith("critic.mlp.") for k in changed)
    samples = RANKS * ENVS * STEPS * ITERATIONS  # the normalisers see the samples of every rank
    assert int(r0["after"]["actor.obs_normalizer.count"]) == samples


def test_only_rank_zero_writes_one_run_directory(job):
    logdir = job["logdir"]
    run_dir = Path(job["train"][0]["run_dir"])
    assert [p.name for p in logdir.iterdir()] == ["drive"]
    assert list((logdir / "drive").iterdir()) == [run_dir]
    assert all(Path(r["run_dir"]) == run_dir for phase in ("train", "resume") for r in job[phase])
    assert [p.name for p in checkpoints(run_dir)] == [f"model_{i}.pt" for i in range(RESUME_TO)]
    assert (run_dir / "config.yaml").is_file()
    saved = torch.load(run_dir / f"model_{ITERATIONS - 1}.pt", weights_only=False)
    assert all(torch.equal(v, job["train"][0]["after"][f"actor.{k}"]) for k, v in saved["actor_state_dict"].items())


def test_resume_continues_at_the_next_iteration_on_every_rank(job):
    run_dir = Path(job["train"][0]["run_dir"])
    saved = torch.load(run_dir / f"model_{ITERATIONS - 1}.pt", weights_only=False)
    for r in job["resume"]:
        assert r["start"] == ITERATIONS and r["end"] == RESUME_TO - 1
        assert all(torch.equal(v, r["before"][f"actor.{k}"]) for k, v in saved["actor_state_dict"].items())
    r0, r1 = job["resume"]
    assert _same(r0["after"], r1["after"]) and not _same(r0["after"], r0["before"])
    assert sorted(set(_tensorboard_steps(run_dir, "Loss/value"))) == list(range(RESUME_TO))
    assert len(_tensorboard_steps(run_dir, "Loss/value")) == RESUME_TO, "one writer: rank 0's"
