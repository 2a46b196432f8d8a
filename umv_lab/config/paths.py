"""Where the project's configuration and outputs live."""

from __future__ import annotations

import os
from pathlib import Path

REPO_ROOT = Path(os.environ.get("UMV_LAB_ROOT", Path(__file__).resolve().parents[2]))
TASKS_DIR = REPO_ROOT / "tasks"
CURRICULA_DIR = REPO_ROOT / "curricula"
LOGS_DIR = REPO_ROOT / "logs"
