"""The deploy runtime: no torch/warp/newton, metadata errors, the numpy motor model, a MuJoCo drive episode."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import onnx
import pytest

from umv_lab.config.paths import REPO_ROOT
from umv_lab.deploy.contract import V1_DEFAULTS, ContractError, load_contract
from umv_lab.deploy.motor import MotorModel
from umv_lab.deploy.runtime import Runtime

DRIVE = REPO_ROOT / "export" / "drive.onnx"


def _with_metadata(tmp_path: Path, edit, name: str = "edited.onnx") -> Path:
    """A copy of the shipped drive policy whose decoded metadata went through ``edit(meta)``."""
    model = onnx.load(str(DRIVE))
    meta = {p.key: json.loads(p.value) for p in model.metadata_props}
    edit(meta)
    del model.metadata_props[:]
    for key, value in meta.items():
        entry = model.metadata_props.add()
        entry.key, entry.value = key, json.dumps(value)
    path = tmp_path / name
    onnx.save_model(model, str(path))
    return path


# ----------------------------------------------------------------------------- no torch, a short episode
EPISODE = """
import json, sys
import numpy as np
from umv_lab.deploy.runtime import Runtime
rt = Runtime(sys.argv[1])
rt.place(np.zeros(2), 0.3)
rt.commands["twist"][:] = [1.5, 0.0]
speeds, fell = [], []
for k in range(150):  # 3 s
    info = rt.step()
    fell += info.terms
    speeds.append(float(rt.world.state().lin_vel_b[0]))
