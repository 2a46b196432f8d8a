"""The orchestrator without physics: repertoire files and their errors, predicates and the FSM on constructed states,
observations against the deploy runtime's, the batched motor model, the grid search and pure pursuit, the demand
profile and the domain score."""

from __future__ import annotations

import copy
import itertools
import json
import math
from pathlib import Path

import numpy as np
import onnx
import pytest
import yaml

from umv_lab.config.paths import REPO_ROOT
from umv_lab.deploy.batch import BatchedMotorModel, BatchState
from umv_lab.deploy.contract import V1_DEFAULTS, Contract, load_contract
from umv_lab.deploy.motor import MotorModel
from umv_lab.deploy.quat import quat_from_euler_xyz as quat_from_euler
from umv_lab.errors import ConfigError
from umv_lab.orchestrator.fsm import FAILED, Fsm, build_nodes
from umv_lab.orchestrator.graph import available, load_repertoire, parse_repertoire
from umv_lab.orchestrator.policies import load_policy
from umv_lab.orchestrator.state import SENSED, Frame

DRIVE = REPO_ROOT / "export" / "drive.onnx"
JOINTS = ("q_n", "q_h", "q_s", "q_f", "q_w")  # the locked robot's MJCF
BODIES = ("bike", "neck", "head", "fork", "front_wheel", "rear_wheel")
MOTOR = ("q_s", "q_w", "q_h", "q_n")


def _policy_copy(path: Path, edit) -> Path:
    """A copy of the shipped drive policy whose decoded metadata went through ``edit(meta)``."""
    model = onnx.load(str(DRIVE))
    meta = {p.key: json.loads(p.value) for p in model.metadata_props}
    edit(meta)
    del model.metadata_props[:]
    for key, value in meta.items():
        entry = model.metadata_props.add()
        entry.key, entry.value = key, json.dumps(value)
    onnx.save_model(model, str(path))
    return path


@pytest.fixture(scope="module")
def policies(tmp_path_factory):
    """Two stand-ins: ``a`` (the drive policy) and ``b`` (its copy with other head/neck gains and scales, and no
    termination terms)."""
    d = tmp_path_factory.mktemp("policies")

    def other(meta):  # format 2 without termination terms: only the repertoire's fail_when ends its runs
        meta.update(copy.deepcopy(V1_DEFAULTS), format_version=2, terminations=[])
        meta["pd_gains"]["q_h"] = {"kp": 140.0, "kd": 10.0}
        meta["pd_gains"]["q_n"] = {"kp": 150.0, "kd": 9.0}
        meta["action_scales"] = [1.0, 15.0, 1.5, 1.5]

    return {"a": _policy_copy(d / "a.onnx", lambda m: None), "b": _policy_copy(d / "b.onnx", other)}


def _spec(policies: dict[str, Path]) -> dict:
    """A kip-jump-flip-like graph over the two stand-ins."""
    return {
        "name": "test_graph",
        "policies": {"a": {"file": str(policies["a"])}, "b": {"file": str(policies["b"])}},
        "world": {
            "boxes": {"table": {"center": [4.0, 0.0], "size": [2.0, 2.0], "height": 0.75}},
            "waypoints": {"loop": [[0.0, 0.0], [10.0, 0.0], [20.0, 0.0]]},
        },
        "nodes": {
            "idle": {"policy": "a", "commands": {"twist": {"value": [0.0, 0.0]}}},
            "follow": {"policy": "b", "commands": {"twist": {"pursuit": {"list": "loop"}}}},
            "flip": {"policy": "a", "commands": {"twist": {"value": [1.0, 0.0]}}},
            "stab": {"policy": "a", "commands": {"twist": {"value": [0.5, 0.0]}}},
        },
        "edges": [
            {"from": "idle", "to": "follow", "when": {"trigger": "go"}},
            {
                "from": "follow",
                "to": "flip",
                "when": {
                    "waypoint_reached": {"list": "loop"},
                    "yaw_aligned": {"target": "table", "symmetric": True},
                },
            },
            {
                "from": "flip",
                "to": "follow",
                "when": {"timer": 0.8},
                "then": {"restart_waypoints": ["loop"], "count": "loops"},
            },
        ],
        "triggers": {"go": {"at": [0.1]}, "stop": {}, "bail": {}},
        "safety": {"trigger": "stop", "to": "idle"},
        "bail_out": {"trigger": "bail", "from": ["follow"], "to": "stab", "resume": {"timer": 0.5}},
        "success": {"counter": {"name": "loops", "at_least": 2}},
    }


