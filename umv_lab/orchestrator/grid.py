"""Park from anywhere (Table 1 row 26): an occupancy grid built from the world's boxes and a grid search for
collision-free paths to the parking pose.

The search is Dijkstra's algorithm run once from the goal over the free cells (8-connected, each move costing
its length, more near obstacles), which gives every cell its cost to the goal; a robot's path is then a descent
of that field from its cell, done for all robots at once. This is the grid search an A* per robot would do,
shared by every start (the world and goal are the same for all robots), so that a robot entering the parking
node mid-run gets its path inside the step without a per-robot search.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from umv_lab.orchestrator.world import GridSpec, Rect

NEIGHBOURS = np.array([(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)])
CLEARANCE_M = 1.0  # m: moves closer than this to an (inflated) obstacle cost up to 1 + CLEARANCE_COST times more
CLEARANCE_COST = 2.0
APPROACH_M = 1.0  # m: the path reaches the parking pose along its heading from this far behind it


@dataclass
class OccupancyGrid:
    """Cells ``(nx, ny)`` of size ``resolution`` from ``origin`` (the centre of cell (0, 0)); ``occupied`` is true
    inside a box grown by ``inflate`` (the robot's half footprint) and outside the bounds."""

    origin: np.ndarray
    resolution: float
    occupied: np.ndarray
    clearance: np.ndarray  # distance [m] of each free cell to the nearest occupied one

    @classmethod
    def from_boxes(cls, spec: GridSpec, boxes: tuple[Rect, ...]) -> OccupancyGrid:
        """The grid of ``spec`` with every box (a table, an obstacle) inflated by ``spec.inflate``."""
        (x0, x1), (y0, y1) = spec.bounds
        r = spec.resolution
        nx, ny = round((x1 - x0) / r) + 1, round((y1 - y0) / r) + 1
        origin = np.array([x0, y0])
        gx, gy = np.meshgrid(x0 + r * np.arange(nx), y0 + r * np.arange(ny), indexing="ij")
        points = np.stack((gx.reshape(-1), gy.reshape(-1)), 1)
        occupied = np.zeros(len(points), dtype=bool)
        for b in boxes:
            occupied |= b.contains(points, spec.inflate)
        occupied = occupied.reshape(nx, ny)
        edge = max(1, math.ceil(spec.inflate / r))  # the bounds are walls, inflated like the boxes
        occupied[:edge, :] = occupied[-edge:, :] = True
        occupied[:, :edge] = occupied[:, -edge:] = True
        clearance = ndimage.distance_transform_edt(~occupied) * r
        return cls(origin, r, occupied, clearance)

    @property
    def shape(self) -> tuple[int, int]:
        return self.occupied.shape

    def cell(self, xy: np.ndarray) -> np.ndarray:
        """Integer cells ``(N, 2)`` of world points ``(N, 2)``, clipped to the grid."""
        ij = np.rint((np.asarray(xy) - self.origin) / self.resolution).astype(int)
        return np.clip(ij, 0, np.array(self.shape) - 1)

    def point(self, ij: np.ndarray) -> np.ndarray:
        """World centres ``(..., 2)`` of cells ``(..., 2)``."""
        return self.origin + np.asarray(ij) * self.resolution

    def free(self, xy: np.ndarray, clearance: float = 0.0) -> np.ndarray:
        """``(N,)``: the cells of points ``(N, 2)`` are free with at least ``clearance`` [m] to an obstacle."""
        ij = self.cell(xy)
        return self.clearance[ij[:, 0], ij[:, 1]] > clearance

    def nearest_free(self, ij: np.ndarray) -> np.ndarray:
        """The nearest free cell ``(N, 2)`` of each cell ``(N, 2)`` (itself when free)."""
        _, idx = ndimage.distance_transform_edt(self.occupied, return_indices=True)
        return np.stack((idx[0][ij[:, 0], ij[:, 1]], idx[1][ij[:, 0], ij[:, 1]]), 1)


def cost_to_go(grid: OccupancyGrid, goal_xy: np.ndarray) -> np.ndarray:
    """Cost [m] ``(nx, ny)`` of the cheapest 8-connected path from every free cell to ``goal_xy`` (inf: none)."""
    nx, ny = grid.shape
    free = ~grid.occupied
    index = np.arange(nx * ny).reshape(nx, ny)
    weight = 1.0 + CLEARANCE_COST * np.clip((CLEARANCE_M - grid.clearance) / CLEARANCE_M, 0.0, 1.0)
    rows, cols, vals = [], [], []
    for di, dj in NEIGHBOURS:
        a = (slice(max(0, -di), nx - max(0, di)), slice(max(0, -dj), ny - max(0, dj)))
        b = (slice(max(0, di), nx - max(0, -di)), slice(max(0, dj), ny - max(0, -dj)))
        ok = free[a] & free[b]
        length = grid.resolution * math.hypot(di, dj)
        rows.append(index[a][ok])
        cols.append(index[b][ok])
        vals.append(length * 0.5 * (weight[a][ok] + weight[b][ok]))
    graph = coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(nx * ny,) * 2)
    goal = grid.nearest_free(grid.cell(np.asarray(goal_xy, dtype=np.float64).reshape(1, 2)))[0]
    dist = dijkstra(graph.tocsr(), directed=True, indices=int(index[goal[0], goal[1]]))
    return dist.reshape(nx, ny)


