"""The UMV robot parameters and its generated USD assets (determinism, validity, Newton import)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from umv_lab.robot import meshes, params, transmission
from umv_lab.robot.assets import asset_path
from umv_lab.robot.params import UMV

ASSETS = [(v, h) for v in params.VERSIONS for h in params.HEADS]
IDS = [f"{v}-{h}" for v, h in ASSETS]
LINKS = ("bike", "fork", "front_wheel", "rear_wheel", "neck", "head")


def _short(label: str) -> str:
    return label.rsplit("/", 1)[-1]


# ----------------------------------------------------------------------------- generation and validity
def test_committed_assets_equal_generator_output(tmp_path):
    from umv_lab.robot.usd_writer import write_assets

    written = write_assets(tmp_path)
    assert sorted(p.name for p in written) == sorted(asset_path(v, h).name for v, h in ASSETS)
    for path in written:
        committed = asset_path(*path.stem.split("_")[1:3])
        assert committed.read_bytes() == path.read_bytes(), f"{committed.name} is stale: run usd_writer"


def _validators():
    pytest.importorskip("newton_usd_schemas")  # registers the Newton schemas the assets apply
    from pxr import UsdValidation

    registry = UsdValidation.ValidationRegistry()
    keywords = ["UsdCoreValidators", "UsdGeomValidators", "UsdPhysicsValidators", "UsdShadeValidators"]
    names = sorted({m.name for m in registry.GetValidatorMetadataForKeywords(keywords)})
    assert any(n.startswith("usdPhysicsValidators:") for n in names)
    return UsdValidation, registry.GetOrLoadValidatorsByName(names)


def _validate(stage):
    UsdValidation, validators = _validators()
    issues = UsdValidation.ValidationContext(validators).Validate(stage)
    errors = [e for e in issues if e.GetType() == UsdValidation.ValidationErrorType.Error]
    for e in issues:
        if e not in errors:
            print(f"{e.GetType()}: {e.GetValidator().GetMetadata().name}: {e.GetMessage()}")
    return [f"{e.GetValidator().GetMetadata().name}: {e.GetMessage()}" for e in errors]


@pytest.mark.parametrize(("version", "head"), ASSETS, ids=IDS)
def test_assets_pass_usd_validators(version, head):
    from pxr import Usd

    stage = Usd.Stage.Open(str(asset_path(version, head)))
    assert _validate(stage) == []


def test_validators_catch_a_broken_joint():
    from pxr import Sdf, UsdPhysics

    from umv_lab.robot.usd_writer import build_stage

    stage = build_stage("locked", "box")
    UsdPhysics.RevoluteJoint(stage.GetPrimAtPath("/umv/joints/q_h")).GetBody1Rel().SetTargets(
        [Sdf.Path("/umv/missing")]
    )
    assert any("PhysicsJointChecker" in e for e in _validate(stage))


# ----------------------------------------------------------------------------- Newton import
@pytest.fixture(scope="module", params=ASSETS, ids=IDS)
def loaded(request):
    newton = pytest.importorskip("newton")
    version, head = request.param
    builder = newton.ModelBuilder()
    newton.solvers.SolverMuJoCo.register_custom_attributes(builder)
    builder.add_usd(str(asset_path(version, head)), load_visual_shapes=False)
    return version, head, builder.finalize(device="cpu")


def _world_points(model, shape: int) -> np.ndarray:
    """World-frame points of a shape at the model's initial pose (mesh vertices or box corners)."""
    from scipy.spatial.transform import Rotation

    src = model.shape_source[shape]
    scale = model.shape_scale.numpy()[shape]
    if src is not None and hasattr(src, "vertices"):
        local = np.asarray(src.vertices) * scale
    else:  # box: half extents in shape_scale
        local = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * scale
    st = model.shape_transform.numpy()[shape]
    bq = model.body_q.numpy()[model.shape_body.numpy()[shape]]
    in_body = Rotation.from_quat(st[3:]).apply(local) + st[:3]
    return Rotation.from_quat(bq[3:]).apply(in_body) + bq[:3]


def _shapes_of(model, body: str) -> list[int]:
    bodies = [_short(b) for b in model.body_label]
    return [i for i, b in enumerate(model.shape_body.numpy()) if b >= 0 and bodies[b] == body]


