"""The JSON report of averaged groups (issue 3's shape), and the matrices behind Figs. 11–14."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .atomic import atomic_write_text
from .dataset import TechniqueGroup
from .methods import method_group_name
from .metrics import METRIC_KEYS, table1
from .parameters import AveragingParameters
from .results import METHODS, FlagChoice, GroupResult

REPORT_VERSION = 1


def channel_report(result: GroupResult, channel: str) -> dict:
    entry = {"name": channel}
    for method in METHODS:
        m = result.metrics.get(method, {}).get(channel)
        entry[f"rmsd_{method}"] = m.rmsd if m is not None else None
        entry[f"dtwn_{method}"] = m.dtwn if m is not None else None
    entry["flags"] = [f.to_json(result.recording_names) for f in result.flags_of(channel)]
    if result.flag_choice(channel) is FlagChoice.FLAGGED:
        entry["flags"].append({"channel": channel, "kind": "manual", "reason": "flagged by hand", "recordings": [], "method": None})
    entry["flagged"] = channel in result.flagged_channels()
    records = [r for r in result.applied if channel in r.edit.channels]
    entry["edits"] = [r.to_json(channel) for r in records]
    # the LCAC edits alone, in the shape reports had before edits of other kinds existed
    entry["lcac"] = [{**r.to_json(channel), "reference": result.parameters.reference} for r in records if r.edit.kind == "lcac"]
    return entry


def group_report(result: GroupResult, errors: list[dict] | None = None) -> dict:
    return {
        "path": result.group_path,
        "recordings": list(result.recording_names),
        "frames": result.frames,
        "channels": [channel_report(result, c) for c in result.channels],
        "warnings": list(result.warnings),
        "errors": list(errors or []),
        "timing": dict(result.timings),
    }


def failed_group_report(group: TechniqueGroup, errors: list[dict]) -> dict:
    return {
        "path": group.path,
        "recordings": [group.relative(r.source) for r in group.recordings],
        "frames": None,
        "channels": [],
        "warnings": list(group.warnings),
        "errors": errors,
    }


def cells(groups: list[dict]) -> dict[str, list[float]]:
    """Every technique × channel value per metric key, from group reports."""
    out = {key: [] for key in METRIC_KEYS}
    for group in groups:
        for channel in group["channels"]:
            for key in METRIC_KEYS:
                if channel.get(key) is not None:
                    out[key].append(channel[key])
    return out


def summary(groups: list[dict]) -> dict:
    return table1(cells(groups))


def metric_matrix(groups: list[dict], key: str) -> tuple[list[str], list[str], np.ndarray]:
    """Techniques × channels matrix of one metric (NaN where a group lacks the channel)."""
    rows = [g["path"] for g in groups if g["channels"]]
    columns: list[str] = []
    for g in groups:
        for c in g["channels"]:
            if c["name"] not in columns:
                columns.append(c["name"])
    matrix = np.full((len(rows), len(columns)), np.nan)
    index = {c: j for j, c in enumerate(columns)}
    for i, g in enumerate(g for g in groups if g["channels"]):
        for c in g["channels"]:
            if c.get(key) is not None:
                matrix[i, index[c["name"]]] = c[key]
    return rows, columns, matrix


def build_report(root: str, parameters: AveragingParameters, groups: list[dict], timing: dict) -> dict:
    return {
        "version": REPORT_VERSION,
        "root": root,
        "method": method_group_name(parameters.methods),
        "channels": parameters.channel_set,
        "parameters": parameters.to_json(),
        "groups": groups,
        "summary": summary(groups),
        "timing": timing,
    }


def write_report(report: dict, path: str | Path) -> None:
    atomic_write_text(path, json.dumps(report, indent=2, allow_nan=False) + "\n")


def read_report(path: str | Path) -> dict:
    from .errors import MocapInputError

    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise MocapInputError(f"cannot read report: {exc}", path) from None
    except json.JSONDecodeError as exc:
        raise MocapInputError(f"not a JSON report: {exc.msg}", path, exc.lineno) from None
    if not isinstance(data, dict) or not isinstance(data.get("groups"), list):
        raise MocapInputError("not a mocap-studio report (no 'groups' list)", path)
    return data