def _frame(xy, yaw, speed=0.0, boxes=None, wheels=200.0, bike=0.0) -> Frame:
    """Upright robots at rest (or at ``speed`` along their heading) at rear-axle positions ``xy (N, 2)``."""
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    boxes = np.zeros((0, 7)) if boxes is None else boxes
    n = len(xy)
    yaw = np.broadcast_to(np.asarray(yaw, dtype=np.float64), (n,)).copy()
    quat = quat_from_euler(np.zeros(n), np.zeros(n), yaw)
    pos = np.concatenate((xy, np.full((n, 1), 0.15)), 1)
    heading = np.stack((np.cos(yaw), np.sin(yaw), np.zeros(n)), 1)
    body = np.repeat(pos[:, None], len(BODIES), 1)
    body[:, BODIES.index("front_wheel")] += 0.6 * heading
    body[:, BODIES.index("rear_wheel"), 2] = 0.15
    body[:, BODIES.index("front_wheel"), 2] = 0.15
    zeros = np.zeros((n, 5))
    st = BatchState(
        pos, quat, speed * heading, np.zeros((n, 3)), zeros, zeros.copy(), body, np.repeat(quat[:, None], 6, 1)
    )
    contact = {b: np.full(n, wheels if "wheel" in b else bike) for b in SENSED}
    tel = {"tau_cmd": np.zeros((n, 4))}
    return Frame(st, JOINTS, BODIES, contact, boxes, 0.15, tel)


def _fsm(rep, n):
    pols = {k: load_policy(k, r.file, JOINTS, MOTOR) for k, r in rep.policies.items()}
    nodes = build_nodes(rep, pols, n)
    return Fsm(rep, nodes, n, MOTOR, np.random.default_rng(0), dt=0.02), pols


def _step(fsm, frame):
    fsm.decide(frame)
    fsm.act(frame)
    fsm.after_step(frame, np.ones(fsm.n, dtype=bool))


# --------------------------------------------------------------------------------------- repertoire files
ROWS = range(16, 27)


def test_every_table_1_row_16_to_26_has_a_valid_repertoire():
    reps = [load_repertoire(name) for name in available()]  # each parsed and checked (refused otherwise)
    assert {r.row for r in reps} >= set(ROWS)
    for r in reps:
        missing = r.missing()
        assert (r.status() == "ready") == (not missing)
        for p in missing:
            assert f"{p.file.relative_to(REPO_ROOT)} ({p.symbol})" in r.status()
    park = load_repertoire("park_from_anywhere")
    assert park.status() == "ready" and park.world.parking is not None
    jump = load_repertoire("park_from_anywhere_jump")  # base: park_from_anywhere, its twist source dropped (null)
    assert jump.nodes["park"].commands == {"goal": {"path_waypoints": {"spacing": 1.5}}}
    assert jump.world == park.world and jump.nodes["parked"] == park.nodes["parked"]