def test_links_joints_and_mass(loaded):
    version, _, model = loaded
    bodies = {_short(b) for b in model.body_label}
    joints = {_short(j) for j in model.joint_label}
    assert set(LINKS) <= bodies and (("yoll" in bodies) == (version == "yoll"))
    assert set(params.joint_names(version)) <= joints and (("q_y" in joints) == (version == "yoll"))
    assert model.body_mass.numpy().sum() == pytest.approx(23.5, abs=1e-3)
    inertia, com = model.body_inertia.numpy(), model.body_com.numpy()
    for i, label in enumerate(model.body_label):  # principal axes and CoM authored the right way round
        link = next(x for x in UMV.links_for(version) if x.name == _short(label))
        assert inertia[i] == pytest.approx(link.inertia, abs=2e-6)
        assert com[i] == pytest.approx(link.com_local, abs=1e-6)


def test_rest_pose_com_head_top_and_tyres(loaded):
    from scipy.spatial.transform import Rotation

    _, _, model = loaded
    mass, bq, com = model.body_mass.numpy(), model.body_q.numpy(), model.body_com.numpy()
    world_com = np.array([Rotation.from_quat(q[3:]).apply(c) + q[:3] for q, c in zip(bq, com, strict=True)])
    assert (mass @ world_com[:, 2]) / mass.sum() == pytest.approx(0.52, abs=0.02)
    head_top = max(_world_points(model, s)[:, 2].max() for s in _shapes_of(model, "head"))
    assert head_top == pytest.approx(0.8, abs=0.05)
    for wheel in ("front_wheel", "rear_wheel"):
        (tyre,) = _shapes_of(model, wheel)
        pts = _world_points(model, tyre)
        axle = bq[[_short(b) for b in model.body_label].index(wheel), :3]
        assert np.hypot(pts[:, 0] - axle[0], pts[:, 2] - axle[2]).max() == pytest.approx(0.15, abs=1e-5)
        assert pts[:, 2].min() == pytest.approx(0.0, abs=1e-5)  # touching the ground at spawn height
    assert bq[[_short(b) for b in model.body_label].index("bike"), 2] == pytest.approx(UMV.spawn_height)


def test_collision_model_and_tyre_contact_readback(loaded):
    newton = pytest.importorskip("newton")
    _, head, model = loaded
    types = model.shape_type.numpy()
    assert _shapes_of(model, "neck") == []  # Fig. S3B: the neck has no collision geometry
    head_shapes = _shapes_of(model, "head")
    expected = (1, newton.GeoType.BOX) if head == "box" else (9, newton.GeoType.CONVEX_MESH)
    assert (len(head_shapes), {int(types[s]) for s in head_shapes}) == (expected[0], {int(expected[1])})
    tyres = _shapes_of(model, "front_wheel") + _shapes_of(model, "rear_wheel")
    c = UMV.tyre_contact
    for s in tyres:
        assert len(model.shape_source[s].vertices) == 576 and model.shape_source[s].maxhullvert == -1
        assert model.shape_material_mu.numpy()[s] == pytest.approx(c.friction)
        assert model.shape_material_ke.numpy()[s] == pytest.approx(c.ke)
        assert model.shape_material_kd.numpy()[s] == pytest.approx(c.kd)
        assert model.mujoco.solref.numpy()[s] == pytest.approx(c.solref, rel=1e-5)
        assert model.mujoco.solref_mode.numpy()[s] == 1  # raw MuJoCo solref
        assert model.mujoco.geom_solimp.numpy()[s] == pytest.approx(c.solimp)
        assert model.mujoco.geom_priority.numpy()[s] == c.priority
    for s in _shapes_of(model, "bike") + head_shapes:
        assert model.shape_material_mu.numpy()[s] == pytest.approx(UMV.body_contact.friction)