def descend(
    grid: OccupancyGrid, field: np.ndarray, starts_xy: np.ndarray, max_cells: int
) -> tuple[np.ndarray, np.ndarray]:
    """Paths ``(N, max_cells, 2)`` [m] down ``field`` from ``starts (N, 2)`` for all robots at once, and their lengths
    ``(N,)`` in points (the rest of a row repeats its last point). A start in an occupied cell begins at the
    nearest free one; a start without a path to the goal (field inf) stays where it is."""
    n = len(starts_xy)
    ij = grid.nearest_free(grid.cell(starts_xy))
    nx, ny = grid.shape
    padded = np.pad(field, 1, constant_values=np.inf)
    out = np.zeros((n, max_cells, 2), dtype=int)
    length = np.ones(n, dtype=int)
    out[:, 0] = ij
    moving = np.isfinite(field[ij[:, 0], ij[:, 1]])
    for k in range(1, max_cells):
        here = padded[ij[:, 0] + 1, ij[:, 1] + 1]
        cand = ij[:, None, :] + NEIGHBOURS[None]  # (N, 8, 2)
        vals = padded[cand[..., 0] + 1, cand[..., 1] + 1]
        best = np.argmin(vals, axis=1)
        step = moving & (vals[np.arange(n), best] < here)
        ij = np.where(step[:, None], cand[np.arange(n), best], ij)
        ij = np.clip(ij, 0, [nx - 1, ny - 1])
        out[:, k] = ij
        length += step
        moving = step
    return grid.point(out), length


@dataclass
class ParkingPlan:
    """Everything the path sources need: the grid, the cost-to-go field of the approach point, the goal pose."""

    grid: OccupancyGrid
    field: np.ndarray
    goal: np.ndarray  # (3,) x, y, yaw
    approach: np.ndarray  # (2,) the point APPROACH_M behind the goal along its heading

    @classmethod
    def build(cls, spec: GridSpec, obstacles: tuple[Rect, ...], goal: tuple[float, float, float]) -> ParkingPlan:
        """Grid from the boxes, Dijkstra from the approach point (the goal's heading is reached on a straight)."""
        grid = OccupancyGrid.from_boxes(spec, obstacles)
        g = np.asarray(goal, dtype=np.float64)
        approach = g[:2] - APPROACH_M * np.array([math.cos(g[2]), math.sin(g[2])])
        return cls(grid, cost_to_go(grid, approach), g, approach)

    def paths(self, starts_xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Paths ``(N, P, 2)`` and lengths ``(N,)`` from each start down the field to the approach point, then on to
        the goal."""
        nx, ny = self.grid.shape
        pts, length = descend(self.grid, self.field, starts_xy, 2 * (nx + ny))
        n, p = pts.shape[:2]
        steps = max(1, round(APPROACH_M / self.grid.resolution))
        tail = self.approach + np.linspace(0.0, 1.0, steps + 1)[1:, None] * (self.goal[:2] - self.approach)
        out = np.concatenate((pts, np.repeat(tail[None], n, 0)), 1)
        rows = np.arange(n)
        # move each path's tail (the straight) right after its last point; the rest repeats the goal
        idx = np.minimum(np.arange(p + steps)[None], (length + steps - 1)[:, None])
        body = np.arange(p + steps)[None] < length[:, None]
        src = np.where(body, idx, p + (idx - length[:, None]))
        src = np.clip(src, 0, p + steps - 1)
        return out[rows[:, None], src], length + steps