def test_paper_values_are_the_predicate_defaults():
    rep = load_repertoire("kip_jump_flip")
    jump_flip = next(e for e in rep.edges if e.name == "jump->flip").guard.describe()
    assert "tolerance=1.5" in jump_flip and "tolerance=0.2" in jump_flip
    assert all("min=0.8" in e.guard.describe() for e in rep.edges if e.sources == ("flip",))
    assert "min=0.8" in next(e for e in rep.edges if e.name == "kip_up->jump").guard.describe()


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda s: s["nodes"]["idle"].update(policy="c"), "unknown policy 'c'; valid: a, b"),
        (
            lambda s: s["nodes"].update(lost={"policy": "a", "commands": {}}),
            "nodes lost unreachable from the start node",
        ),
        (lambda s: s["edges"][0].update(when={"triger": "go"}), "unknown predicate 'triger' (did you mean 'trigger'?)"),
        (lambda s: s["edges"][0].update(wen={"trigger": "go"}), "edges[0]: unknown key 'wen' (did you mean 'when'?)"),
        (lambda s: s.update(sucess=s["success"]), "unknown key 'sucess' (did you mean 'success'?)"),
        (lambda s: s["edges"][0].update(when={"trigger": "gone"}), "unknown trigger 'gone'"),
        (lambda s: s["edges"][1]["when"]["waypoint_reached"].update(list="lop"), "unknown waypoint list 'lop'"),
        (lambda s: s["edges"][1]["when"]["yaw_aligned"].update(tolerence=0.2), "unknown key 'tolerence'"),
        (lambda s: s["edges"][2].update(to="flop"), "unknown node 'flop' (did you mean 'flip'?)"),
        (lambda s: s["world"]["boxes"]["table"].pop("height"), "world.boxes.table: missing height"),
    ],
)
def test_a_bad_graph_is_one_error_naming_what_is_valid(policies, edit, message):
    spec = copy.deepcopy(_spec(policies))
    edit(spec)
    with pytest.raises(ConfigError, match=None) as err:
        parse_repertoire(spec, Path("test_graph.yaml"))
    text = str(err.value)
    assert message in text and len(text.splitlines()) == 1


def test_a_node_without_a_source_for_its_policy_command_is_refused(policies):
    spec = _spec(policies)
    spec["nodes"]["idle"]["commands"] = {"twits": {"value": [0.0, 0.0]}}
    rep = parse_repertoire(spec, Path("t.yaml"))
    with pytest.raises(ConfigError, match="unknown twits; policy 'a' takes twist"):
        _fsm(rep, 1)


# --------------------------------------------------------------------------------------------- the FSM
def test_fsm_switches_per_robot_with_the_papers_guards(policies):
    rep = parse_repertoire(_spec(policies), Path("t.yaml"))
    fsm, pols = _fsm(rep, 3)
    boxes = rep.world.box_array()
    frame = _frame(np.zeros((3, 2)), 0.0, boxes=boxes)
    fsm.start(frame)
    idle, follow, flip = (fsm.names.index(n) for n in ("idle", "follow", "flip"))
    assert (fsm.node == idle).all() and np.allclose(fsm.kp, pols["a"].kp)
    for _ in range(6):  # the go button at 0.1 s
        _step(fsm, frame)
    assert (fsm.node == follow).all() and (fsm.entered_by == 0).all()
    assert np.allclose(fsm.kp, pols["b"].kp) and np.allclose(fsm.kd, pols["b"].kd)  # b's PD gains on the switch
    # waypoints: the active one moves on within 1.5 m, per robot
    _step(fsm, frame)
    assert fsm.waypoint_index["loop"].tolist() == [1, 1, 1]  # WP1 is where they stand
    frame = _frame([[8.6, 0.0], [8.4, 0.0], [8.6, 0.0]], 0.0, boxes=boxes)  # 1.4 m and 1.6 m before WP2
    _step(fsm, frame)
    assert fsm.waypoint_index["loop"].tolist() == [2, 1, 2]
    # the flip fires at the last waypoint, within 0.2 rad of the table's axis (either direction)
    frame = _frame([[19.0, 0.0], [19.0, 0.0], [19.0, 0.0]], [math.pi - 0.15, math.pi - 0.15, 0.3], boxes=boxes)
    _step(fsm, frame)
    assert fsm.node.tolist() == [flip, follow, follow]
    # 0.8 s after entering the flip: back to following, first waypoint active again, one loop counted
    steps = 0
    while fsm.node[0] == flip:
        _step(fsm, frame)
        steps += 1
    assert steps == 40  # the first decision with 0.8 s (40 steps of 0.02 s) in the node switches
    assert fsm.node[0] == follow and fsm.waypoint_index["loop"][0] == 0 and fsm.counters["loops"].tolist() == [1, 0, 0]


