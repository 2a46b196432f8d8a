"""Paths of the committed UMV assets: USD (``python -m umv_lab.robot.usd_writer``) and the MJCF compiled from
them (``python -m umv_lab.robot.mjcf``). numpy-only imports: the deployment runtime uses it too."""

from __future__ import annotations

from pathlib import Path

from umv_lab.robot.params import HEADS, VERSIONS

ASSET_DIR = Path(__file__).resolve().parents[2] / "assets" / "usd"
MJCF_DIR = Path(__file__).resolve().parents[2] / "assets" / "mjcf"


def file_name(version: str, head: str, ext: str = "usda") -> str:
    """File name of the asset of ``version`` and ``head`` (``ext``: ``usda`` or ``xml``)."""
    return f"umv_{version}_{head}_head.{ext}"


def _checked(version: str, head: str) -> None:
    if version not in VERSIONS:
        raise ValueError(f"unknown robot version '{version}'; valid: {', '.join(VERSIONS)}")
    if head not in HEADS:
        raise ValueError(f"unknown head '{head}'; valid: {', '.join(HEADS)}")


def asset_path(version: str = "locked", head: str = "box") -> Path:
    """The committed .usda file of robot ``version`` ("locked"/"yoll") with ``head`` ("box"/"mesh")."""
    _checked(version, head)
    return ASSET_DIR / file_name(version, head)


def mjcf_path(version: str = "locked", head: str = "box") -> Path:
    """The committed MJCF of robot ``version`` with ``head``, as the training scene's solver compiles it."""
    _checked(version, head)
    return MJCF_DIR / file_name(version, head, "xml")
