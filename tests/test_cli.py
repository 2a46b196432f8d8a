"""User errors: one line naming what is valid, exit code 2, no traceback."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from umv_lab.config.loader import apply_overrides, compose_task, load_run_config
from umv_lab.errors import ConfigError

ROOT = Path(__file__).resolve().parents[1]


def _umv(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "umv_lab.cli.main", *args], capture_output=True, text=True, timeout=120
    )


@pytest.mark.parametrize(
    ("args", "expect"),
    [
        (["train", "task=drvie"], "unknown task 'drvie' (did you mean 'drive'?); valid: "),
        (["train", "task=drive", "env.num_env=3"], "unknown key 'env.num_env' (did you mean 'num_envs'?)"),
        (["train", "task=drive", "sim.device=gpu"], "unknown device 'gpu'; valid: cpu, cuda"),
        (["train", "resume=/nonexistent/run"], "is not a run directory"),
        (["eval", "checkpoint=/nonexistent/model_3.pt"], "does not exist"),
        (["trian"], "unknown command 'trian' (did you mean 'train'?)"),
        (["train", "task=drive", "env.num_envs=abc"], "'env.num_envs=abc': expected an integer"),
        (["train", "task=drive", "agent.max_iterations=-5"], "'agent.max_iterations=-5': must be positive"),
        (["eval", f"checkpoint={ROOT / 'checkpoints/drive_gpu'}", "num_envs=abc"], "num_envs must be a positive"),
        (["play", f"policy={ROOT / 'README.md'}"], "is not an ONNX model"),
        (["bench", "physics", "num_envs=[0]"], "num_envs must be a positive integer, got '0'"),
    ],
)
def test_user_errors_are_one_line(args, expect):
    out = _umv(*args)
    assert out.returncode == 2, out.stderr
    assert expect in out.stderr
    assert "Traceback" not in out.stderr and len(out.stderr.strip().splitlines()) == 1


def test_overrides_keep_the_type_of_the_setting_they_replace():
    cfg = compose_task("drive")
    apply_overrides(cfg, ["agent.algorithm.learning_rate=1", "env.num_envs=8"])
    rate = cfg["agent"]["algorithm"]["learning_rate"]
    assert rate == 1.0 and isinstance(rate, float)
    assert cfg["env"]["num_envs"] == 8
    with pytest.raises(ConfigError, match="expected true or false"):
        apply_overrides(cfg, ["sim.use_graph=1"])
    with pytest.raises(ConfigError, match="expected an integer"):
        apply_overrides(cfg, ["env.num_envs=2.5"])
    apply_overrides(cfg, ["+env.note=3"])  # an added key takes any value
    assert cfg["env"]["note"] == 3


def test_list_shows_drive():
    out = _umv("list")
    assert out.returncode == 0 and "drive" in out.stdout


def test_overrides_set_add_and_remove_keys():
    cfg = compose_task("drive")
    apply_overrides(
        cfg,
        [
            "agent.algorithm.learning_rate=3e-4",
            "+run.note=hello",
            "~env.events.push",
            "env.commands.twist.params.lin_vel_x=[0.5, 1.5]",
        ],
    )
    assert cfg["agent"]["algorithm"]["learning_rate"] == 3e-4 and cfg["run"]["note"] == "hello"
    assert "push" not in cfg["env"]["events"]
    assert cfg["env"]["commands"]["twist"]["params"]["lin_vel_x"] == [0.5, 1.5]
    with pytest.raises(ConfigError, match=r"use \+env.bogus"):
        apply_overrides(cfg, ["env.bogus=1"])


def test_curriculum_group_selects_a_file():
    assert load_run_config(["task=drive", "curriculum=none"])["env"]["curriculum"] == {}
    with pytest.raises(ConfigError, match=r"valid: drive, (.*, )?none"):
        load_run_config(["task=drive", "curriculum=nope"])


def test_a_bad_config_leaves_no_run_directory(tmp_path):
    out = _umv("train", "task=drive", f"run.logdir={tmp_path}", "+env.rewards.stay_alive.params.gain=2")
    assert out.returncode == 2 and "unknown parameter 'gain'" in out.stderr
    assert not any(tmp_path.rglob("config.yaml")), "a failed start must not leave a run directory behind"
