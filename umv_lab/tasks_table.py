"""The registered tasks with their formulation and description (for ``umv list`` and docs)."""

from __future__ import annotations

from umv_lab.config.loader import available_tasks, task_spec


def task_rows() -> list[tuple[str, str, str]]:
    """``(name, formulation, description)`` of every task in ``tasks/`` (``base`` chains resolved)."""
    rows = []
    for name in available_tasks():
        spec = task_spec(name)
        rows.append((name, spec.get("formulation", "?"), spec.get("description", "")))
    return rows
