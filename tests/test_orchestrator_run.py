"""The orchestrator with physics: park from anywhere with the shipped drive policy in MuJoCo (per-run lines, the
recording, the picture), the training simulator as backend, the domain check and the demand profile."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from umv_lab.cli.main import main
from umv_lab.orchestrator.graph import load_repertoire
from umv_lab.orchestrator.runner import prepare, run_batch


@pytest.fixture(scope="module")
def park(tmp_path_factory):
    """``umv orchestrate park_from_anywhere runs=2`` with a recording, a picture and the summary JSON."""
    d = tmp_path_factory.mktemp("park")
    files = [f"record={d / 'park.npz'}", f"snapshot={d / 'park.png'}", f"out={d / 'park.json'}"]
    args = ["orchestrate", "park_from_anywhere", "runs=2", "seed=1", *files]
    return d, main(args)


def test_park_from_anywhere_parks_the_shipped_drive_policy(park, capsys):
    d, code = park
    assert code == 0
    summary = json.loads((d / "park.json").read_text())
    assert summary["runs"] == 2 and summary["successes"] == 2, summary["runs_detail"]
    for run in summary["runs_detail"]:
        assert run["success"] and run["switches"] == 1 and 3.0 < run["time"] < 40.0
    assert (d / "park.png").stat().st_size > 10_000


def test_the_recording_holds_the_runs_and_their_switches(park, tmp_path):
    from umv_lab.orchestrator.recording import write_rrd
    from umv_lab.replay.episode import Episode

    d, _ = park
    ep = Episode.load(d / "park.npz")
    assert ep.meta["env_ids"] == [0, 1] and ep.meta["nodes"] == ["park", "parked"]
    assert ep["body_pos"].shape[1:] == (2, 6, 3) and ep["command.twist"].shape[1:] == (2, 2)
    assert {run for _, run, text in ep.meta["switches"] if text == "park->parked: now parked"} == {0, 1}
    node = ep["command.fsm"][:, :, 0]
    assert node[0].tolist() == [0, 0] and (node[-1] == 1).all()  # the node plot: park, then parked
    rep = load_repertoire("park_from_anywhere")
    from umv_lab.orchestrator.grid import ParkingPlan

    plan = ParkingPlan.build(rep.world.grid, rep.world.boxes, rep.world.parking["pose"])
    out = write_rrd(ep, tmp_path / "park.rrd", rep, plan)
    assert out.stat().st_size > 50_000


def test_the_training_simulator_runs_the_same_graph():
    rep = load_repertoire("drive_joystick")
    rep = dataclasses.replace(rep, seconds=2.5)
    p = prepare(rep, 2, backend="newton")
    run_batch(p, np.random.default_rng(0), progress=False)
    frame = p.backend.frame()
    assert (p.fsm.status == 1).all() or (p.fsm.elapsed >= 2.5 - 1e-6).all()
    assert (frame.lin_vel_b[:, 0] > 0.5).all()  # the joystick's 1 m/s, tracked in Newton
    np.testing.assert_allclose(p.backend.sim.actuator.kp.numpy(), p.fsm.kp, rtol=1e-6)  # the policy's gains per world


def test_domain_check_reports_the_edge_and_saves_its_domain(tmp_path):
    from umv_lab.orchestrator.domain import check, load_domains, report_lines, save_domains

    rep = dataclasses.replace(load_repertoire("park_from_anywhere"), seconds=25.0)
    report, domains = check(rep, runs=2, samples=8, seconds=1.0, seed=2)
    (row,) = report
    assert row["edge"] == "park->parked" and row["end_states"] >= 1
    assert 0.0 <= row["inside"] <= 1.0 and 0.0 <= row["domain_success"] <= 1.0
    assert "park->parked" in "\n".join(report_lines(rep, report))
    back = load_domains(save_domains(domains, tmp_path / "domains.npz"))
    np.testing.assert_array_equal(back["parked"].samples, domains["parked"].samples)


def test_demand_profile_of_the_drive_policy(tmp_path, capsys):
    code = main(["orchestrate", "demand=drive_joystick", "runs=2", "seconds=4", f"out={tmp_path}"])
    assert code == 0
    data = json.loads((tmp_path / "demand.json").read_text())
    drive = data["simulation"]["drive"]
    assert drive["motor_velocity"] > 10.0 and drive["mech_power"] > 1.0 and drive["steps"] > 100
    assert data["hardware_stated"]["kip_up"]["mech_power"] == 4600.0
    assert (tmp_path / "demand_radar.png").stat().st_size > 10_000
    assert "| drive | simulation: drive_joystick |" in (tmp_path / "demand.md").read_text()