def test_a_switch_reseeds_last_action_from_the_applied_setpoints(policies):
    rep = parse_repertoire(_spec(policies), Path("t.yaml"))
    fsm, pols = _fsm(rep, 2)
    frame = _frame(np.zeros((2, 2)), 0.0)
    fsm.start(frame)
    for _ in range(5):  # idle acts with a: setpoints = action * a's scales
        _step(fsm, frame)
    q_des, qd_des = fsm.q_des.copy(), fsm.qd_des.copy()
    fsm.decide(frame)  # the go button: both enter follow (policy b)
    b = pols["b"]
    applied = np.where(b.is_velocity, qd_des[:, b.motor_columns], q_des[:, b.motor_columns])
    np.testing.assert_allclose(fsm.last_action[:, :4] * b.scales + b.offsets, applied)
    assert not np.allclose(fsm.last_action[:, :4] * pols["a"].scales, applied)  # b's scales, not a's


def test_safety_from_any_node_and_a_bail_out_that_resumes(policies):
    spec = _spec(policies)
    spec["triggers"]["stop"] = {"at": [1.5]}
    spec["triggers"]["bail"] = {"at": [0.5]}
    rep = parse_repertoire(spec, Path("t.yaml"))
    fsm, _ = _fsm(rep, 2)
    frame = _frame(np.zeros((2, 2)), 0.0)
    fsm.start(frame)
    names = []
    for _ in range(80):
        _step(fsm, frame)
        names.append(fsm.names[int(fsm.node[0])])
    # go at 0.1 s -> follow; bail at 0.5 s -> stab; resume after 0.5 s there -> follow; safety at 1.5 s -> idle
    runs = [(name, len(list(group))) for name, group in itertools.groupby(names)]
    assert [name for name, _ in runs] == ["idle", "follow", "stab", "follow", "idle"], runs
    assert runs[2][1] == 25  # 0.5 s in the stabilising node
    assert fsm.node[0] == fsm.names.index("idle") and not fsm.pending["stop"].any()  # the press was consumed


def test_a_state_trigger_presses_once_and_a_fall_ends_the_run(policies):
    spec = _spec(policies)
    spec["triggers"]["go"] = {"when": {"near": {"place": [5.0, 0.0], "tolerance": 1.0}}}
    rep = parse_repertoire(spec, Path("t.yaml"))
    fsm, _ = _fsm(rep, 2)
    far, near = _frame([[0.0, 0.0], [0.0, 0.0]], 0.0), _frame([[0.0, 0.0], [5.5, 0.0]], 0.0)
    fsm.start(far)
    _step(fsm, far)
    assert (fsm.node == fsm.names.index("idle")).all()
    _step(fsm, near)
    assert fsm.node.tolist() == [fsm.names.index("idle"), fsm.names.index("follow")]
    assert fsm.pressed_by_state["go"].tolist() == [False, True]
    fallen = _frame([[0.0, 0.0], [5.5, 0.0]], 0.0, bike=50.0)  # the frame touching the ground
    _step(fsm, fallen)
    assert (fsm.status == FAILED).all()
    assert fsm.edge_name(fsm.fail_edge[1]) == "idle->follow" and fsm.edge_name(fsm.fail_edge[0]) == "start"
    assert fsm.reasons[fsm.fail_term[0]] == "termination base_head_contact"  # policy a's own termination
    assert fsm.reasons[fsm.fail_term[1]] == "fell (fail_when)"  # b has none: the repertoire's fall test


