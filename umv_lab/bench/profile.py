"""Where the env step spends its time: each named section of the step timed on its own, in step order.

The sections are the environment's own (``physics_sections`` and ``reset_sections``), so the profile
always matches the step that training runs, and the physics section runs in the states the managers put
the robots in (falls, resets, pushes): the fair "physics alone" of the same run. On CUDA each section is
captured as a separate CUDA graph, replayed in step order between CUDA events (GPU time per section),
and replayed once more under the torch profiler (kernels per section, and the costliest of them). On the
CPU, where work is synchronous, each section is timed with the wall clock.

Each step of the profile draws new random actions in ``[-1, 1]``, as the benchmark does.
"""

from __future__ import annotations

import time
from typing import Any

import torch


def _sections(env: Any, action: torch.Tensor) -> list[tuple[str, Any]]:
    return [*env.physics_sections(action), *env.reset_sections()]


def _cpu_section_profile(env: Any, action: torch.Tensor, steps: int) -> list[dict[str, Any]]:
    named = _sections(env, action)
    totals = [0.0] * len(named)
    for _ in range(steps):
        action.uniform_(-1, 1)
        for i, (_, fn) in enumerate(named):
            t0 = time.perf_counter()
            fn()
            totals[i] += time.perf_counter() - t0
    return [{"section": n, "ms": 1e3 * t / steps, "kernels": None, "top": []} for (n, _), t in zip(named, totals)]


def section_profile(env: Any, action: torch.Tensor, steps: int = 50) -> list[dict[str, Any]]:
    """Time (ms per step) of each section of ``env``'s step; on CUDA also kernel counts and top kernels."""
    if env.device.type != "cuda":
        return _cpu_section_profile(env, action, steps)
    from torch.profiler import ProfilerActivity, profile

    from umv_lab.envs.step_graph import capture_env_graph

    torch.cuda.synchronize()
    pool = torch.cuda.graph_pool_handle()
    named = _sections(env, action)
    graphs = [(name, capture_env_graph(env.sim, fn, pool)) for name, fn in named]
    events = [(torch.cuda.Event(enable_timing=True), torch.cuda.Event(enable_timing=True)) for _ in graphs]
    totals = [0.0] * len(graphs)
    for _ in range(3):  # warm-up replays
        for _, g in graphs:
            g.replay()
    torch.cuda.synchronize()
    for _ in range(steps):
        action.uniform_(-1, 1)
        for (_, g), (start, end) in zip(graphs, events):
            start.record()
            g.replay()
            end.record()
        torch.cuda.synchronize()
        for i, (start, end) in enumerate(events):
            totals[i] += start.elapsed_time(end)
    rows = []
    for (name, g), total in zip(graphs, totals):
        with profile(activities=[ProfilerActivity.CUDA]) as prof:
            for _ in range(3):
                g.replay()
            torch.cuda.synchronize()
        kernels = [e for e in prof.key_averages() if str(e.device_type).endswith("CUDA")]
        top = sorted(kernels, key=lambda e: -e.self_device_time_total)[:4]
        rows.append(
            {
                "section": name,
                "ms": total / steps,
                "kernels": sum(e.count for e in kernels) // 3,
                "top": [(e.key[:60], e.self_device_time_total / 3, e.count // 3) for e in top],
            }
        )
    return rows


def print_section_profile(env: Any, action: torch.Tensor, steps: int = 50) -> dict[str, float]:
    """Print :func:`section_profile` as a table; returns the physics section's rate (env-steps/s) and its
    share of the step (the ratio (b)/(a) with (a) measured in the env's own states)."""
    rows = section_profile(env, action, steps)
    total = sum(r["ms"] for r in rows)
    physics = next(r["ms"] for r in rows if r["section"] == "physics")
    gpu = env.device.type == "cuda"
    how = "GPU time; each section a graph of its own" if gpu else "wall time"
    print(f"\nThe env step by section ({env.num_envs} envs, {how}, mean of {steps} steps):")
    print("| section | ms/step | share | kernels | costliest kernels (us, count) |")
    print("|---|---|---|---|---|")
    for r in rows:
        top = "; ".join(f"{k} {us:.0f}us x{c}" for k, us, c in r["top"])
        kernels = r["kernels"] if gpu else "-"
        print(f"| {r['section']} | {r['ms']:.3f} | {r['ms'] / total:.0%} | {kernels} | {top} |")
    kernels = sum(r["kernels"] for r in rows) if gpu else "-"
    print(f"| total | {total:.3f} | | {kernels} | |")
    return {"physics_in_env": env.num_envs * 1e3 / physics, "env/physics_in_env": physics / total}
