"""What every ``umv eval`` suite does with its result: print its table and summary, write ``<suite>.json``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any


def report(result: Any, checkpoint: str, suite: str, out: str | None) -> Path | None:
    """Print ``result.table()`` and ``result.summary()`` (as JSON); with ``out``, write
    ``<out>/<suite>.json`` (the checkpoint, the suite and the summary) and return the folder."""
    print(result.table())
    summary = result.summary()
    print(json.dumps(summary))
    if not out:
        return None
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / f"{suite}.json", "w") as f:
        json.dump({"checkpoint": checkpoint, "suite": suite, **summary}, f, indent=2)
    return folder
