"""The "Add a task" walk-through of docs/architecture.md, step by step: a task file and a term module of one's own
(outside the package, the term named ``module:function``), trained, resumed and exported on the CPU."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import pytest
import torch
import yaml

from umv_lab.cli.main import main
from umv_lab.rl.checkpoints import checkpoints
from umv_lab.rl.policy import load_trained

DOC = Path(__file__).resolve().parents[1] / "docs" / "architecture.md"
SMALL = ["env.num_envs=8", "agent.num_steps_per_env=8", "sim.device=cpu"]


def _walkthrough_files() -> dict[str, str]:
    """The task file and the term module of the doc's "Add a task" section, by their file names."""
    section = DOC.read_text().split("## Add a task", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```(yaml|python)\n(.*?)```", section, flags=re.S)
    assert [kind for kind, _ in blocks] == ["yaml", "python"], "the section shows one task file and one module"
    return {"my_task.yaml": blocks[0][1], "my_terms.py": blocks[1][1]}


def _umv(*args: str) -> int:
    with contextlib.redirect_stdout(io.StringIO()):
        return main(list(args))


def test_a_task_outside_the_package_trains_resumes_and_exports(tmp_path, monkeypatch):
    for name, text in _walkthrough_files().items():
        (tmp_path / name).write_text(text)
    monkeypatch.syspath_prepend(str(tmp_path))  # PYTHONPATH=. of the doc
    logdir = tmp_path / "logs"
    task = tmp_path / "my_task.yaml"
    assert _umv("train", f"task={task}", "agent.max_iterations=2", f"run.logdir={logdir}", *SMALL) == 0
    (run_dir,) = (logdir / "my_task").iterdir()  # the run is named after the task file
    assert [p.name for p in checkpoints(run_dir)][-1] == "model_1.pt"
    saved = yaml.safe_load((run_dir / "config.yaml").read_text())
    assert saved["task"] == "my_task" and saved["env"]["num_envs"] == 8
    assert saved["env"]["rewards"]["head_level"]["func"] == "my_terms:head_level"
    assert saved["env"]["curriculum"] == yaml.safe_load((DOC.parents[1] / "curricula/drive.yaml").read_text())

    assert _umv("train", f"resume={run_dir}", "agent.max_iterations=3") == 0
    assert [p.name for p in checkpoints(run_dir)][-1] == "model_2.pt"

    out = tmp_path / "export" / "my_task.onnx"
    out.parent.mkdir()
    assert _umv("export", str(run_dir), f"out={out}", "samples=1000") == 0, "export checks parity"
    from umv_lab.export.onnx_policy import read_metadata

    assert read_metadata(out)["task"] == "my_task" and sorted(p.name for p in out.parent.iterdir()) == ["my_task.onnx"]

    # the term of one's own is evaluated with its parameters: 0.5 * exp(-|q_h| / 0.3^2) * dt per step
    with contextlib.redirect_stdout(io.StringIO()):
        _, env, _ = load_trained(run_dir, ["env.num_envs=2", "sim.device=cpu"])
    _, _, dones, _ = env.step(torch.full((2, 4), 0.5))
    q_h = env.robot.joint_pos[:, env.robot.joint_index("q_h")]
    expected = 0.5 * torch.exp(-q_h.abs() / 0.3**2) * env.step_dt
    kept = ~dones  # a reset after the reward would have moved the head
    assert kept.any()
    torch.testing.assert_close(env.reward_manager.step_values["head_level"][kept], expected[kept])


def test_a_missing_term_module_is_one_line(tmp_path, capsys):
    task = tmp_path / "broken.yaml"
    task.write_text("base: drive\nenv:\n  rewards:\n    mine: {func: not_on_the_path_xyz:head_level, weight: 1.0}\n")
    assert main(["train", f"task={task}", f"run.logdir={tmp_path / 'logs'}", *SMALL]) == 2
    err = capsys.readouterr().err.strip()
    assert "cannot import module 'not_on_the_path_xyz' for reward term 'not_on_the_path_xyz:head_level'" in err
    assert err.startswith("umv train: error: rewards.mine: ") and len(err.splitlines()) == 1
    assert not (tmp_path / "logs").exists(), "no run directory for a config that fails"


@pytest.mark.parametrize(("name", "message"), [("nope.yaml", "task file"), ("nope", "unknown task 'nope'")])
def test_a_task_file_that_is_not_there_is_named(name, message, capsys):
    assert main(["train", f"task={name}"]) == 2
    assert message in capsys.readouterr().err
