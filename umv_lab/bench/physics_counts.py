"""What the physics inside a task's env does, counted (``umv bench contacts``): the work the solver is given.

Runs the env with random actions (as the throughput benchmarks do) and, after every env step (the state of
its last physics substep), reads MuJoCo-Warp's own counters:

- geom pairs the collision driver may test per world (after contype/conaffinity and exclusions), and the
  pairs the broadphase passed on (``ncollision``);
- contacts per world (``nacon``) against the buffer (``naconmax`` / worlds), and which geom pairs they are
  between (wheel-ground, wheel-box, head-ground, ...: a pair that never touches is a pair to filter out);
- constraint rows per world (``nefc``) against ``njmax``;
- solver iterations used (``solver_niter``) against the cap, and how often the cap is hit.

The counts do not depend on the device: the CPU gives the same figures as the GPU for the same states.
"""

from __future__ import annotations

from collections import Counter
from typing import Any

import torch
import warp as wp


def _torch(a: Any) -> torch.Tensor:
    return wp.to_torch(a)


def geom_names(mj_model: Any) -> list[str]:
    """Names of one world's geoms (``geom<k>`` where MuJoCo has none)."""
    import mujoco

    return [mujoco.mj_id2name(mj_model, mujoco.mjtObj.mjOBJ_GEOM, i) or f"geom{i}" for i in range(int(mj_model.ngeom))]


def _pair_label(names: list[str], a: int, b: int) -> str:
    first, second = sorted((_short(names[a]), _short(names[b])))
    return f"{first} - {second}"


def _short(name: str) -> str:
    """A geom's name without the world/articulation path Newton gives it."""
    return name.rsplit("/", 1)[-1]


def physics_counts(env: Any, steps: int = 100, warmup: int = 20) -> dict[str, Any]:
    """Counters of the env's physics over ``steps`` env steps with random actions, after ``warmup`` steps."""
    solver = env.sim.solver
    model, data = solver.mjw_model, solver.mjw_data
    names = geom_names(solver.mj_model)
    nworld = int(data.nworld)
    action = torch.zeros(env.num_envs, env.action_manager.action_dim, device=env.device)
    samples: dict[str, list[torch.Tensor]] = {k: [] for k in ("nacon", "ncollision", "nefc", "niter", "busiest")}
    pairs: Counter[str] = Counter()
    with torch.inference_mode():
        for _ in range(warmup):
            env.step(action.uniform_(-1, 1))
        for _ in range(steps):
            env.step(action.uniform_(-1, 1))
            nacon = int(_torch(data.nacon)[0])
            samples["nacon"].append(torch.tensor(float(nacon)))
            samples["ncollision"].append(_torch(data.ncollision)[0].float().cpu())
            samples["nefc"].append(_torch(data.nefc).float().cpu())
            samples["niter"].append(_torch(data.solver_niter).float().cpu())
            world = _torch(data.contact.worldid)[:nacon].long()
            samples["busiest"].append(torch.bincount(world, minlength=nworld).max().float().cpu())
            geoms = _torch(data.contact.geom)[:nacon].cpu().tolist()
            pairs.update(_pair_label(names, a, b) for a, b in geoms)
    nefc = torch.stack(samples["nefc"])
    niter = torch.stack(samples["niter"])
    nacon = torch.stack(samples["nacon"])
    cap = int(model.opt.iterations)
    total_contacts = max(int(nacon.sum()), 1)
    return {
        "worlds": nworld,
        "steps": steps,
        "geoms_per_world": int(model.ngeom),
        "geom_pairs_per_world": int(model.nxn_geom_pair_filtered.shape[0]),
        "broadphase_pairs_per_world": float(torch.stack(samples["ncollision"]).mean()) / nworld,
        "contacts_per_world_mean": float(nacon.mean()) / nworld,
        "contacts_per_world_max": int(torch.stack(samples["busiest"]).max()),
        "contact_buffer_per_world": int(data.naconmax) / nworld,
        "constraint_rows_mean": float(nefc.mean()),
        "constraint_rows_max": int(nefc.max()),
        "njmax": int(data.njmax),
        "solver_iterations_mean": float(niter.mean()),
        "solver_iterations_max": int(niter.max()),
        "solver_iteration_cap": cap,
        "solver_at_cap_fraction": float((niter >= cap).float().mean()),
        "contact_pairs": {k: v / total_contacts for k, v in pairs.most_common()},
    }


def format_counts(counts: dict[str, Any], title: str) -> str:
    """The counters as the lines ``umv bench contacts`` prints."""
    c = counts
    lines = [
        title,
        f"  geoms per world {c['geoms_per_world']}; geom pairs the collision driver may test per world "
        f"{c['geom_pairs_per_world']}; passed by the broadphase {c['broadphase_pairs_per_world']:.1f}",
        f"  contacts per world: mean {c['contacts_per_world_mean']:.2f}, max in one world "
        f"{c['contacts_per_world_max']} (buffer {c['contact_buffer_per_world']:.0f} per world)",
        f"  constraint rows per world: mean {c['constraint_rows_mean']:.1f}, max {c['constraint_rows_max']} "
        f"(njmax {c['njmax']})",
        f"  solver iterations: mean {c['solver_iterations_mean']:.2f}, max {c['solver_iterations_max']} "
        f"(cap {c['solver_iteration_cap']}, at the cap in {100 * c['solver_at_cap_fraction']:.1f} % of world-steps)",
        "  contacts by geom pair (share of all contacts):",
    ]
    lines += [f"    {100 * share:5.1f} %  {pair}" for pair, share in c["contact_pairs"].items()]
    return "\n".join(lines)