def test_in_domain_delays_a_switch_until_the_state_is_inside(policies):
    from umv_lab.orchestrator.domain import FEATURES, Domain

    spec = _spec(policies)
    spec["edges"][0]["when"] = {"trigger": "go", "in_domain": {"node": "follow"}}
    rep = parse_repertoire(spec, Path("t.yaml"))
    pols = {k: load_policy(k, r.file, JOINTS, MOTOR) for k, r in rep.policies.items()}
    # follow survives from slow starts only: samples at speeds 0..3 m/s, survived below 1 m/s
    x = np.zeros((31, len(FEATURES)))
    x[:, 0] = np.linspace(0.0, 3.0, 31)
    domain = Domain(x, (x[:, 0] < 1.0).astype(float), np.ones(len(FEATURES)))
    fsm = Fsm(rep, build_nodes(rep, pols, 2), 2, MOTOR, np.random.default_rng(0), domains={"follow": domain})
    frame = _frame(np.zeros((2, 2)), 0.0, speed=np.array([[0.3], [2.0]]))
    fsm.start(frame)
    for _ in range(10):
        _step(fsm, frame)
    assert fsm.node.tolist() == [fsm.names.index("follow"), fsm.names.index("idle")]  # the fast one waits
    assert fsm.pending["go"].tolist() == [False, True]


# ------------------------------------------------------------------------------------ observations, motors
def test_batched_observation_equals_the_deploy_runtimes_per_robot():
    from umv_lab.deploy.observations import ObsInputs as RobotInputs
    from umv_lab.deploy.observations import RobotState, build_observation
    from umv_lab.orchestrator.observations import BatchObservation, ObsInputs

    meta = copy.deepcopy(load_contract(DRIVE).meta)
    terms = [t for t in meta["observation_terms"] if t["name"] != "twist_command"]
    start = terms[-1]["slice"][1]
    extra = [
        {"name": "twist_command", "func": "generated_command", "params": {"command": "twist"}, "dim": 2},
        {"name": "bike_height", "func": "base_height", "params": {}, "dim": 1},
        {"name": "lin", "func": "base_lin_vel", "params": {}, "dim": 3, "scale": 0.5, "clip": [-1.0, 1.0]},
        {"name": "hmap", "func": "height_map", "params": {"size": [1.5, 0.6], "offset": [1.0, 0.0]}, "dim": 112},
    ]
    for t in extra:
        t["slice"] = [start, start + t["dim"]]
        start += t["dim"]
    meta["observation_terms"] = terms + extra
    meta["obs_dim"] = start
    meta["commands"][0]["obs_slice"] = extra[0]["slice"]
    contract = Contract(Path("edited.onnx"), meta)
    rng = np.random.default_rng(1)
    n = 5
    boxes = np.array([[1.2, 0.0, 0.3, 0.5, 1.0, 0.3, 0.2], [0.0, 1.0, 0.5, 0.4, 0.4, 0.5, 0.0]])
    quat = quat_from_euler(rng.uniform(-0.3, 0.3, n), rng.uniform(-0.3, 0.3, n), rng.uniform(-3, 3, n))
    pos = rng.uniform(-1, 1, (n, 3)) + np.array([0.0, 0.0, 0.5])
    vel, joints = rng.normal(size=(2, n, 3)), rng.normal(size=(2, n, 5))
    st = BatchState(pos, quat, vel[0], vel[1], joints[0], joints[1], np.zeros((n, 6, 3)), np.zeros((n, 6, 4)))
    frame = Frame(st, JOINTS, BODIES, {}, boxes, 0.15)
    last, twist = rng.normal(size=(n, 4)), rng.normal(size=(n, 2))
    got = BatchObservation(contract, JOINTS)(ObsInputs(frame, last, {"twist": twist}, {}))
    per_robot = build_observation(contract, JOINTS)
    for i in range(n):
        q, qd = dict(zip(JOINTS, st.joint_pos[i])), dict(zip(JOINTS, st.joint_vel[i]))
        robot = RobotState(st.root_pos[i], st.root_quat[i], st.lin_vel_w[i], st.ang_vel_w[i], q, qd)
        ref = per_robot(RobotInputs(robot, last[i], {"twist": twist[i]}, boxes, 0.15))
        np.testing.assert_allclose(got[i], ref, rtol=1e-6, atol=1e-6)
    assert np.ptp(got[:, -112:]) > 0.1  # the height maps saw the boxes


