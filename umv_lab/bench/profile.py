"""Where the env step spends its GPU time: each named section of the step captured and timed on its own.

The sections are the environment's own (``physics_sections`` and ``reset_sections``), so the profile
always matches the step that training runs. Each is captured as a separate CUDA graph, replayed in step
order between CUDA events (GPU time per section), and replayed once more under the torch profiler
(kernels per section, and the costliest of them).
"""

from __future__ import annotations

from typing import Any

import torch


def section_profile(env: Any, action: torch.Tensor, steps: int = 50) -> list[dict[str, Any]]:
    """GPU time (ms per step), kernel count and top kernels of each section of ``env``'s step (CUDA only)."""
    from torch.profiler import ProfilerActivity, profile

    from umv_lab.envs.step_graph import capture_env_graph

    torch.cuda.synchronize()
    pool = torch.cuda.graph_pool_handle()
    named = [*env.physics_sections(action), *env.reset_sections()]
    graphs = [(name, capture_env_graph(env, fn, pool)) for name, fn in named]
    events = [(torch.cuda.Event(enable_timing=True), torch.cuda.Event(enable_timing=True)) for _ in graphs]
    totals = [0.0] * len(graphs)
    for _ in range(3):  # warm-up replays
        for _, g in graphs:
            g.replay()
    torch.cuda.synchronize()
    for _ in range(steps):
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
                "kernel_us": sum(e.self_device_time_total for e in kernels) / 3,
                "top": [(e.key[:60], e.self_device_time_total / 3, e.count // 3) for e in top],
            }
        )
    return rows


def print_section_profile(env: Any, action: torch.Tensor, steps: int = 50) -> None:
    """Print :func:`section_profile` as a table, with the step's total beside the sum of its sections."""
    rows = section_profile(env, action, steps)
    total = sum(r["ms"] for r in rows)
    print(f"\nGPU time of the env step by section ({env.num_envs} envs; each section a graph of its own):")
    print("| section | ms/step | share | kernels | busy us | costliest kernels (us, count) |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        top = "; ".join(f"{k} {us:.0f}us x{c}" for k, us, c in r["top"])
        share = r["ms"] / total
        print(f"| {r['section']} | {r['ms']:.3f} | {share:.0%} | {r['kernels']} | {r['kernel_us']:.0f} | {top} |")
    print(f"| total | {total:.3f} | | {sum(r['kernels'] for r in rows)} | {sum(r['kernel_us'] for r in rows):.0f} | |")