def test_joint_limits_drives_and_axes(loaded):
    newton = pytest.importorskip("newton")
    from scipy.spatial.transform import Rotation

    version, _, model = loaded
    labels = [_short(j) for j in model.joint_label]
    qd_start = model.joint_qd_start.numpy()
    lower, upper = model.joint_limit_lower.numpy(), model.joint_limit_upper.numpy()
    ke, kd = model.joint_target_ke.numpy(), model.joint_target_kd.numpy()
    mode = model.joint_target_mode.numpy()
    effort, vel_limit = model.joint_effort_limit.numpy(), model.joint_velocity_limit.numpy()
    x_p, axis = model.joint_X_p.numpy(), model.joint_axis.numpy()
    bq, parent = model.body_q.numpy(), model.joint_parent.numpy()
    gains = params.PD_GAINS[params.NOMINAL_FORMULATION]
    for name, jp in params.joint_params(version).items():
        j = labels.index(name)
        d = qd_start[j]
        if jp.limited:
            assert (lower[d], upper[d]) == pytest.approx((jp.lower, jp.upper), abs=1e-5)
        else:
            assert lower[d] < -1e6 and upper[d] > 1e6
        if not jp.actuated:
            assert mode[d] == int(newton.JointTargetMode.NONE)
        else:
            stall = transmission.stall_torque(params.drive_groups(version), params.actuated_joints(version), name)
            assert (ke[d], kd[d]) == pytest.approx((gains[name].stiffness, gains[name].damping), rel=1e-5)
            assert effort[d] == pytest.approx(stall, rel=1e-6)
            assert vel_limit[d] == pytest.approx(jp.velocity_limit, rel=1e-6)
        in_parent = Rotation.from_quat(x_p[j, 3:]).apply(axis[d])
        world_axis = Rotation.from_quat(bq[parent[j], 3:]).apply(in_parent)
        assert world_axis == pytest.approx(jp.axis, abs=1e-6)
    assert mode[qd_start[labels.index("q_w")]] == int(newton.JointTargetMode.VELOCITY)
    assert vel_limit[qd_start[labels.index("q_w")]] == pytest.approx(77.0)


def test_forward_kinematics_reproduces_authored_pose(loaded):
    newton = pytest.importorskip("newton")
    _, _, model = loaded
    state = model.state()
    newton.eval_fk(model, model.joint_q, model.joint_qd, state)
    assert state.body_q.numpy()[:, :3] == pytest.approx(model.body_q.numpy()[:, :3], abs=1e-6)
    assert np.abs(np.abs(state.body_q.numpy()[:, 6]) - 1.0).max() < 1e-6  # all bodies upright


# ----------------------------------------------------------------------------- parameters
def test_steering_geometry_and_dimensions():
    assert 0.03 <= UMV.trail <= 0.05
    assert UMV.wheelbase == pytest.approx(0.6) and UMV.wheel_radius == pytest.approx(0.15)
    assert math.degrees(UMV.head_angle) == pytest.approx(70.0)
    assert UMV.total_mass == pytest.approx(23.5)
    assert UMV.com[2] == pytest.approx(0.52, abs=0.02) and UMV.head_top == pytest.approx(0.8, abs=0.01)
    # the steering axis meets the ground `trail` ahead of the front contact point
    s = params.joint_params()["q_s"]
    ground_x = s.anchor[0] - s.anchor[2] * s.axis[0] / s.axis[2]
    assert ground_x - UMV.wheelbase == pytest.approx(UMV.trail)


def test_link_inertias_are_physical():
    for version in params.VERSIONS:
        for link in UMV.links_for(version):
            values = np.linalg.eigvalsh(link.inertia)
            assert values.min() > 0.0, link.name
            assert values.max() <= values.sum() - values.max() + 1e-12, link.name  # triangle inequality
            diag, quat = link.principal_inertia()
            assert sorted(diag) == pytest.approx(sorted(values))
            assert np.linalg.norm(quat) == pytest.approx(1.0)


@pytest.mark.parametrize("name", ["q_w", "q_h", "q_n", "q_s"])
def test_torque_speed_curve(name):
    groups, joints = params.drive_groups(), params.ACTUATED_JOINTS
    volts = UMV.battery.open_circuit_voltage
    top = transmission.no_load_speed(groups, name, volts)
    w = np.linspace(0.0, 1.2 * top, 241)
    tau = transmission.torque_limit(groups, joints, name, w, volts)
    stall = transmission.stall_torque(groups, joints, name)
    assert tau[0] == pytest.approx(stall)
    assert np.all(np.diff(tau) <= 1e-9), "the envelope never rises with speed"
    assert tau[w >= top] == pytest.approx(0.0, abs=1e-9), "no motoring torque past the no-load speed"
    sagged = transmission.torque_limit(groups, joints, name, 0.9 * top, 0.95 * volts)
    assert sagged < transmission.torque_limit(groups, joints, name, 0.9 * top, volts), "a sagging bus shrinks it"
    assert top > params.joint_params()[name].velocity_limit