def test_batched_motor_model_equals_the_per_robot_one():
    from umv_lab.deploy.contract import V1_DEFAULTS

    rng = np.random.default_rng(3)
    n = 48
    scale = np.logspace(-2, 0.5, n)[:, None]  # from small errors to saturation and beyond the battery's power
    q, qd = rng.uniform(-1, 1, (n, 4)) * scale, rng.uniform(-30, 30, (n, 4)) * scale
    q_des, qd_des = rng.uniform(-2, 2, (n, 4)) * scale, rng.uniform(-80, 80, (n, 4)) * scale
    kp, kd = rng.uniform(0.5, 200, (n, 4)), rng.uniform(0.1, 10, (n, 4))  # a policy's gains per robot
    batch = BatchedMotorModel(V1_DEFAULTS["motor"], n)
    batch.kp[:], batch.kd[:] = kp, kd
    got = batch.torques(q, qd, q_des, qd_des)
    for i in range(n):
        m = MotorModel(V1_DEFAULTS["motor"], kp[i], kd[i])
        np.testing.assert_allclose(got[i], m.torques(q[i], qd[i], q_des[i], qd_des[i]), rtol=1e-9, atol=1e-9)
        assert batch.bus_voltage[i] == pytest.approx(m.bus_voltage)
    assert batch.bus_voltage.min() < 50.0 and batch.bus_voltage.max() > 60.0  # sag and regeneration both covered


# ---------------------------------------------------------------------------------------- park from anywhere
def test_grid_paths_go_around_obstacles_to_the_parking_pose():
    from umv_lab.orchestrator.grid import ParkingPlan
    from umv_lab.orchestrator.world import GridSpec, Rect

    wall = Rect("wall", (0.0, 0.0), (0.4, 8.0), 0.0, 1.0)  # a wall between the starts and the goal
    plan = ParkingPlan.build(GridSpec(((-6.0, 6.0), (-6.0, 6.0)), 0.1, 0.5), (wall,), (4.0, 0.0, 0.0))
    starts = np.array([[-4.0, 0.0], [-4.0, 3.0], [3.0, -3.0]])
    paths, length = plan.paths(starts)
    for i in range(len(starts)):
        p = paths[i, : length[i]]
        assert np.linalg.norm(p[-1] - [4.0, 0.0]) < 0.05  # ends at the goal ...
        assert plan.grid.free(p, 0.0).all()  # ... through free cells only ...
        assert not wall.contains(p, 0.5).any()
        travelled = np.linalg.norm(np.diff(p, axis=0), axis=1).sum()
        assert travelled >= np.linalg.norm(starts[i] - [4.0, 0.0]) - 1e-6
        np.testing.assert_allclose(p[-11:, 1], 0.0, atol=0.11)  # ... on its straight approach along the goal's heading
    behind = np.linalg.norm(np.diff(paths[0, : length[0]], axis=0), axis=1).sum()
    assert behind > 8.0 + 2.0  # around the wall's end (the straight line would be 8 m)
    assert plan.field[plan.grid.cell(starts[:1])[0, 0], plan.grid.cell(starts[:1])[0, 1]] > 8.0