heavy = [m for m in ("torch", "warp", "newton") if m in sys.modules]
print(json.dumps({"heavy": heavy, "speeds": speeds, "fell": fell, "pos": rt.world.state().root_pos.tolist()}))
"""


@pytest.fixture(scope="module")
def episode():
    """A 3 s MuJoCo episode of the shipped drive policy at 1.5 m/s, in a fresh interpreter."""
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    out = subprocess.run(
        [sys.executable, "-c", EPISODE, str(DRIVE)], capture_output=True, text=True, env=env, cwd=REPO_ROOT, timeout=120
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_runtime_imports_neither_torch_warp_nor_newton(episode):
    assert episode["heavy"] == []


def test_shipped_drive_policy_drives_in_mujoco(episode):
    speeds = np.array(episode["speeds"])
    assert episode["fell"] == []
    assert speeds[:5].mean() < 0.8  # it starts from rest ...
    assert abs(speeds[-50:].mean() - 1.5) < 0.15  # ... and holds the commanded speed after 2 s
    x, y = episode["pos"][:2]
    heading = np.array([np.cos(0.3), np.sin(0.3)])
    assert np.dot([x, y], heading) > 2.5  # forward along the heading it was placed with


# ----------------------------------------------------------------------------- metadata errors
def test_unknown_observation_term_is_named(tmp_path):
    def edit(meta):
        meta["observation_terms"][2]["func"] = "joint_torque"

    with pytest.raises(ContractError, match=r"'steer_pos'.*'joint_torque' is not known"):
        Runtime(_with_metadata(tmp_path, edit))


def test_wrong_dim_is_named(tmp_path):
    def edit(meta):
        meta["observation_terms"][1]["dim"] = 4

    with pytest.raises(ContractError, match=r"'projected_gravity'.*dim 4 in the metadata.*builds 3"):
        Runtime(_with_metadata(tmp_path, edit))


def test_missing_term_is_named(tmp_path):
    def edit(meta):
        del meta["observation_terms"][5]  # head_pos, obs[9:10]

    with pytest.raises(ContractError, match=r"obs\[9:10\] of the policy's 19 inputs has no observation term"):
        Runtime(_with_metadata(tmp_path, edit))


def test_declared_dim_must_match_the_onnx_input(tmp_path):
    def edit(meta):
        meta["obs_dim"] = 20

    with pytest.raises(ContractError, match="obs_dim 20 in the metadata, but the policy's input has 19"):
        Runtime(_with_metadata(tmp_path, edit))


def test_unknown_termination_and_format_are_named(tmp_path):
    def term(meta):
        meta["format_version"] = 2
        meta.update(json.loads(json.dumps({k: v for k, v in V1_DEFAULTS.items()})))
        meta["terminations"].append({"name": "tipped", "func": "bad_orientation", "params": {}})

    with pytest.raises(ContractError, match=r"'tipped'.*'bad_orientation' is not known"):
        Runtime(_with_metadata(tmp_path, term, "term.onnx"))

    def version(meta):
        meta["format_version"] = 9

    with pytest.raises(ContractError, match="format_version 9 is not supported"):
        load_contract(_with_metadata(tmp_path, version, "version.onnx"))


def test_format_1_gets_the_locked_robot_defaults():
    contract = load_contract(DRIVE)
    assert contract.version == 1
    assert contract["motor"] == V1_DEFAULTS["motor"]
    assert contract["pd_gains"]["q_h"]["kp"] == 120.0  # the file's own values are kept


def test_v1_defaults_are_those_of_the_locked_robot_and_the_policy_run():
    """The defaults equal the robot parameters and the configuration the shipped policy was trained with."""
    import yaml

    from umv_lab.robot import params, transmission

    motor = V1_DEFAULTS["motor"]
    groups = params.drive_groups("locked")
    joints = params.actuated_joints("locked")
    assert tuple(motor["joints"]) == joints
    for got, g in zip(motor["groups"], groups, strict=True):
        assert got["name"] == g.name and got["count"] == g.count
        assert got["gear_ratio"] == pytest.approx(g.gear_ratio)
        assert (got["torque_constant"], got["resistance"], got["current_limit"]) == (
            g.motor.torque_constant,
            g.motor.resistance,
            g.motor.current_limit,
        )
    np.testing.assert_allclose(motor["linkage"], transmission.linkage_matrix(groups, joints))
    assert motor["battery"]["open_circuit_voltage"] == params.BATTERY.open_circuit_voltage
    limits = params.joint_params("locked")
    for j, (lo, hi) in V1_DEFAULTS["joint_limits"].items():
        assert (limits[j].lower, limits[j].upper) == (lo, hi)
    cfg = yaml.safe_load((REPO_ROOT / "checkpoints" / "drive_gpu" / "config.yaml").read_text())
    terms = cfg["env"]["terminations"]
    assert [t["name"] for t in V1_DEFAULTS["terminations"]] == list(terms)
    for t in V1_DEFAULTS["terminations"]:
        assert t["func"] == terms[t["name"]]["func"] and t["params"] == (terms[t["name"]].get("params") or {})
    events = {n: e for n, e in cfg["env"]["events"].items() if e["mode"] == "reset"}
    assert {e["name"]: e["params"] for e in V1_DEFAULTS["reset_events"]} == {n: e["params"] for n, e in events.items()}


# ----------------------------------------------------------------------------- the motor model
def test_numpy_motor_model_matches_the_warp_kernel():
    """Random states, from gentle to saturating (current limits, back-EMF, battery sag), both models."""
    import torch
    import warp as wp

    from umv_lab.robot import params
    from umv_lab.sim.actuator import ActuatorModel
    from umv_lab.sim.backend import configure_warp

    configure_warp()
    n, joints = 64, params.actuated_joints("locked")
    gains = params.pd_gains("twist", joints)
    act = ActuatorModel(
        joint_names=joints,
        coord_index={j: i for i, j in enumerate(joints)},
        dof_index={j: i for i, j in enumerate(joints)},
        coords_per_world=len(joints),
        dofs_per_world=len(joints),
        groups=params.drive_groups("locked"),
        battery=params.BATTERY,
        gains=gains,
        velocity_limits={j: 50.0 for j in joints},
        num_envs=n,
        device="cpu",
    )
    rng = np.random.default_rng(3)
    scale = np.logspace(-2, 0.5, n)[:, None]  # from small errors to far beyond every limit
    q = rng.uniform(-1, 1, (n, 4)) * scale
    qd = rng.uniform(-30, 30, (n, 4)) * scale
    q_des = rng.uniform(-2, 2, (n, 4)) * scale
    qd_des = rng.uniform(-80, 80, (n, 4)) * scale
    state = SimpleNamespace(
        joint_q=wp.array(q.reshape(-1), dtype=float), joint_qd=wp.array(qd.reshape(-1), dtype=float)
    )
    control = SimpleNamespace(joint_f=wp.zeros(n * 4, dtype=float))
    act.pos_target.copy_(torch.from_numpy(q_des).float())
    act.vel_target.copy_(torch.from_numpy(qd_des).float())
    act.begin_step()
    act.launch(state, control)
    ref = control.joint_f.numpy().reshape(n, 4)
    motor = MotorModel(V1_DEFAULTS["motor"], [gains[j].stiffness for j in joints], [gains[j].damping for j in joints])
    got = np.stack([motor.torques(q[i], qd[i], q_des[i], qd_des[i]) for i in range(n)])
    volts = np.array([(motor.torques(q[i], qd[i], q_des[i], qd_des[i]), motor.bus_voltage)[1] for i in range(n)])
    saturated = np.abs(got) < 0.99 * np.abs(act.tau_cmd.numpy())
    assert saturated.any() and (~saturated).any()  # both regimes were exercised
    v_oc = params.BATTERY.open_circuit_voltage
    assert volts.min() < 0.9 * v_oc and volts.max() > 1.1 * v_oc  # the bus sagged under load and rose braking
    tol = 1e-3 * np.abs(ref) + 1e-4 * np.abs(ref).max(axis=0)  # float32 kernel, float64 here
    assert (np.abs(got - ref) <= tol).all(), np.abs(got - ref).max(axis=0)
    np.testing.assert_allclose(volts, act.bus_voltage.numpy(), rtol=1e-3)


# ----------------------------------------------------------------------------- perturbations, recording
def test_latency_delays_the_setpoints():
    from umv_lab.deploy.perturbations import PERTURBATIONS

    rt0 = Runtime(DRIVE)
    rt2 = Runtime(DRIVE, perturbation=PERTURBATIONS["latency_2"])
    for rt in (rt0, rt2):
        rt.place(np.zeros(2), 0.0)
        rt.commands["twist"][:] = [1.0, 0.0]
    first = rt2.step()
    assert np.all(first.setpoints == 0.0)  # nothing has arrived yet
    rt2.step()
    third = rt2.step()
    ref = rt0.step()
    np.testing.assert_allclose(third.setpoints, ref.setpoints)  # the first step's setpoints, two steps late
    np.testing.assert_allclose(ref.setpoints, ref.action * np.asarray(rt0.scales))


def test_sim2sim_records_a_replay_episode(tmp_path):
    from umv_lab.cli.main import main
    from umv_lab.replay.episode import Episode

    out = tmp_path / "mj.npz"
    code = main(["sim2sim", f"policy={DRIVE}", "episodes=1", "seconds=0.2", f"record={out}", "record_command=1.0,0.0"])
    assert code == 0
    ep = Episode.load(out)
    assert ep.num_steps == 10 and ep["body_pos"].shape == (10, 1, 6, 3)
    assert ep.meta["body_names"][0] == "bike" and ep.meta["simulator"] == "mujoco"
    assert ep["command.twist"][0, 0].tolist() == [1.0, 0.0]
    assert (ep["geom_kind"] == "mesh").sum() == 2  # the two tyres
