"""The registered tasks with their formulation and description (for ``umv list`` and docs)."""

from __future__ import annotations

import yaml

from umv_lab.config.paths import TASKS_DIR


def task_rows() -> list[tuple[str, str, str]]:
    """``(name, formulation, description)`` of every file in ``tasks/``."""
    rows = []
    for path in sorted(TASKS_DIR.glob("*.yaml")):
        with open(path) as f:
            spec = yaml.safe_load(f) or {}
        rows.append((path.stem, spec.get("formulation", "?"), spec.get("description", "")))
    return rows