def test_drive_groups_and_sizing():
    locked, yoll = params.drive_groups("locked"), params.drive_groups("yoll")
    assert [(g.name, g.count) for g in locked] == [("A0+A1", 2), ("A2+A3", 2), ("A4", 1), ("A5", 1)]
    assert [g.name for g in yoll] == ["A0", "A1", "A2+A3", "A4", "A5"]
    assert {g.gear_ratio for g in locked if g.name.startswith("A0")} == {297.0 / 22.0}  # selected ratios [D]
    assert {g.gear_ratio for g in locked if g.name.startswith("A2")} == {450.0 / 22.0}
    stall = {j: transmission.stall_torque(locked, params.ACTUATED_JOINTS, j) for j in params.ACTUATED_JOINTS}
    wheel = stall["q_w"] / UMV.wheel_radius / (UMV.total_mass * 9.81)
    assert 0.7 < wheel < 1.1, "about 1 g of thrust at the rear tyre"
    assert 77.0 < transmission.no_load_speed(locked, "q_w", UMV.battery.open_circuit_voltage) < 90.0
    assert stall["q_s"] == pytest.approx(10.0)
    # the neck lifts the head held out level with margin, and cannot with the fins at gear 1 [D design study]
    head = UMV.link("head")
    neck_pivot = np.asarray(params.joint_params()["q_n"].anchor)
    lever = abs(head.com[0] - neck_pivot[0]) + 0.0
    hold = (head.mass + UMV.link("neck").mass / 2) * 9.81 * max(lever, np.linalg.norm(head.com - neck_pivot))
    assert stall["q_n"] > 2.0 * hold
    direct = tuple(type(g)(g.name, g.motor, g.count, 1.0, g.linkage) if g.name == "A0+A1" else g for g in locked)
    assert transmission.stall_torque(direct, params.ACTUATED_JOINTS, "q_n") < hold
    assert not params.joint_params()["q_f"].actuated


def test_yoll_is_the_fins_difference():
    groups, joints = params.drive_groups("yoll"), params.actuated_joints("yoll")
    matrix = transmission.linkage_matrix(groups, joints)
    a0, a1 = matrix[0], matrix[1]
    assert a0[joints.index("q_n")] == a1[joints.index("q_n")] > 0.0
    assert a0[joints.index("q_y")] == -a1[joints.index("q_y")] != 0.0
    # a pure Yoll torque loads the two fin motors in opposite directions and nothing else
    currents = transmission.group_torque_map(groups, joints)[:, joints.index("q_y")]
    assert currents[0] == pytest.approx(-currents[1]) and np.abs(currents[2:]).max() < 1e-12


def test_battery_sags_as_on_the_hardware():
    b = UMV.battery
    assert b.bus_voltage(0.0) == pytest.approx(56.4, abs=0.05)  # at rest, electronics on [D]
    assert b.bus_voltage(4370.0 - b.base_load) == pytest.approx(37.6, abs=2.5)  # push-off peak [D]
    assert b.bus_voltage(b.max_power - b.base_load) == pytest.approx(b.open_circuit_voltage / 2, rel=1e-3)


def test_crouched_statics_match_the_hardware():
    """Statics of the 'Done when': 0.52 m CoM, 0.80 m crouched, inertia within 20 % of the hardware's [D]."""
    links = UMV.links_for("locked")
    com = UMV.com
    inertia = np.zeros((3, 3))
    for link in links:
        d = link.com - com
        inertia += link.inertia + link.mass * (float(d @ d) * np.eye(3) - np.outer(d, d))
    assert com[2] == pytest.approx(0.52, abs=0.02) and UMV.head_top == pytest.approx(0.80, abs=0.02)
    assert np.diag(inertia) == pytest.approx([0.81, 1.16, 0.62], rel=0.2)