def test_pure_pursuit_turns_towards_the_path_and_stops_at_its_end():
    from umv_lab.orchestrator.pursuit import Pursuit, PursuitParams

    path = np.stack((np.linspace(0, 5, 51), np.zeros(51)), 1)[None].repeat(3, 0)
    pp = Pursuit(3, PursuitParams(speed=1.0, ref_offset=0.0))
    pp.set_paths(np.ones(3, dtype=bool), path)
    cmd = pp.twist(np.array([[1.0, 0.5], [1.0, -0.5], [1.0, 0.0]]), np.zeros(3))
    assert cmd[0, 1] < 0 < cmd[1, 1]  # left of the path: turn right; right of it: turn left
    assert cmd[2, 0] > 0.5 and abs(cmd[2, 1]) < 1e-9  # on it: straight ahead
    speeds = [pp.twist(np.array([[x, 0.0]] * 3), np.zeros(3))[2, 0] for x in np.arange(1.5, 5.3, 0.5)]
    assert speeds[-1] == 0.0 and all(a >= b for a, b in itertools.pairwise(speeds))  # slowing to a stop at the end
    back = Pursuit(1, PursuitParams(ref_offset=0.0))
    back.set_paths(np.ones(1, dtype=bool), path[:1])
    cmd = back.twist(np.array([[1.0, 0.0]]), np.full(1, math.pi))  # facing away from the path: turn on the spot
    assert abs(cmd[0, 1]) == pytest.approx(0.8) and cmd[0, 0] == pytest.approx(0.5)


# ------------------------------------------------------------------------------------------- demand, domain
def test_demand_peaks_are_per_policy(policies):
    from umv_lab.orchestrator.demand import Demand

    rep = parse_repertoire(_spec(policies), Path("t.yaml"))
    fsm, _ = _fsm(rep, 2)
    frame = _frame(np.zeros((2, 2)), 0.0)
    fsm.start(frame)
    fsm.node[:] = [fsm.names.index("idle"), fsm.names.index("follow")]
    fsm.elapsed[:] = 2.0  # past the settling second after the placement
    frame.state.joint_vel[:, JOINTS.index("q_w")] = [10.0, -20.0]
    torque, motor_speed = np.array([[0, 5.0, 0, 0], [0, 3.0, 0, 0]]), np.array([[1, 2, 3, 4.0], [0, 0, -9, 0]])
    frame.telemetry.update(torque=torque, motor_speed=motor_speed, peak_bus_current=np.array([4.0, 7.0]))

    class Backend:
        joint_names, motor_joints = JOINTS, MOTOR

    d = Demand()
    d.capture(fsm, frame, Backend())
    assert d.peaks["a"]["mech_power"] == 50.0 and d.peaks["a"]["regen_power"] == 0.0  # only idle runs policy a
    assert d.peaks["b"]["regen_power"] == 60.0 and d.peaks["b"]["motor_velocity"] == 9.0
    assert d.peaks["b"]["bus_current"] == 7.0


def test_domain_score_is_the_vote_of_the_nearest_samples():
    from umv_lab.orchestrator.domain import Domain

    x = np.array([[0.0], [0.1], [0.2], [0.3], [0.4], [2.0], [2.1], [2.2], [2.3], [2.4]])
    d = Domain(x, np.r_[np.ones(5), np.zeros(5)], np.ones(1))
    np.testing.assert_allclose(d.score_features(np.array([[0.2], [2.2], [1.0]])), [1.0, 0.0, 1.0])


def test_every_repertoire_file_is_yaml_with_a_header_comment():
    for name in available():
        text = (REPO_ROOT / "repertoires" / f"{name}.yaml").read_text()
        assert text.startswith("# ") and isinstance(yaml.safe_load(text), dict)


def test_the_cli_lists_and_refuses(capsys):
    from umv_lab.cli.main import main

    assert main(["orchestrate", "list"]) == 0
    out = capsys.readouterr().out
    assert all(f"\n{row:<4} " in out for row in ROWS) and "ready" in out
    waiting = [n for n in available() if load_repertoire(n).status() != "ready"]
    for name in waiting[:1]:  # a repertoire whose exports are missing says which, and runs nothing
        assert main(["orchestrate", name, "runs=1"]) == 1
        assert f"{name}: waiting for export/" in capsys.readouterr().out
    assert main(["orchestrate", "park_from_anywhere", "run=3"]) == 2
    assert "unknown option 'run' (did you mean 'runs'?)" in capsys.readouterr().err
    assert main(["orchestrate", "nope"]) == 2
    assert "unknown repertoire 'nope'" in capsys.readouterr().err
