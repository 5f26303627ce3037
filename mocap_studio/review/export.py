"""Writing a group's work out of the window: its templates (BVH or CSV) and its report (JSON)."""

from __future__ import annotations

from pathlib import Path

from ..core.bvh import write_bvh
from ..core.csvio import write_csv
from ..core.errors import MocapInputError
from ..core.methods import TEMPLATE_DECIMALS, template_file_name
from ..core.report import build_report, group_report, write_report
from ..core.results import GroupResult

WRITERS = {"bvh": write_bvh, "csv": write_csv}


def export_templates(result: GroupResult, folder: str | Path, fmt: str = "bvh") -> list[Path]:
    """Every template of the result (with its edits) as template_<method>.<fmt> (template_la_rot.bvh
    for LA-rot), written atomically."""
    if fmt not in WRITERS:
        raise MocapInputError(f"export format must be bvh or csv, not {fmt!r}")
    written = []
    for method in result.methods:
        path = Path(folder) / template_file_name(method, fmt)
        _write(lambda p, m=method: WRITERS[fmt](result.template(m), p, precision=TEMPLATE_DECIMALS), path)
        written.append(path)
    return written


def export_report(result: GroupResult, path: str | Path, *, root: str, errors: list[dict], review: dict) -> Path:
    """The group's report JSON (the shape ``mocap-studio average`` writes) with its review."""
    report = build_report(root, result.parameters, [group_report(result, errors)], dict(result.timings))
    report["review"] = review
    path = Path(path)
    _write(lambda p: write_report(report, p), path)
    return path


def _write(write, path: Path) -> None:
    try:
        write(path)
    except OSError as exc:
        raise MocapInputError(f"cannot write: {exc.strerror or exc}", path) from None
