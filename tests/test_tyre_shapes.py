"""The tyre's collision shape options (``sim.tyre_shape``) and the fidelity probes that compare them."""

from __future__ import annotations

import math

import newton
import numpy as np
import pytest
import yaml

from umv_lab.config.loader import compose_task, read_run_config, sim_cfg
from umv_lab.errors import ConfigError
from umv_lab.robot.params import UMV
from umv_lab.sim.config import SimCfg
from umv_lab.sim.scene import _robot_builder

TYRE = UMV.tyre


def _tyre_shapes(builder: newton.ModelBuilder) -> dict[int, list[int]]:
    """Collision shapes of each wheel body."""
    wheels = [i for i, label in enumerate(builder.body_label) if label.rsplit("/", 1)[-1].endswith("_wheel")]
    return {b: [i for i, body in enumerate(builder.shape_body) if body == b] for b in wheels}


def test_cylinder_replaces_each_tyre_mesh_in_place_without_changing_mass():
    mesh, cyl = _robot_builder(SimCfg()), _robot_builder(SimCfg(tyre_shape="cylinder"))
    assert mesh.shape_count == cyl.shape_count
    for shapes in _tyre_shapes(cyl).values():
        (i,) = shapes
        assert cyl.shape_type[i] == newton.GeoType.CYLINDER
        assert np.allclose(cyl.shape_scale[i][:2], (TYRE.radius, TYRE.profile_radius))
        # the cylinder's axis (its z) lies along the axle (the wheel frame's y)
        axis = _rotate(np.asarray(cyl.shape_transform[i])[3:], np.array([0.0, 0.0, 1.0]))
        assert abs(abs(axis[1]) - 1.0) < 1e-6
    assert np.allclose(mesh.body_mass, cyl.body_mass)


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate ``v`` by the xyzw quaternion ``q``."""
    x, y, z, w = q
    u = np.array([x, y, z])
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def test_capsule_ring_lies_on_the_tread_circle_and_keeps_filters_attributes_and_mass():
    n = 16
    mesh, ring = _robot_builder(SimCfg()), _robot_builder(SimCfg(tyre_shape="capsules", tyre_capsules=n))
    assert ring.shape_count == mesh.shape_count + 2 * (n - 1)
    rho = TYRE.radius - TYRE.profile_radius
    solref = ring.custom_attributes["mujoco:solref"].values
    filters = set(ring.shape_collision_filter_pairs)
    frame = [i for i, body in enumerate(ring.shape_body) if ring.body_label[body].endswith("bike")]
    for shapes in _tyre_shapes(ring).values():
        assert len(shapes) == n
        ends = []
        for i in shapes:
            assert ring.shape_type[i] == newton.GeoType.CAPSULE
            radius, half = ring.shape_scale[i][0], ring.shape_scale[i][1]
            assert radius == pytest.approx(TYRE.profile_radius)
            t = np.asarray(ring.shape_transform[i])
            centre, axis = t[:3], _rotate(t[3:], np.array([0.0, 0.0, 1.0]))
            assert abs(centre[1]) < 1e-7 and abs(axis[1]) < 1e-6  # in the wheel's plane
            assert np.dot(centre, axis) == pytest.approx(0.0, abs=1e-7)  # tangent to the circle
            ends += [centre + half * axis, centre - half * axis]
            assert tuple(solref[i]) == pytest.approx(tuple(solref[shapes[0]]))
            assert all((min(f, i), max(f, i)) in filters for f in frame)  # never collides with its own frame
        # the capsules' ends are the polygon's vertices on the tread's centre circle: the outer surface reaches R
        assert np.allclose(np.linalg.norm(np.asarray(ends), axis=1), rho)
    assert np.allclose(mesh.body_mass, ring.body_mass)


def test_a_coarser_mesh_has_fewer_hull_vertices():
    coarse = _robot_builder(SimCfg(tyre_sections=16, tyre_profile_points=3))
    fine = _robot_builder(SimCfg())
    for shapes_c, shapes_f in zip(_tyre_shapes(coarse).values(), _tyre_shapes(fine).values(), strict=True):
        vc, vf = coarse.shape_source[shapes_c[0]].vertices, fine.shape_source[shapes_f[0]].vertices
        assert len(vc) == 16 * 3 < len(vf)
        assert np.linalg.norm(np.asarray(vc)[:, [0, 2]], axis=1).max() == pytest.approx(TYRE.radius, abs=1e-6)


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (["sim.tyre_shape=torus"], "valid: mesh, cylinder, capsules"),
        (["sim.tyre_shape=capsules", "sim.tyre_capsules=4"], "at least 8"),
        (["sim.tyre_sections=4"], "at least 8 sections"),
        (["sim.tyre_shape=cylinder", "sim.tyre_sections=32"], "give sim.tyre_shape=mesh"),
    ],
)
def test_bad_tyre_settings_are_config_errors_that_say_what_is_valid(overrides, message):
    from umv_lab.config.loader import apply_overrides

    cfg = apply_overrides(compose_task("drive"), overrides)
    with pytest.raises(ConfigError, match=message):
        sim_cfg(cfg)


def test_a_run_saved_before_a_sim_setting_existed_loads_with_its_default(tmp_path):
    cfg = compose_task("drive")
    del cfg["sim"]["tyre_shape"], cfg["sim"]["tyre_sections"]
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(cfg))
    loaded = read_run_config(tmp_path / "config.yaml")
    assert loaded["sim"]["tyre_shape"] == "mesh" and loaded["sim"]["tyre_sections"] == 0
    assert sim_cfg(loaded).tyre_shape == "mesh"


def test_fidelity_probes_tell_the_flat_cylinder_from_the_round_tread():
    from umv_lab.bench.fidelity import run_fidelity

    mesh, cyl = run_fidelity({"tyre_shape": "mesh"}), run_fidelity({"tyre_shape": "cylinder"})
    for probe in (mesh, cyl):
        for drop in probe["drop"]:
            assert drop["peak_wheel_force_n"] > 5.0 * 23.5 * 9.81  # an impact, not a rest load
            assert abs(drop["settled_root_offset_m"]) < 0.01  # back on its tyres at the spawn height
    assert mesh["roll"]["end_speed_m_s"] > 2.5  # keeps rolling on the velocity setpoint
    assert mesh["roll"]["axle_height_std_mm"] < 2.0
    # from the same small lean the bike on flat-treaded cylinders capsizes faster than on the round tread
    assert cyl["roll"]["end_lean_deg"] > mesh["roll"]["end_lean_deg"] + 10.0
    assert math.isfinite(cyl["roll"]["end_speed_m_s"])
