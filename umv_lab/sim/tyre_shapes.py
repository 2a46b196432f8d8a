"""The tyre's collision shape in the training scene: the asset's convex mesh, or a primitive in its place.

The paper compared a cylinder, a torus and a convex mesh and kept the mesh (Sim-to-real, wheel model). MuJoCo
has no torus, so ``capsules`` stands in for it: a ring of capsules whose axes form a regular polygon on the
tread's centre circle, each as thick as the tread (radius ``profile_radius``); the rolling radius dips by
``(R - r) (1 - cos(pi / n))`` between capsules (0.6 mm at 32). ``cylinder`` is the tyre's outer radius over the
tread's width (flat tread, sharp edges). The replacement keeps the mesh shape's material, contact parameters
and MuJoCo custom attributes, and adds no mass (the wheels' masses come from the asset's mass properties).
``docs/benchmarks.md`` prices each and measures what it changes.
"""

from __future__ import annotations

import math
from dataclasses import replace

import newton
import warp as wp

from umv_lab.robot.types import TyreParams
from umv_lab.sim.config import TYRE_SHAPES

TYRE_SHAPE_LABEL = "collision_tyre"
SHAPE_FREQUENCY = newton.Model.AttributeFrequency.SHAPE


def _tyre_shapes(builder: newton.ModelBuilder) -> list[int]:
    return [i for i, label in enumerate(builder.shape_label) if label.rsplit("/", 1)[-1] == TYRE_SHAPE_LABEL]


def _copy_shape_attributes(builder: newton.ModelBuilder, src: int, dst: int) -> None:
    """Give shape ``dst`` the per-shape MuJoCo custom attributes (solref, solimp, priority, ...) of ``src``."""
    for attr in builder.custom_attributes.values():
        if attr.frequency == SHAPE_FREQUENCY and attr.values is not None and src in attr.values:
            attr.values[dst] = attr.values[src]


def _copy_collision_filters(builder: newton.ModelBuilder, src: int, dst: int) -> None:
    """Exclude shape ``dst`` from every pair that ``src`` is excluded from (the robot's self-collision filter)."""
    pairs = builder.shape_collision_filter_pairs
    for a, b in list(pairs):
        if src in (a, b):
            other = b if a == src else a
            pairs.append((min(other, dst), max(other, dst)))


def _axis_z_to_y() -> wp.quat:
    """Rotation that turns a primitive's z axis (Newton's cylinder and capsule axis) onto the axle (y)."""
    return wp.quat_from_axis_angle(wp.vec3(1.0, 0.0, 0.0), -0.5 * math.pi)


def _ring_capsule(tyre: TyreParams, k: int, n: int) -> tuple[wp.transform, float]:
    """Pose in the wheel frame and half length of capsule ``k`` of ``n``: tangent to the tread's centre
    circle (radius ``R - r``) in the wheel's x-z plane, its ends on the polygon's vertices."""
    rho = tyre.radius - tyre.profile_radius
    theta = 2.0 * math.pi * (k + 0.5) / n
    c = rho * math.cos(math.pi / n)  # the polygon side's midpoint
    centre = wp.vec3(c * math.cos(theta), 0.0, c * math.sin(theta))
    # the capsule's z axis onto the tangent (-sin theta, 0, cos theta): a rotation of -theta about y
    rot = wp.quat_from_axis_angle(wp.vec3(0.0, 1.0, 0.0), -theta)
    return wp.transform(centre, rot), rho * math.sin(math.pi / n)


def _convert(builder: newton.ModelBuilder, i: int, kind: newton.GeoType, xform: wp.transform, scale: tuple) -> None:
    """Turn shape ``i`` (the tyre mesh) into a primitive in place: same body, material and attributes."""
    builder.shape_type[i] = kind
    builder.shape_source[i] = None
    builder.shape_scale[i] = wp.vec3(*scale)
    builder.shape_transform[i] = xform
    if kind == newton.GeoType.CYLINDER:
        builder.shape_collision_radius[i] = math.hypot(scale[0], scale[1])
    else:  # capsule: radius + half length
        builder.shape_collision_radius[i] = scale[0] + scale[1]


def _retessellate(builder: newton.ModelBuilder, shapes: list[int], tyre: TyreParams) -> None:
    """Give the tyre shapes a convex mesh of ``tyre``'s tessellation (its whole hull kept)."""
    from umv_lab.robot.meshes import tyre_mesh

    tri = tyre_mesh(tyre)
    mesh = newton.Mesh(tri.vertices, tri.faces.ravel(), maxhullvert=-1, compute_inertia=False)
    for i in shapes:
        builder.shape_source[i] = mesh


def replace_tyres(
    builder: newton.ModelBuilder,
    tyre: TyreParams,
    shape: str,
    capsules: int = 32,
    sections: int = 0,
    profile_points: int = 0,
) -> None:
    """Replace the asset's tyre meshes in ``builder`` (one robot, before replication) by ``shape``. ``mesh`` keeps
    the asset's mesh unless ``sections`` or ``profile_points`` (non-zero) ask for another tessellation."""
    if shape not in TYRE_SHAPES:
        raise ValueError(f"unknown tyre shape '{shape}'; valid: {', '.join(TYRE_SHAPES)}")
    shapes = _tyre_shapes(builder)
    if shape == "mesh":
        if sections or profile_points:
            sections, profile_points = sections or tyre.sections, profile_points or tyre.profile_points
            _retessellate(builder, shapes, replace(tyre, sections=sections, profile_points=profile_points))
        return
    if not shapes:
        raise RuntimeError(f"robot asset has no '{TYRE_SHAPE_LABEL}' shapes to replace")
    for i in shapes:
        if shape == "cylinder":
            xform = wp.transform(wp.vec3(0.0, 0.0, 0.0), _axis_z_to_y())
            _convert(builder, i, newton.GeoType.CYLINDER, xform, (tyre.radius, tyre.profile_radius, 0.0))
            continue
        body, label = builder.shape_body[i], builder.shape_label[i]
        cfg = newton.ModelBuilder.ShapeConfig(
            mu=builder.shape_material_mu[i],
            ke=builder.shape_material_ke[i],
            kd=builder.shape_material_kd[i],
            density=0.0,
            gap=builder.shape_gap[i],
            margin=builder.shape_margin[i],
        )
        xform, half = _ring_capsule(tyre, 0, capsules)
        _convert(builder, i, newton.GeoType.CAPSULE, xform, (tyre.profile_radius, half, 0.0))
        for k in range(1, capsules):
            xform, half = _ring_capsule(tyre, k, capsules)
            j = builder.add_shape_capsule(
                body, xform=xform, radius=tyre.profile_radius, half_height=half, cfg=cfg, label=f"{label}_{k}"
            )
            _copy_shape_attributes(builder, i, j)
            _copy_collision_filters(builder, i, j)
