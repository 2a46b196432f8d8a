"""The generated MJCF against the training scene's model, and the deploy observation against the training env's."""

from __future__ import annotations

import contextlib
import io

import mujoco
import numpy as np
import pytest
import torch

from umv_lab.config.paths import REPO_ROOT
from umv_lab.deploy.mujoco_model import MujocoWorld, build_model, mjcf_path
from umv_lab.deploy.observations import ObsInputs, build_observation
from umv_lab.deploy.runtime import Runtime
from umv_lab.robot import mjcf, params

DRIVE = REPO_ROOT / "export" / "drive.onnx"


@pytest.fixture(scope="module")
def training():
    """``(SimCfg, newton.Model, SolverMuJoCo)`` of one world of the training scene (locked robot, box head)."""
    with contextlib.redirect_stdout(io.StringIO()):
        return mjcf.training_solver("locked", "box")


@pytest.fixture(scope="module")
def deployed():
    return build_model(mjcf_path("locked", "box"))


def _by_name(model: mujoco.MjModel, kind: mujoco.mjtObj, count: int) -> dict[str, int]:
    return {mjcf._plain(mujoco.mj_id2name(model, kind, i) or ""): i for i in range(count)}


def _inertia_tensor(model: mujoco.MjModel, body: int) -> np.ndarray:
    """The body's inertia about its COM in the body frame (principal axes may be listed in any order)."""
    rot = np.empty(9)
    mujoco.mju_quat2Mat(rot, model.body_iquat[body])
    rot = rot.reshape(3, 3)
    return rot @ np.diag(model.body_inertia[body]) @ rot.T


def test_committed_mjcf_is_the_generator_output():
    assert mjcf_path("locked", "box").read_text() == mjcf.mjcf_text("locked", "box"), "stale: run umv assets"


def test_mjcf_has_the_training_masses_inertias_and_joints(training, deployed):
    cfg, model, solver = training
    ref, got = solver.mj_model, deployed
    assert got.opt.timestep == cfg.physics_dt
    assert (got.opt.integrator, got.opt.cone) == (ref.opt.integrator, ref.opt.cone)
    assert (got.opt.iterations, got.opt.ls_iterations) == (cfg.solver_iterations, cfg.ls_iterations)
    # total mass: the Newton model's (one world) and the robot parameters' 23.5 kg
    newton_mass = float(model.body_mass.numpy().sum())
    assert got.body_mass.sum() == pytest.approx(newton_mass, rel=1e-6)
    assert got.body_mass.sum() == pytest.approx(
        sum(p.mass for link in params.UMV.links_for("locked") for p in link.parts)
    )
    rb, gb = _by_name(ref, mujoco.mjtObj.mjOBJ_BODY, ref.nbody), _by_name(got, mujoco.mjtObj.mjOBJ_BODY, got.nbody)
    assert set(gb) == set(rb) == {"world", "bike", "neck", "head", "fork", "front_wheel", "rear_wheel"}
    for name, i in rb.items():
        j = gb[name]
        np.testing.assert_allclose(got.body_mass[j], ref.body_mass[i], rtol=1e-5, err_msg=name)
        np.testing.assert_allclose(_inertia_tensor(got, j), _inertia_tensor(ref, i), rtol=1e-5, atol=1e-7, err_msg=name)
        np.testing.assert_allclose(got.body_ipos[j], ref.body_ipos[i], atol=1e-5, err_msg=name)
        np.testing.assert_allclose(got.body_pos[j], ref.body_pos[i], atol=1e-5, err_msg=name)
    rj, gj = _by_name(ref, mujoco.mjtObj.mjOBJ_JOINT, ref.njnt), _by_name(got, mujoco.mjtObj.mjOBJ_JOINT, got.njnt)
    limits = params.joint_params("locked")
    for name, j in gj.items():
        if name == "root":
            continue
        i = rj[name]
        assert got.jnt_limited[j] == ref.jnt_limited[i], name
        if got.jnt_limited[j]:
            np.testing.assert_allclose(got.jnt_range[j], ref.jnt_range[i], atol=1e-5, err_msg=name)
            np.testing.assert_allclose(got.jnt_range[j], (limits[name].lower, limits[name].upper), atol=1e-5)
            np.testing.assert_allclose(got.jnt_solref[j], ref.jnt_solref[i], atol=1e-5, err_msg=name)
        np.testing.assert_allclose(got.jnt_axis[j], ref.jnt_axis[i], atol=1e-5, err_msg=name)
        dof_g, dof_r = got.jnt_dofadr[j], ref.jnt_dofadr[i]
        np.testing.assert_allclose(got.dof_armature[dof_g], ref.dof_armature[dof_r], rtol=1e-5, err_msg=name)
        np.testing.assert_allclose(got.dof_frictionloss[dof_g], ref.dof_frictionloss[dof_r], err_msg=name)
        np.testing.assert_allclose(got.dof_damping[dof_g], ref.dof_damping[dof_r], err_msg=name)


