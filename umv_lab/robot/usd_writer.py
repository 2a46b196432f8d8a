"""Deterministic generator of the UMV USD assets (``assets/usd/umv_{locked,yoll}_{box,mesh}_head.usda``).

Each file holds one articulation ``/umv`` authored with UsdPhysics (RigidBodyAPI + MassAPI per link,
CollisionAPI on the collision prims, RevoluteJoints with limits in degrees and angular DriveAPI on
actuated joints) plus Newton extensions (NewtonJointAPI armature/friction/velocity limit,
NewtonMeshCollisionAPI ``maxHullVertices = -1``, NewtonMaterialAPI contact stiffness/damping) and
MuJoCo per-geom attributes on the tyres (``mjc:solref``, ``mjc:solimp``, ``mjc:priority``; read into
``model.mujoco.*`` by Newton when ``SolverMuJoCo.register_custom_attributes`` ran before ``add_usd``).
Collision model as in the paper's Fig. S3B: tyres, bike frame and head collide; neck, fork and Yoll
bracket carry visual geometry only. Mesh vertices are rounded to 1e-6 m, other numbers to 7
significant digits, and prims are written in a fixed order: the files are byte-identical on every run.

    python -m umv_lab.robot.usd_writer [out_dir]     # default: <repo>/assets/usd
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import newton_usd_schemas  # noqa: F401  (registers the Newton USD schemas)
import numpy as np
from pxr import Gf, Sdf, Usd, UsdGeom, UsdPhysics, UsdShade, Vt

from umv_lab.robot import meshes, transmission
from umv_lab.robot.assets import ASSET_DIR, file_name
from umv_lab.robot.params import HEADS, NOMINAL_FORMULATION, PD_GAINS, UMV, VERSIONS, actuated_joints
from umv_lab.robot.types import ContactParams, JointParams, LinkParams, RobotParams

DEFAULT_OUT_DIR = ASSET_DIR
ROOT = "/umv"
DIGITS = 6  # mesh vertices are rounded to 1e-6 m
SIGNIFICANT = 7  # other numbers to 7 significant digits (what a USD float holds)


def _r(x: float) -> float:
    return float(f"{float(x):.{SIGNIFICANT}g}") + 0.0  # + 0.0 turns -0.0 into 0.0


def _vec(v) -> Gf.Vec3f:
    return Gf.Vec3f(*(_r(c) for c in v))


def _quat(wxyz) -> Gf.Quatf:
    w, x, y, z = (_r(c) for c in wxyz)
    return Gf.Quatf(w, Gf.Vec3f(x, y, z))


def _quat_y(angle: float) -> tuple[float, float, float, float]:
    return math.cos(angle / 2.0), 0.0, math.sin(angle / 2.0), 0.0


def _place(prim: Usd.Prim, translate, scale=None, pitch: float = 0.0) -> None:
    """Author translate [, orient about y] [, scale] ops in this fixed order."""
    xf = UsdGeom.Xformable(prim)
    xf.AddTranslateOp().Set(Gf.Vec3d(*(_r(c) for c in translate)))
    if pitch:
        xf.AddOrientOp().Set(_quat(_quat_y(pitch)))
    if scale is not None:
        xf.AddScaleOp().Set(_vec(scale))


def _material(stage: Usd.Stage, name: str, contact: ContactParams) -> UsdShade.Material:
    """A physics material: UsdPhysics friction plus Newton contact stiffness/damping when given."""
    mat = UsdShade.Material.Define(stage, f"{ROOT}/materials/{name}")
    api = UsdPhysics.MaterialAPI.Apply(mat.GetPrim())
    api.CreateStaticFrictionAttr(_r(contact.friction))
    api.CreateDynamicFrictionAttr(_r(contact.friction))
    api.CreateRestitutionAttr(0.0)
    if contact.ke is not None and contact.kd is not None:
        prim = mat.GetPrim()
        prim.ApplyAPI("NewtonMaterialAPI")
        prim.GetAttribute("newton:contactStiffness").Set(_r(contact.ke))
        prim.GetAttribute("newton:contactDamping").Set(_r(contact.kd))
    return mat


def _collider(prim: Usd.Prim, material: UsdShade.Material, contact: ContactParams) -> None:
    """Make ``prim`` a collider bound to ``material``; author MuJoCo geom attributes when given."""
    UsdPhysics.CollisionAPI.Apply(prim)
    binding = UsdShade.MaterialBindingAPI.Apply(prim)
    binding.Bind(material, UsdShade.Tokens.weakerThanDescendants, "physics")
    doubles = Sdf.ValueTypeNames.DoubleArray
    if contact.solref is not None:
        _custom(prim, "mjc:solref", doubles, Vt.DoubleArray([_r(v) for v in contact.solref]))
    if contact.solimp is not None:
        _custom(prim, "mjc:solimp", doubles, Vt.DoubleArray([_r(v) for v in contact.solimp]))
    if contact.priority:
        _custom(prim, "mjc:priority", Sdf.ValueTypeNames.Int, int(contact.priority))


def _custom(prim: Usd.Prim, name: str, type_name, value) -> None:
    prim.CreateAttribute(name, type_name, custom=True, variability=Sdf.VariabilityUniform).Set(value)


def _cube(stage: Usd.Stage, path: str, center_local, size) -> Usd.Prim:
    cube = UsdGeom.Cube.Define(stage, path)
    cube.CreateSizeAttr(1.0)
    cube.CreateExtentAttr([Gf.Vec3f(-0.5, -0.5, -0.5), Gf.Vec3f(0.5, 0.5, 0.5)])
    _place(cube.GetPrim(), center_local, scale=size)
    return cube.GetPrim()


def _mesh(stage: Usd.Stage, path: str, mesh, translate) -> Usd.Prim:
    """A convex collision mesh (vertices rounded to 1e-6), hull kept whole by Newton/MuJoCo."""
    geom = UsdGeom.Mesh.Define(stage, path)
    points = np.round(np.asarray(mesh.vertices, dtype=np.float64), DIGITS) + 0.0
    geom.CreatePointsAttr(Vt.Vec3fArray([Gf.Vec3f(*p) for p in points.tolist()]))
    geom.CreateFaceVertexCountsAttr(Vt.IntArray([3] * len(mesh.faces)))
    geom.CreateFaceVertexIndicesAttr(Vt.IntArray(np.asarray(mesh.faces, dtype=np.int64).ravel().tolist()))
    geom.CreateExtentAttr([Gf.Vec3f(*points.min(axis=0)), Gf.Vec3f(*points.max(axis=0))])
    geom.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
    geom.CreateDoubleSidedAttr(False)
    _place(geom.GetPrim(), translate)
    prim = geom.GetPrim()
    UsdPhysics.MeshCollisionAPI.Apply(prim).CreateApproximationAttr(UsdPhysics.Tokens.convexHull)
    prim.ApplyAPI("NewtonMeshCollisionAPI")
    prim.GetAttribute("newton:maxHullVertices").Set(-1)
    return prim


def _link(stage: Usd.Stage, link: LinkParams) -> Usd.Prim:
    """Rigid body Xform at the link origin with explicit mass properties."""
    xform = UsdGeom.Xform.Define(stage, f"{ROOT}/{link.name}")
    prim = xform.GetPrim()
    _place(prim, link.origin)
    UsdPhysics.RigidBodyAPI.Apply(prim)
    mass = UsdPhysics.MassAPI.Apply(prim)
    diag, quat = link.principal_inertia()
    mass.CreateMassAttr(_r(link.mass))
    mass.CreateCenterOfMassAttr(_vec(link.com_local))
    mass.CreateDiagonalInertiaAttr(_vec(diag))
    mass.CreatePrincipalAxesAttr(_quat(quat))
    return prim


def _local(p, link: LinkParams) -> tuple[float, float, float]:
    return tuple(float(a - b) for a, b in zip(p, link.origin, strict=True))


def _joint(
    stage: Usd.Stage,
    joint: JointParams,
    links: dict[str, LinkParams],
    stall_torques: dict[str, float],
    stop_solref: tuple[float, float],
) -> None:
    """Revolute joint whose frame has its X/Y/Z axis along ``joint.axis`` (a pitch about y or none).

    An actuated joint gets an angular drive with the nominal PD gains and its single-joint stall torque.
    """
    rev = UsdPhysics.RevoluteJoint.Define(stage, f"{ROOT}/joints/{joint.name}")
    ax, _, az = joint.axis
    if abs(joint.axis[1]) > 0.999999:
        token, rot = "Y", (1.0, 0.0, 0.0, 0.0)
    elif abs(az) > abs(ax):  # mostly vertical: Z turned by a pitch about y
        token, rot = "Z", _quat_y(math.atan2(ax, az))
    else:  # mostly horizontal: X turned by a pitch about y
        token, rot = "X", _quat_y(math.atan2(-az, ax))
    parent, child = links[joint.parent], links[joint.child]
    rev.CreateBody0Rel().SetTargets([Sdf.Path(f"{ROOT}/{parent.name}")])
    rev.CreateBody1Rel().SetTargets([Sdf.Path(f"{ROOT}/{child.name}")])
    rev.CreateLocalPos0Attr(_vec(_local(joint.anchor, parent)))
    rev.CreateLocalRot0Attr(_quat(rot))
    rev.CreateLocalPos1Attr(_vec(_local(joint.anchor, child)))
    rev.CreateLocalRot1Attr(_quat(rot))
    rev.CreateAxisAttr(token)
    prim = rev.GetPrim()
    if joint.limited:
        rev.CreateLowerLimitAttr(_r(math.degrees(joint.lower)))
        rev.CreateUpperLimitAttr(_r(math.degrees(joint.upper)))
        _custom(prim, "mjc:solreflimit", Sdf.ValueTypeNames.DoubleArray, Vt.DoubleArray(list(stop_solref)))
    prim.ApplyAPI("NewtonJointAPI")
    prim.GetAttribute("newton:armature").Set(_r(joint.armature))
    prim.GetAttribute("newton:friction").Set(_r(joint.friction))
    if joint.actuated:
        prim.GetAttribute("newton:velocityLimit").Set(_r(math.degrees(joint.velocity_limit)))
        gains = PD_GAINS[NOMINAL_FORMULATION][joint.name]
        drive = UsdPhysics.DriveAPI.Apply(prim, "angular")
        drive.CreateTypeAttr(UsdPhysics.Tokens.force)
        drive.CreateStiffnessAttr(_r(math.radians(gains.stiffness)))  # USD: per degree
        drive.CreateDampingAttr(_r(math.radians(gains.damping)))
        drive.CreateMaxForceAttr(_r(stall_torques[joint.name]))
        drive.CreateTargetPositionAttr(0.0)
        drive.CreateTargetVelocityAttr(0.0)


def _visual_cylinder(
    stage: Usd.Stage, path: str, center_local, radius: float, height: float, axis: str, pitch: float
) -> None:
    cyl = UsdGeom.Cylinder.Define(stage, path)
    cyl.CreateRadiusAttr(_r(radius))
    cyl.CreateHeightAttr(_r(height))
    cyl.CreateAxisAttr(axis)
    half = [radius, radius, radius]
    half["XYZ".index(axis)] = height / 2.0
    cyl.CreateExtentAttr([_vec([-h for h in half]), _vec(half)])
    _place(cyl.GetPrim(), center_local, pitch=pitch)


def build_stage(version: str, head: str, robot: RobotParams = UMV) -> Usd.Stage:
    """In-memory stage of the UMV ``version`` ("locked"/"yoll") with the ``head`` ("box"/"mesh")."""
    if version not in VERSIONS:
        raise ValueError(f"unknown robot version '{version}'; valid: {', '.join(VERSIONS)}")
    if head not in HEADS:
        raise ValueError(f"unknown head '{head}'; valid: {', '.join(HEADS)}")
    stage = Usd.Stage.CreateInMemory()
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    UsdPhysics.SetStageKilogramsPerUnit(stage, 1.0)
    root = UsdGeom.Xform.Define(stage, ROOT).GetPrim()
    stage.SetDefaultPrim(root)
    root.SetDocumentation(
        f"UMV bicycle robot, {version} version, {head} head (serial representation; fins and tie rods "
        "omitted). Generated by umv_lab.robot.usd_writer from umv_lab/robot/params.py: do not edit."
    )
    UsdPhysics.ArticulationRootAPI.Apply(root)
    root.ApplyAPI("NewtonArticulationRootAPI")
    root.GetAttribute("newton:selfCollisionEnabled").Set(False)  # a front wheel on the frame locks steering
    UsdGeom.Scope.Define(stage, f"{ROOT}/materials")
    tyre_mat = _material(stage, "tyre", robot.tyre_contact)
    body_mat = _material(stage, "body", robot.body_contact)

    links = {link.name: link for link in robot.links_for(version)}
    for link in links.values():
        _link(stage, link)
    bike, head_link = links["bike"], links["head"]
    for box in robot.frame_boxes:
        prim = _cube(stage, f"{ROOT}/bike/collision_{box.name}", _local(box.center, bike), box.size)
        _collider(prim, body_mat, robot.body_contact)
    tyre = meshes.tyre_mesh(robot.tyre)
    for name in ("rear_wheel", "front_wheel"):
        prim = _mesh(stage, f"{ROOT}/{name}/collision_tyre", tyre, (0.0, 0.0, 0.0))
        _collider(prim, tyre_mat, robot.tyre_contact)
    head_center = _local(robot.head_box.center, head_link)
    if head == "box":
        prim = _cube(stage, f"{ROOT}/head/collision_head", head_center, robot.head_box.size)
        _collider(prim, body_mat, robot.body_contact)
    else:
        for part_name, part in meshes.head_cage_parts(robot.head_box, robot.head_cage):
            prim = _mesh(stage, f"{ROOT}/head/collision_{part_name}", part, head_center)
            _collider(prim, body_mat, robot.body_contact)
    _visuals(stage, links)

    UsdGeom.Scope.Define(stage, f"{ROOT}/joints")
    actuated = actuated_joints(version)
    groups = robot.groups_for(version)
    stall = {j: transmission.stall_torque(groups, actuated, j) for j in actuated}
    for joint in robot.joints_for(version):
        _joint(stage, joint, links, stall, robot.joint_stop_solref)
    return stage


def _visuals(stage: Usd.Stage, links: dict[str, LinkParams]) -> None:
    """Visual-only geometry of the parts without colliders (neck, fork, mast, Yoll bracket)."""
    for link_name, part_name, axis in (("neck", "tube", "X"), ("fork", "legs", "Z"), ("fork", "steerer", "Z")):
        link = links[link_name]
        part = next(p for p in link.parts if p.name == part_name)
        radius = part.size[0] if part.shape == "cylinder" else part.size[0] / 2.0
        height = part.size[2]
        _visual_cylinder(
            stage, f"{ROOT}/{link_name}/visual_{part_name}", _local(part.center, link), radius, height, axis, part.pitch
        )
    boxes = [("bike", "mast"), ("yoll" if "yoll" in links else "bike", "bracket")]
    for link_name, part_name in boxes:
        link = links[link_name]
        part = next(p for p in link.parts if p.name == part_name)
        _cube(stage, f"{ROOT}/{link_name}/visual_{part.name}", _local(part.center, link), part.size)


def usda_text(version: str, head: str) -> str:
    """The .usda text of one asset."""
    stage = build_stage(version, head)  # keep the stage alive while its layer is exported
    return stage.GetRootLayer().ExportToString()


def write_assets(out_dir: Path = DEFAULT_OUT_DIR) -> list[Path]:
    """Write the four assets into ``out_dir`` and return their paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for version in VERSIONS:
        for head in HEADS:
            path = out_dir / file_name(version, head)
            path.write_bytes(usda_text(version, head).encode("utf-8"))
            paths.append(path)
    return paths


def main(argv: list[str] | None = None) -> None:
    """Command-line entry: regenerate the assets (default ``<repo>/assets/usd``)."""
    args = sys.argv[1:] if argv is None else argv
    for path in write_assets(Path(args[0]) if args else DEFAULT_OUT_DIR):
        print(path)


if __name__ == "__main__":
    main()
