"""Checkpoints are read without running code from them; unreadable ones are reported, and a resume skips them."""

from __future__ import annotations

import pathlib
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import torch

from umv_lab.errors import ConfigError
from umv_lab.rl.checkpoints import UnreadableCheckpointError, load_checkpoint, load_latest_readable
from umv_lab.rl.runner import task_state_of

SHIPPED = Path(__file__).resolve().parents[1] / "checkpoints" / "drive_gpu"


class _TouchesAFile:
    """Unpickling this calls ``Path.touch(marker)``: stands in for any code a crafted pickle could run."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (pathlib.Path.touch, (self.marker,))


def _crafted(tmp_path: Path) -> tuple[Path, Path]:
    marker = tmp_path / "code_ran"
    path = tmp_path / "model_5.pt"
    torch.save({"actor_state_dict": {}, "iter": 5, "infos": {"payload": _TouchesAFile(marker)}}, path)
    return path, marker


def test_a_checkpoint_that_would_run_code_is_refused(tmp_path):
    path, marker = _crafted(tmp_path)
    with pytest.raises(ConfigError, match="refused"):
        load_checkpoint(path)
    assert not marker.exists(), "nothing from the file ran"
    torch.load(path, weights_only=False)  # what rsl-rl's own loader does
    assert marker.exists(), "the crafted file does run code when unpickled freely"


def test_the_shipped_checkpoint_loads_and_a_foreign_file_is_named(tmp_path):
    shipped = sorted(SHIPPED.glob("model_*.pt"))[-1]
    loaded = load_checkpoint(shipped)
    assert loaded["iter"] > 0 and "actor_state_dict" in loaded
    assert task_state_of(loaded["infos"]) == {}, "drive keeps no task state (the file has the old env_state layout)"
    foreign = tmp_path / "weights.pt"
    torch.save({"weight": torch.zeros(3)}, foreign)
    with pytest.raises(ConfigError, match="not an rsl-rl checkpoint"):
        load_checkpoint(foreign)


def test_the_runner_loads_only_through_the_safe_reader(tmp_path):
    from umv_lab.envs.factory import build_env
    from umv_lab.rl.policy import run_config_of
    from umv_lab.rl.train import make_runner

    shipped = sorted(SHIPPED.glob("model_*.pt"))[-1]
    cfg = run_config_of(shipped)
    runner = make_runner(build_env(cfg, ["env.num_envs=2", "sim.device=cpu"]), cfg, log_dir=None)
    path, marker = _crafted(tmp_path)
    with pytest.raises(ConfigError, match="refused"):
        runner.load(str(path))
    with pytest.raises(ConfigError, match="refused"):
        runner.load_checkpoint_file(path)
    assert not marker.exists(), "nothing from the file ran"
    runner.load(str(shipped), map_location="cpu")
    assert runner.current_learning_iteration == load_checkpoint(shipped)["iter"]


def test_a_truncated_checkpoint_is_reported_and_a_resume_goes_on_from_the_one_before(tmp_path):
    shipped = sorted(SHIPPED.glob("model_*.pt"))[-1]
    good, cut = tmp_path / "model_1.pt", tmp_path / "model_2.pt"
    shutil.copy(shipped, good)
    cut.write_bytes(shipped.read_bytes()[: shipped.stat().st_size // 2])  # an interrupted save
    with pytest.raises(UnreadableCheckpointError, match="cannot be read"):
        load_checkpoint(cut)
    path, loaded = load_latest_readable([good, cut], "cpu")
    assert path == good and loaded["iter"] == load_checkpoint(shipped)["iter"]


def test_eval_of_a_crafted_checkpoint_is_one_line_and_runs_nothing(tmp_path):
    path, marker = _crafted(tmp_path)
    shutil.copy(SHIPPED / "config.yaml", tmp_path / "config.yaml")
    out = subprocess.run(
        [sys.executable, "-m", "umv_lab.cli.main", "eval", f"checkpoint={path}", "sim.device=cpu"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 2, out.stderr
    assert "refused" in out.stderr and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1
    assert not marker.exists()
