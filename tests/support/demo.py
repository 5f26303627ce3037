"""Reading the demo dataset's manifest (the truth the generator wrote) in tests."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from mocap_studio.core.demo_data import MANIFEST_NAME

from . import naive


def manifest_of(root: Path) -> dict:
    return json.loads((root / MANIFEST_NAME).read_text(encoding="utf-8"))


def rmsd(template, truth) -> float:
    """RMSD with eq. 6's difference (naive), template against the manifest's truth."""
    return naive.rmsd(np.asarray(template, dtype=np.float64), np.asarray(truth, dtype=np.float64))


def truths(root: Path) -> dict[str, dict[str, np.ndarray]]:
    return {g["path"]: {c: np.array(v) for c, v in g["truth"].items()} for g in manifest_of(root)["groups"]}


def injected_failures(root: Path) -> set[tuple[str, str]]:
    return {(f["group"], f["channel"]) for f in manifest_of(root)["correction_failures"]}
