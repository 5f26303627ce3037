"""The record a finished group leaves beside its templates, and the check ``--resume`` makes.

``OUT/<group>/group_record.json`` holds the group's inputs (see ``fingerprint``), the settings
that shape its outputs (program version, averaging parameters, CSV, bad-file policy), the SHA-256
of every output file and the group's part of the report. It is written last, after the
templates, each atomically: a run killed at any moment leaves a group either with a record that
describes exactly the files beside it, or without one (and then it is redone).
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from .. import __version__
from ..core.atomic import atomic_write_bytes, atomic_write_text
from ..core.parameters import AveragingParameters
from .engine_adapter import FEEDBACK_AUTO
from .fingerprint import same_inputs
from .group_task import GroupOutcome

RECORD_NAME = "group_record.json"
RECORD_FORMAT = 1


def output_settings(
    parameters: AveragingParameters, *, csv: bool, skip_bad_files: bool, feedback: str | None = FEEDBACK_AUTO
) -> dict:
    """Everything besides the recordings that decides what a group's outputs are."""
    return {
        "program": f"mocap-studio {__version__}",
        "parameters": parameters.to_json(),
        "csv": csv,
        "skip_bad_files": skip_bad_files,
        "feedback": feedback,
    }


def group_folder(out: Path, group_path: str) -> Path:
    return out / group_path


def write_group(out: Path, outcome: GroupOutcome, settings: dict) -> None:
    """The templates of a group that worked, then its record; a failed group writes nothing."""
    if outcome.failed:
        return
    folder = group_folder(out, outcome.path)
    for name, data in outcome.files.items():
        atomic_write_bytes(folder / name, data)
    record = {
        "format": RECORD_FORMAT,
        "group": outcome.path,
        "settings": settings,
        "inputs": outcome.inputs,
        "outputs": [{"file": name, "sha256": hashlib.sha256(data).hexdigest()} for name, data in outcome.files.items()],
        "report": outcome.part,
    }
    atomic_write_text(folder / RECORD_NAME, json.dumps(record, indent=1, allow_nan=False) + "\n")


def kept_part(out: Path, group_path: str, inputs: list[dict], settings: dict) -> dict | None:
    """The group's report part from its record, if the record still describes this run's group:
    the same settings, the same inputs, and every output file still there, unchanged."""
    folder = group_folder(out, group_path)
    try:
        record = json.loads((folder / RECORD_NAME).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None
    if not isinstance(record, dict) or record.get("format") != RECORD_FORMAT or record.get("group") != group_path:
        return None
    try:
        if record.get("settings") != _as_json(settings) or not same_inputs(record["inputs"], inputs):
            return None
        if not all(_unchanged(folder / output["file"], output["sha256"]) for output in record["outputs"]):
            return None
    except (KeyError, TypeError):  # a record of another shape: not ours to trust
        return None
    return record.get("report")


def _unchanged(file: Path, sha256: str) -> bool:
    try:
        return hashlib.sha256(file.read_bytes()).hexdigest() == sha256
    except OSError:
        return False


def _as_json(value):
    """As it reads back from a record (tuples become lists)."""
    return json.loads(json.dumps(value))
