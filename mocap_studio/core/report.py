"""The JSON report of averaged groups, and the matrices behind Figs. 11–14.

Version 2 adds the 3D measures (docs/method.md §13) beside the per-channel ones: per group
``errors_3d`` (every template measured, and the medoid recording: group figures), ``joints``
(the same per joint), ``templates`` (the chosen methods; the others in ``errors_3d`` were
computed for the 3D flag), ``joints_averaged_per_channel`` (bad input: joints the
rotation-space templates could not average as rotations, with the reason), ``method_details``
and ``lcac_rejected`` (what ``lcac = auto`` took back); per channel the RMSD and DTWn of every
method and each edit's 3D error before → after; and ``summary_3d``, Table 1's statistics over
groups × joints per template and figure. Lengths are in the files' units (cm on the suit).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .atomic import atomic_write_text
from .dataset import TechniqueGroup
from .methods import method_group_name, method_keys, short_label
from .metrics import METRIC_KEYS, summarize, table1
from .parameters import AveragingParameters
from .results import FlagChoice, GroupResult

REPORT_VERSION = 2
FIGURES_3D = ("mpjpe_aligned", "mpjpe_plain", "geodesic_aligned", "geodesic_plain")
MEDOID = "medoid"  # the floor an average must beat: NA-rot's medoid recording taken as the template


def channel_report(result: GroupResult, channel: str) -> dict:
    entry = {"name": channel}
    for method in method_keys():
        m = result.metrics.get(method, {}).get(channel)
        entry[f"rmsd_{method}"] = m.rmsd if m is not None else None
        entry[f"dtwn_{method}"] = m.dtwn if m is not None else None
    entry["flags"] = [f.to_json(result.recording_names) for f in result.flags_of(channel)]
    if result.flag_choice(channel) is FlagChoice.FLAGGED:
        entry["flags"].append(
            {"channel": channel, "kind": "manual", "reason": "flagged by hand", "recordings": [], "method": None}
        )
    entry["flagged"] = channel in result.flagged_channels()
    records = [r for r in result.applied if channel in r.edit.channels]
    entry["edits"] = [r.to_json(channel) for r in records]
    # the LCAC edits alone, in the shape reports had before edits of other kinds existed
    entry["lcac"] = [
        {**r.to_json(channel), "reference": result.parameters.reference} for r in records if r.edit.kind == "lcac"
    ]
    return entry


def measured_3d(result: GroupResult) -> dict:
    """Template name -> its TemplateErrors as edited, the medoid's last."""
    measured = dict(result.pose_errors)
    if result.medoid_errors is not None:
        measured[MEDOID] = result.medoid_errors
    return measured


def joints_report(result: GroupResult) -> list[dict]:
    measured = measured_3d(result)
    return [
        {"name": name, **{t: e.joint_json(j) for t, e in measured.items()}} for j, name in enumerate(result.joint_names)
    ]


def group_report(result: GroupResult, errors: list[dict] | None = None) -> dict:
    return {
        "path": result.group_path,
        "recordings": list(result.recording_names),
        "frames": result.frames,
        "templates": list(result.methods),
        "channels": [channel_report(result, c) for c in result.channels],
        "errors_3d": {t: e.group_json() for t, e in measured_3d(result).items()},
        "joints": joints_report(result),
        "joints_averaged_per_channel": [{"joint": j.name, "reason": j.reason} for j in result.per_channel_joints],
        "method_details": dict(result.method_details),
        "lcac_rejected": [r.to_json() for r in result.rejected_edits],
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
    return _matrix(groups, "channels", lambda entry: entry.get(key))


def joint_matrix(groups: list[dict], template: str, figure: str) -> tuple[list[str], list[str], np.ndarray]:
    """Techniques × joints matrix of one 3D figure (``FIGURES_3D``) of one template."""
    return _matrix(groups, "joints", lambda entry: (entry.get(template) or {}).get(figure))


def _matrix(groups: list[dict], part: str, value) -> tuple[list[str], list[str], np.ndarray]:
    averaged = [g for g in groups if g["channels"]]
    columns: list[str] = []
    for g in averaged:
        columns += [e["name"] for e in g.get(part, []) if e["name"] not in columns]
    matrix = np.full((len(averaged), len(columns)), np.nan)
    index = {c: j for j, c in enumerate(columns)}
    for i, g in enumerate(averaged):
        for entry in g.get(part, []):
            if value(entry) is not None:
                matrix[i, index[entry["name"]]] = value(entry)
    return [g["path"] for g in averaged], columns, matrix


def templates_3d(groups: list[dict]) -> list[str]:
    """The templates measured in 3D in any group, methods in their order, the medoid last."""
    names = {t for g in groups for t in g.get("errors_3d", {})}
    return [m for m in method_keys() if m in names] + ([MEDOID] if MEDOID in names else [])


def summary_3d(groups: list[dict]) -> dict[str, dict[str, dict | None]]:
    """Per template and 3D figure, Table 1's statistics over every technique × joint cell."""
    out = {}
    for template in templates_3d(groups):
        out[template] = {f: summarize(joint_matrix(groups, template, f)[2].ravel()) for f in FIGURES_3D}
    return out


def build_report(root: str, parameters: AveragingParameters, groups: list[dict], timing: dict) -> dict:
    return {
        "version": REPORT_VERSION,
        "root": root,
        "method": method_group_name(parameters.methods),
        "channels": parameters.channel_set,
        "parameters": parameters.to_json(),
        "groups": groups,
        "summary": summary(groups),
        "summary_3d": summary_3d(groups),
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


_FIGURE_LABELS = {
    "mpjpe_aligned": "aligned MPJPE",
    "mpjpe_plain": "plain MPJPE",
    "geodesic_aligned": "aligned geodesic (°)",
    "geodesic_plain": "plain geodesic (°)",
}


def format_summary_3d(summary: dict[str, dict[str, dict | None]]) -> str:
    """The 3D summary as text: one block per figure, one column per template."""
    templates = list(summary)
    labels = [short_label(t) for t in templates]
    rows = []
    for figure in FIGURES_3D:
        rows.append([_FIGURE_LABELS[figure]] + [""] * len(templates))
        for stat, label in (("max", "max"), ("min", "min"), ("mean", "mean ± SD"), ("median", "median")):
            row = [f"  {label}"]
            for t in templates:
                cell = summary[t].get(figure)
                row.append(
                    "—"
                    if cell is None
                    else f"{cell['mean']:.2f} ± {cell['sd']:.2f}"
                    if stat == "mean"
                    else f"{cell[stat]:.2f}"
                )
            rows.append(row)
    head = ["", *labels]
    widths = [max(len(r[i]) for r in [head, *rows]) for i in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in [head, *rows]]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)
