"""ONNX export: parity with torch, normaliser applied exactly once, metadata contract, dynamic batch, one file."""

from __future__ import annotations

import contextlib
import copy
import io
import json

import numpy as np
import onnx
import pytest
import torch

from umv_lab.cli.main import main
from umv_lab.config.loader import compose_task
from umv_lab.export.cli import export_policy, verify_export
from umv_lab.export.onnx_export import torch_actions
from umv_lab.export.onnx_policy import INPUT_NAME, OUTPUT_NAMES, OnnxPolicy, read_metadata
from umv_lab.rl.policy import act, load_trained
from umv_lab.rl.train import train
from umv_lab.robot.params import ACTION_SCALES, ACTUATED_JOINTS, PD_GAINS

TOL = 1e-5


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A drive policy trained for 2 PPO iterations on the CPU."""
    cfg = compose_task("drive")
    cfg["env"]["num_envs"] = 8
    cfg["agent"]["max_iterations"] = 2
    cfg["agent"]["num_steps_per_env"] = 8
    cfg["run"]["logdir"] = str(tmp_path_factory.mktemp("logs"))
    return train(cfg)


@pytest.fixture(scope="module")
def cli_export(run_dir, tmp_path_factory):
    """``umv export <run dir> out=...``: (exit code, printed text, path)."""
    path = tmp_path_factory.mktemp("export") / "drive.onnx"
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(["export", str(run_dir), f"out={path}"])
    return code, out.getvalue(), path


@pytest.fixture(scope="module")
def loaded(run_dir):
    """``(cfg, env, actor)`` of the checkpoint with one CPU world."""
    with contextlib.redirect_stdout(io.StringIO()):
        return load_trained(run_dir, ["env.num_envs=1", "sim.device=cpu"])


def test_umv_export_checks_parity(cli_export, loaded):
    code, text, path = cli_export
    assert code == 0, text
    line = next(x for x in text.splitlines() if x.startswith("parity"))
    assert "10000 raw observations" in line and line.endswith("OK")
    _, env, actor = loaded
    result = verify_export(path, env, actor, num_samples=10_000, tol=TOL)
    print(result.line())
    assert result.ok and result.max_scaled_diff["actions"] <= TOL, result.line()
    for joint in ("q_s", "q_w", "q_h", "q_n"):
        assert result.setpoint_scaled_diff[joint] <= TOL, result.line()


def test_the_parity_check_fails_an_export_that_differs(cli_export, loaded, tmp_path):
    """A file whose graph computes something else (here: every action off by 1e-3) fails the check."""
    from onnx import helper

    _, _, path = cli_export
    _, env, actor = loaded
    model = onnx.load(path)
    graph = model.graph
    shifted = helper.make_tensor("shift", onnx.TensorProto.FLOAT, [1], [1e-3])
    graph.initializer.append(shifted)
    out = next(o for o in graph.output if o.name == "actions")
    producer = next(n for n in graph.node if "actions" in n.output)
    producer.output[list(producer.output).index("actions")] = "actions_unshifted"
    for node in graph.node:  # the setpoints read the actions too: keep them on the unshifted value
        node.input[:] = ["actions_unshifted" if i == "actions" else i for i in node.input]
    graph.node.append(helper.make_node("Add", ["actions_unshifted", "shift"], [out.name]))
    bad = tmp_path / "shifted.onnx"
    onnx.save(model, bad)
    result = verify_export(bad, env, actor, num_samples=1_000, tol=TOL)
    assert not result.ok and result.max_scaled_diff["actions"] > 1e-4, result.line()
    assert result.max_scaled_diff["joint_setpoints"] <= TOL, result.line()


def test_normaliser_is_applied_exactly_once(loaded, tmp_path):
    cfg, env, actor = loaded
    actor = copy.deepcopy(actor)
    norm = actor.obs_normalizer
    dim = norm._mean.shape[1]
    mean = torch.linspace(-20.0, 20.0, dim).unsqueeze(0)  # far from 0 ...
    std = torch.linspace(0.05, 4.0, dim).unsqueeze(0)  # ... and from 1
    norm._mean.copy_(mean)
    norm._var.copy_(std**2)
    norm._std.copy_(std)
    path = export_policy(cfg, env, actor, "test", tmp_path / "norm.onnx")
    obs = mean + std * torch.randn(2000, dim, generator=torch.Generator().manual_seed(1))
    onnx_actions, _ = OnnxPolicy(path).run(obs.numpy())
    with torch.no_grad():
        once = torch_actions(actor, obs, {"actor": dim}).numpy()
        never = actor.mlp(obs).numpy()
        twice = actor.mlp(norm(norm(obs))).numpy()
    assert np.abs(onnx_actions - once).max() <= TOL
    # the wrong pipelines differ by orders of magnitude more than the tolerance
    assert np.abs(onnx_actions - never).mean() > 1e3 * TOL
    assert np.abs(onnx_actions - twice).mean() > 1e3 * TOL


def test_metadata_is_the_deployment_contract(cli_export, loaded):
    _, _, path = cli_export
    model = onnx.load(str(path))
    onnx.checker.check_model(model, full_check=True)
    for prop in model.metadata_props:
        json.loads(prop.value)  # every value is a JSON string
    meta = read_metadata(path)
    assert meta["task"] == "drive" and meta["formulation"] == "twist"
    assert meta["obs_dim"] == sum(t["dim"] for t in meta["observation_terms"])
    assert model.graph.input[0].type.tensor_type.shape.dim[1].dim_value == meta["obs_dim"]
    _, env, _ = loaded
    layout = env.observation_manager.layout("actor")
    assert [(t["name"], t["dim"]) for t in meta["observation_terms"]] == [(t["name"], t["dim"]) for t in layout]
    assert all(t["noise"] is None for t in meta["observation_terms"])
    assert tuple(meta["joint_names"]) == ACTUATED_JOINTS
    assert meta["setpoint_kind"] == ["position", "velocity", "position", "position"]
    assert meta["action_scales"] == [ACTION_SCALES["twist"][j] for j in ACTUATED_JOINTS]
    gains = PD_GAINS["twist"]
    for j in ACTUATED_JOINTS:
        assert meta["pd_gains"][j]["kp"] == pytest.approx(gains[j].stiffness)
        assert meta["pd_gains"][j]["kd"] == pytest.approx(gains[j].damping)
    assert (meta["decimation"], meta["physics_dt"], meta["policy_dt"]) == (4, 0.005, 0.02)
    twist = next(c for c in meta["commands"] if c["name"] == "twist")
    assert twist["dim"] == 2 and twist["obs_slice"] == [meta["obs_dim"] - 2, meta["obs_dim"]]
    for key in ("package_version", "git_revision", "export_time", "normalization", "action_terms"):
        assert meta[key], key


def test_dynamic_batch_and_onnx_matches_torch_in_the_env(cli_export, loaded):
    _, _, path = cli_export
    policy = OnnxPolicy(path)
    dim = policy.metadata["obs_dim"]
    for batch in (1, 37):
        actions, setpoints = policy.run(np.zeros((batch, dim), dtype=np.float32))
        assert actions.shape == setpoints.shape == (batch, 4)
    assert [i.name for i in policy.session.get_inputs()] == [INPUT_NAME]
    assert [o.name for o in policy.session.get_outputs()] == list(OUTPUT_NAMES)
    _, env, actor = loaded
    torch.testing.assert_close(policy(env.obs), act(actor, env.obs, env.num_envs), atol=TOL, rtol=0)


def test_export_is_a_single_file(cli_export):
    _, _, path = cli_export
    assert sorted(p.name for p in path.parent.iterdir()) == ["drive.onnx"]
    model = onnx.load(str(path), load_external_data=False)
    assert all(t.data_location != onnx.TensorProto.EXTERNAL for t in model.graph.initializer)


def test_play_runs_the_onnx_policy(cli_export, capsys):
    _, _, path = cli_export
    assert main(["play", f"policy={path}", "num_envs=2", "seconds=0.4", "sim.device=cpu"]) == 0
    text = capsys.readouterr().out
    assert "played 2 envs x 20 steps" in text and "Metrics/twist/error_lin_vel_x" in text
    stats = json.loads(text.strip().splitlines()[-1])
    assert stats["steps"] == 20 and set(stats["terminations"]) >= {"time_out", "base_head_contact"}
    assert all(v > 0.0 for v in stats["metrics"].values()), "running episodes are closed for the metrics"


def test_export_goes_beside_the_run_and_replaces_a_file_only_when_asked(run_dir, cli_export, capsys):
    _, _, existing = cli_export
    before = existing.read_bytes()
    assert main(["export", str(run_dir), f"out={existing}"]) == 2
    assert "overwrite=true" in capsys.readouterr().err
    assert existing.read_bytes() == before, "the existing file is untouched"
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["export", str(run_dir)]) == 0
    assert (run_dir / "drive.onnx").is_file(), "the default destination is the run directory"
    assert main(["export", str(run_dir), "overwrite=maybe"]) == 2
    assert "overwrite must be true or false" in capsys.readouterr().err
