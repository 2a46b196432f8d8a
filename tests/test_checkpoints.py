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


def test_a_training_started_in_the_background_still_saves_a_checkpoint_when_interrupted(tmp_path):
    """A run launched by a non-interactive shell's ``&`` inherits SIGINT ignored, so ``timeout -s INT`` (the GPU
    chunks) or Ctrl-C used to stop it without a checkpoint; the iteration in progress must reach the disk."""
    import signal
    import time

    cmd = [
        sys.executable, "-m", "umv_lab.cli.main", "train", "task=drive", "env.num_envs=4", "sim.device=cpu",
        "agent.max_iterations=100000", "agent.save_interval=100000", f"run.logdir={tmp_path}",
    ]  # fmt: skip
    proc = subprocess.Popen(
        cmd,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN),
    )
    lines = []
    deadline = time.monotonic() + 600
    while time.monotonic() < deadline:  # wait for the second iteration to be logged
        line = proc.stdout.readline()
        lines.append(line)
        if "Learning iteration 2/" in line or not line:
            break
    assert proc.poll() is None, "".join(lines[-20:])
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=120)
    assert proc.returncode == 130, out[-2000:]
    saved = {int(p.stem.split("_")[1]): p for p in tmp_path.glob("drive/*/model_*.pt")}
    it = max(saved)
    assert it >= 2 and f"saved model_{it}.pt" in out
    assert "stopping after this iteration" in out  # one process: the stop waited for the iteration's end
    assert load_checkpoint(saved[it])["iter"] == it


def test_a_deferred_stop_waits_for_its_check_and_a_second_signal_stops_at_once():
    """The GPU chunks' stop: the first SIGINT only records the request (raised where the logger checks it, between
    iterations); a second one raises at once."""
    import os
    import signal
    import time

    from umv_lab.rl.train import stops_as_keyboard_interrupt

    before = signal.getsignal(signal.SIGINT)
    with stops_as_keyboard_interrupt(deferred=True) as stop:
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.05)
        assert stop.signal == "SIGINT"  # recorded, nothing raised yet
        with pytest.raises(KeyboardInterrupt):
            stop.check()
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.5)
    assert signal.getsignal(signal.SIGINT) is before  # the previous handler is back