def test_mjcf_has_the_training_collision_shapes(training, deployed):
    _, _, solver = training
    ref, got = solver.mj_model, deployed
    assert got.ngeom == ref.ngeom
    for g in range(ref.ngeom):  # same order: the generator renames, it does not reorder
        assert got.geom_type[g] == ref.geom_type[g]
        assert got.geom_bodyid[g] == ref.geom_bodyid[g]
        np.testing.assert_allclose(got.geom_size[g], ref.geom_size[g], atol=1e-5)
        np.testing.assert_allclose(got.geom_pos[g], ref.geom_pos[g], atol=1e-5)
        np.testing.assert_allclose(got.geom_friction[g], ref.geom_friction[g], rtol=1e-5)
        np.testing.assert_allclose(got.geom_solref[g], ref.geom_solref[g], rtol=1e-5)
        np.testing.assert_allclose(got.geom_solimp[g], ref.geom_solimp[g], rtol=1e-5)
        assert (got.geom_priority[g], got.geom_contype[g], got.geom_conaffinity[g]) == (
            ref.geom_priority[g],
            ref.geom_contype[g],
            ref.geom_conaffinity[g],
        )
    # the tyre hull keeps every vertex (MuJoCo would otherwise cut it to 64 silently)
    np.testing.assert_array_equal(got.mesh_vertnum, ref.mesh_vertnum)
    assert got.mesh_vertnum.min() > 64
    np.testing.assert_allclose(got.mesh_vert, ref.mesh_vert, atol=1e-5)


def test_boxes_are_added_and_support_the_robot(deployed):
    box = np.array([[2.3, 0.0, 0.2, 1.0, 0.6, 0.2, 0.3]])
    model = build_model(mjcf_path("locked", "box"), box)
    assert model.ngeom == deployed.ngeom + 1
    world = MujocoWorld(model)
    world.set_state(np.array([2.0, 0.0, 0.4 + world.spawn_height + 0.02]), np.array([0.0, 0.0, 0.0, 1.0]))
    for _ in range(60):  # 0.3 s, no torques: it lands on the table, not through it (nor tipped over yet)
        mujoco.mj_step(model, world.data)
    assert world.state().root_pos[2] == pytest.approx(0.4 + world.spawn_height, abs=0.03)


# ----------------------------------------------------------------------------- observation parity
@pytest.fixture(scope="module")
def drive_env():
    """The shipped policy's env (2 CPU worlds, noise off), stepped with its actor for 40 steps."""
    from umv_lab.rl.policy import act, load_trained

    with contextlib.redirect_stdout(io.StringIO()):
        cfg, env, actor = load_trained(
            REPO_ROOT / "checkpoints" / "drive_gpu",
            ["env.num_envs=2", "sim.device=cpu", "env.observations.actor.enable_noise=false"],
        )
    env.event_manager.disable_mode("interval")
    obs = env.reset()
    gen = torch.Generator().manual_seed(1)
    for _ in range(40):  # some states along a real trajectory, perturbed actions so joints move
        action = act(actor, obs, env.num_envs) + 0.3 * torch.randn(env.num_envs, 4, generator=gen)
        obs, *_ = env.step(action)
    return cfg, env, actor


def test_runtime_observation_equals_training_observation(drive_env):
    """The MuJoCo world put in the training env's state gives the env's actor observation to 1e-5."""
    _, env, _ = drive_env
    rt = Runtime(DRIVE)
    obs_b = build_observation(rt.contract, rt.world.joint_names, 19)
    expected = env.observation_manager.compute_group("actor").cpu().numpy()
    robot = env.robot
    for e in range(env.num_envs):
        joints = {j: float(robot.joint_pos[e, robot.joint_index(j)]) for j in robot.joint_names}
        vels = {j: float(robot.joint_vel[e, robot.joint_index(j)]) for j in robot.joint_names}
        rt.world.set_state(
            robot.root_pos[e].numpy(),
            robot.root_quat[e].numpy(),
            lin_vel_w=robot.root_lin_vel_w[e].numpy(),
            ang_vel_w=robot.root_ang_vel_w[e].numpy(),
            joint_pos=joints,
            joint_vel=vels,
        )
        x = ObsInputs(
            state=rt.world.state(),
            last_action=env.action_manager.action[e].numpy(),
            commands={"twist": env.command_manager.get("twist")[e].numpy()},
        )
        got = obs_b(x)
        np.testing.assert_allclose(got, expected[e], atol=1e-5, rtol=0)
        assert np.abs(expected[e, :3]).max() > 1e-3  # a moving state, not a trivial one


def test_format_2_export_carries_what_format_1_lacked(drive_env, tmp_path):
    """A fresh export (format 2) holds the motor constants, limits, terminations, resets; the runtime runs it."""
    from umv_lab.deploy.contract import V1_DEFAULTS, load_contract
    from umv_lab.export.cli import export_policy

    cfg, env, actor = drive_env
    with contextlib.redirect_stdout(io.StringIO()):
        path = export_policy(cfg, env, actor, "checkpoints/drive_gpu", tmp_path / "drive_v2.onnx")
    contract = load_contract(path)
    assert contract.version == 2
    motor = contract["motor"]
    assert motor["joints"] == V1_DEFAULTS["motor"]["joints"]
    np.testing.assert_allclose(motor["linkage"], V1_DEFAULTS["motor"]["linkage"])
    for got, ref in zip(motor["groups"], V1_DEFAULTS["motor"]["groups"], strict=True):
        assert got == pytest.approx(ref)
    assert [t["name"] for t in contract["terminations"]] == [t["name"] for t in V1_DEFAULTS["terminations"]]
    assert contract["joint_limits"]["q_s"] == [-0.8, 0.8]
    assert contract["sim"]["integrator"] == "implicitfast"
    runs = []
    for policy in (path, DRIVE):  # the same weights as the shipped format-1 file: the same episode
        rt = Runtime(policy)
        rt.place(np.zeros(2), 0.3, joint_pos={"q_n": 0.5, "q_h": -0.5})
        rt.commands["twist"][:] = [1.0, 0.4]
        runs.append(np.array([rt.step().setpoints for _ in range(10)]))
    np.testing.assert_allclose(runs[0], runs[1], atol=1e-5)