def test_neck_unfolds_the_head_upwards():
    """q_n > 0 raises the head from the crouch; at the vertical neck the head joint is ~0.6 m higher."""
    from scipy.spatial.transform import Rotation

    joints = params.joint_params()
    pivot, tip = np.asarray(joints["q_n"].anchor), np.asarray(joints["q_h"].anchor)
    heights = []
    for q in np.linspace(0.0, joints["q_n"].upper, 12):
        heights.append((Rotation.from_rotvec(np.asarray(joints["q_n"].axis) * q).apply(tip - pivot) + pivot)[2])
    assert np.argmax(heights) > 8 and max(heights) - heights[0] > 0.6
    assert np.all(np.diff(heights[:9]) > 0.0), "raising the neck from the fold lifts the head"


def test_action_table_s2():
    for f in params.FORMULATIONS:
        hn = 1.5 if f == "pose" else 0.1
        assert params.ACTION_SCALES[f] == {"q_s": 1.0, "q_w": 15.0, "q_h": hn, "q_n": hn, "q_y": hn}
        g = params.PD_GAINS[f]
        kp, kd = {
            "waypoint": (140, 10),
            "pose": (140, 10),
            "twist": (120, 5),
            "guided": (200, 5),
            "imitation": (200, 5),
        }[f]
        assert (g["q_s"], g["q_w"]) == (params.PDGains(1.4, 0.15), params.PDGains(0.0, 0.6))
        assert g["q_h"] == g["q_n"] == g["q_y"] == params.PDGains(kp, kd)


def test_front_wheel_clears_frame_over_steering_range():
    from scipy.spatial.transform import Rotation

    t = UMV.tyre
    theta = np.linspace(0, 2 * np.pi, 256, endpoint=False)
    theta, phi = np.meshgrid(theta, np.linspace(-1, 1, 17) * np.pi / 2)
    rho = t.radius - t.profile_radius + t.profile_radius * np.cos(phi)
    rim = np.stack([rho * np.cos(theta), t.profile_radius * np.sin(phi), rho * np.sin(theta)], -1)
    rim = rim.reshape(-1, 3)
    solid = np.vstack([rim * [s, 1.0, s] for s in (0.3, 0.65, 1.0)])
    joints = params.joint_params()
    steer, axle = joints["q_s"], np.asarray(joints["q_f"].anchor)
    pivot = np.asarray(steer.anchor)
    for delta in np.linspace(steer.lower, steer.upper, 17):
        pts = Rotation.from_rotvec(np.asarray(steer.axis) * delta).apply(solid + axle - pivot) + pivot
        for box in UMV.frame_boxes:
            outside = np.abs(pts - box.center) - np.asarray(box.size) / 2.0
            assert (outside.max(axis=1) > 0.02).all(), (box.name, delta)


def test_meshes_convex_and_head_cage_nonconvex():
    import trimesh

    tyre = meshes.tyre_mesh(UMV.tyre)
    assert tyre.is_watertight and tyre.is_winding_consistent and tyre.is_convex and len(tyre.vertices) == 576
    assert len(tyre.convex_hull.vertices) == 576  # every vertex is a hull vertex
    parts = meshes.head_cage_parts(UMV.head_box, UMV.head_cage)
    assert all(p.is_watertight and p.is_convex and p.volume > 0 for _, p in parts)
    points = np.vstack([p.vertices for _, p in parts])
    half = np.asarray(UMV.head_box.size) / 2.0
    assert np.all(np.abs(points) <= half + 1e-9)
    assert points.max(axis=0)[2] == pytest.approx(half[2])
    hull = trimesh.convex.convex_hull(points)
    assert sum(p.volume for _, p in parts) < 0.8 * hull.volume  # a real concavity (slot, hoop valley)


def test_asset_path_and_names():
    assert asset_path().name == "umv_locked_box_head.usda" and asset_path().is_file()
    assert asset_path("yoll", "mesh").name == "umv_yoll_mesh_head.usda"
    with pytest.raises(ValueError, match="locked, yoll"):
        asset_path("free")
    with pytest.raises(ValueError, match="box, mesh"):
        asset_path("locked", "round")
    assert params.joint_names("locked") == ("q_h", "q_n", "q_s", "q_w", "q_f")
    assert params.joint_names("yoll") == ("q_h", "q_n", "q_y", "q_s", "q_w", "q_f")
    assert params.actuated_joints("yoll") == (*params.ACTUATED_JOINTS, "q_y")
