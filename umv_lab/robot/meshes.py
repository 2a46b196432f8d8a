"""Collision meshes of the UMV: the convex tyre and the roll-cage head (trimesh, built analytically).

Every mesh is built from closed-form vertex positions in a fixed order, so it is identical on every
run. The roll-cage head is a union of convex parts (its exact convex decomposition), so no coacd run
is needed; each part is checked convex by the tests. The box head and frame are USD ``Cube`` prims.
"""

from __future__ import annotations

import math

import numpy as np
import trimesh

from umv_lab.robot.params import Box, HeadCageParams, TyreParams


def _oriented(vertices: np.ndarray, faces: np.ndarray) -> trimesh.Trimesh:
    """Trimesh of a closed surface with outward-facing triangles."""
    mesh = trimesh.Trimesh(np.asarray(vertices, dtype=np.float64), np.asarray(faces, dtype=np.int64), process=False)
    if mesh.volume < 0.0:
        mesh = trimesh.Trimesh(mesh.vertices, mesh.faces[:, ::-1], process=False)
    return mesh


def _fan(ring: list[int]) -> list[tuple[int, int, int]]:
    return [(ring[0], ring[k], ring[k + 1]) for k in range(1, len(ring) - 1)]


def tyre_mesh(tyre: TyreParams) -> trimesh.Trimesh:
    """Convex tyre in the wheel frame (axle along y): the outer half of a torus plus two flat sides.

    The tread's cross-section is a half circle of ``profile_radius`` whose apex lies at ``radius``;
    ``sections`` x ``profile_points`` vertices, all of them extreme points of the hull.
    """
    n, p = tyre.sections, tyre.profile_points
    centre = tyre.radius - tyre.profile_radius
    vertices = []
    for k in range(n):
        theta = 2.0 * math.pi * k / n
        for j in range(p):
            phi = -math.pi / 2.0 + math.pi * j / (p - 1)
            rho = centre + tyre.profile_radius * math.cos(phi)
            y = tyre.profile_radius * math.sin(phi)
            vertices.append((rho * math.cos(theta), y, rho * math.sin(theta)))
    faces = []
    for k in range(n):
        a, b = k * p, ((k + 1) % n) * p
        for j in range(p - 1):
            faces += [(a + j, b + j, b + j + 1), (a + j, b + j + 1, a + j + 1)]
    faces += [f[::-1] for f in _fan([k * p for k in range(n)])]  # side wall at y = -profile_radius
    faces += _fan([k * p + p - 1 for k in range(n)])  # side wall at y = +profile_radius
    return _oriented(np.array(vertices), np.array(faces))


def convex_prism(polygon_xz: list[tuple[float, float]], y0: float, y1: float) -> trimesh.Trimesh:
    """Extrude a convex polygon of the x-z plane (vertices in order) between y0 and y1."""
    n = len(polygon_xz)
    vertices = [(x, y, z) for y in (y0, y1) for x, z in polygon_xz]
    faces = []
    for i in range(n):
        j = (i + 1) % n
        faces += [(i, j, n + j), (i, n + j, n + i)]
    faces += [f[::-1] for f in _fan(list(range(n)))]
    faces += _fan(list(range(n, 2 * n)))
    return _oriented(np.array(vertices), np.array(faces))


def _bar(a: tuple[float, float], b: tuple[float, float], width: float) -> list[tuple[float, float]]:
    """Rectangle of ``width`` around the segment a-b in the x-z plane."""
    dx, dz = b[0] - a[0], b[1] - a[1]
    length = math.hypot(dx, dz)
    nx, nz = -dz / length * width / 2.0, dx / length * width / 2.0
    return [(a[0] - nx, a[1] - nz), (b[0] - nx, b[1] - nz), (b[0] + nx, b[1] + nz), (a[0] + nx, a[1] + nz)]


def head_cage_parts(head: Box, cage: HeadCageParams) -> list[tuple[str, trimesh.Trimesh]]:
    """Convex parts of the roll-cage head, in a frame at the head box centre, named for USD prims.

    Two side pods with a slot between them (where the neck enters), a deck across their tops, and
    two roll hoops (front post, top rail, rear post) standing on the deck; fits inside ``head``.
    """
    lx, wy, hz = (s / 2.0 for s in head.size)
    c, b = cage.chamfer, cage.hoop_bar
    pod_top = -hz + cage.pod_height
    deck_top = pod_top + cage.deck_thickness
    pod = [(-lx + c, -hz), (lx - c, -hz), (lx, -hz + c), (lx, pod_top), (-lx, pod_top), (-lx, -hz + c)]
    deck = [(-lx, pod_top), (lx, pod_top), (lx - c, deck_top), (-lx + c, deck_top)]
    rail_x, rail_z = lx - cage.hoop_inset, hz - b / 2.0
    foot_x = lx - b / 2.0
    bars = {
        "front_post": _bar((foot_x, pod_top), (rail_x, rail_z), b),
        "top_rail": _bar((-rail_x, rail_z), (rail_x, rail_z), b),
        "rear_post": _bar((-rail_x, rail_z), (-foot_x, pod_top), b),
    }
    parts = [
        ("pod_left", convex_prism(pod, wy - cage.pod_width, wy)),
        ("pod_right", convex_prism(pod, -wy, -wy + cage.pod_width)),
        ("deck", convex_prism(deck, -wy, wy)),
    ]
    for side, y in (("left", wy - b / 2.0), ("right", -wy + b / 2.0)):
        for name, polygon in bars.items():
            parts.append((f"hoop_{side}_{name}", convex_prism(polygon, y - b / 2.0, y + b / 2.0)))
    return parts
