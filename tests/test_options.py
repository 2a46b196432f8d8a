"""The one option grammar of every ``umv`` command (umv_lab/cli/options.py)."""

from __future__ import annotations

from pathlib import Path

import pytest

from umv_lab.bench.cli import OPTIONS as BENCH
from umv_lab.cli.main import command_help, main
from umv_lab.cli.options import Command, Option
from umv_lab.config.loader import TRAIN_OPTIONS, load_run_config
from umv_lab.errors import ConfigError
from umv_lab.eval.cli import OPTIONS as EVAL
from umv_lab.export.cli import OPTIONS as EXPORT
from umv_lab.play.cli import OPTIONS as PLAY
from umv_lab.replay.cli import OPTIONS as REPLAY

SHIPPED = Path(__file__).resolve().parents[1] / "checkpoints" / "drive_gpu"
DEMO = Command(
    "demo",
    (
        Option("path", help="a file", positional=True),
        Option("count", "int", 3, "how many", aliases=("n",), positive=True),
        Option("ratio", "float", 0.5),
        Option("flag", "bool", False),
        Option("sizes", "ints", [1], positive=True),
        Option("mode", choices=("fast", "slow")),
    ),
    overrides=True,
)


def test_options_are_typed_and_overrides_pass_through_in_order():
    args = ["x.npz", "n=7", "a.b=1", "ratio=2e-1", "~c.d", "flag=True", "+e.f=[1]", "sizes=[4, 8]"]
    opts, overrides = DEMO.parse(args)
    assert opts == {"path": "x.npz", "count": 7, "ratio": 0.2, "flag": True, "sizes": [4, 8], "mode": None}
    assert overrides == ["a.b=1", "~c.d", "+e.f=[1]"]
    assert DEMO.parse(["sizes=16", "count=1", "count=2"])[0]["sizes"] == [16], "one value is a list of one"
    assert DEMO.parse(["count=1", "n=2"])[0]["count"] == 2, "an alias is the same option: the later one wins"
    assert DEMO.parse(["path=y.npz"])[0]["path"] == "y.npz", "a positional option may be named too"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["cuont=2"], "demo: unknown option 'cuont' (did you mean 'count'?); valid: path, count (or n), ratio, "),
        (["count=0"], "demo: count must be a positive integer, got '0'"),
        (["n=two"], "demo: n must be a positive integer, got 'two'"),
        (["ratio=x"], "demo: ratio must be a number, got 'x'"),
        (["flag=yes"], "demo: flag must be true or false, got 'yes'"),
        (["sizes=4,-8"], "demo: sizes must be a positive integer, got '-8'"),
        (["mode=fats"], "demo: unknown mode 'fats' (did you mean 'fast'?); valid: fast, slow"),
        (["a.npz", "b.npz"], "demo: unexpected argument 'b.npz'"),
    ],
)
def test_a_bad_option_is_one_line_naming_what_is_valid(args, message):
    with pytest.raises(ConfigError) as e:
        DEMO.parse(args)
    assert str(e.value).startswith(message) and "\n" not in str(e.value)


def test_a_command_without_overrides_refuses_them():
    with pytest.raises(ConfigError, match=r"replay: unknown option 'sim\.device'; valid: episode, out, snapshot, env$"):
        REPLAY.parse(["ep.npz", "sim.device=cpu"])
    with pytest.raises(ConfigError, match=r"replay: unknown option 'a\.b'"):
        REPLAY.parse(["~a.b"])


@pytest.mark.parametrize("spelling", ["env.num_envs", "num_envs"])
def test_the_number_of_envs_is_spelt_the_same_everywhere(spelling):
    assert PLAY.parse(["checkpoint=x", f"{spelling}=4"]) == ({**PLAY.parse(["checkpoint=x"])[0], "env.num_envs": 4}, [])
    assert EVAL.parse(["checkpoint=x", f"{spelling}=75"])[0]["env.num_envs"] == 75
    assert BENCH.parse(["env", f"{spelling}=[64,256]"])[0]["env.num_envs"] == [64, 256]
    assert TRAIN_OPTIONS.parse(["task=drive", f"{spelling}=12"])[1] == ["env.num_envs=12"]
    assert load_run_config(["task=drive", f"{spelling}=12"])["env"]["num_envs"] == 12
    assert EXPORT.parse(["run", f"{spelling}=3"])[1] == ["env.num_envs=3"], "export: passed on to the configuration"
    for spec in (PLAY, EVAL, BENCH, TRAIN_OPTIONS, EXPORT):
        assert "env.num_envs=<" in spec.help() and "(alias: num_envs=)" in spec.help()


def test_every_command_prints_its_options(capsys):
    for command in ("train", "play", "eval", "export", "bench", "replay", "robot"):
        assert main([command, "--help"]) == 0
        text = capsys.readouterr().out
        assert text.startswith(("usage: umv", "``umv robot")) and text == command_help(command) + "\n"
    assert "population=256" in command_help("robot"), "the robot's help shows its real defaults"


@pytest.mark.parametrize(
    ("args", "expect"),
    [
        (["play", "checkpoint=x", "secnds=2"], "umv play: error: play: unknown option 'secnds' (did you mean"),
        (["eval", "checkpoint=x", "suit=laps"], "umv eval: error: eval: unknown option 'suit' (did you mean 'suite'?)"),
        (["eval", f"checkpoint={SHIPPED}", "num_envs=8"], "env.num_envs (8) must be a multiple of the grid's 25"),
        (["eval", "checkpoint=x", "heights=0,high"], "eval: heights must be a number, got 'high'"),
        (["export", "run", "overwrite=maybe"], "export: overwrite must be true or false, got 'maybe'"),
        (["bench", "sprint"], "bench: unknown mode 'sprint'; valid: physics, env, ppo, all"),
        (["replay", "ep.npz", "snap=x.png"], "replay: unknown option 'snap' (did you mean 'snapshot'?)"),
        (["train", "task=drive", "resme=x"], "train: unknown option 'resme' (did you mean 'resume'?)"),
        (["play", "checkpoint=x", "evaluation=1"], "play: evaluation must be true or false, got '1'"),
    ],
)
def test_command_errors_come_before_any_work(args, expect, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert expect in err and len(err.splitlines()) == 1
