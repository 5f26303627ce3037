"""The report's group parts, spooled to disk as they arrive, and the report assembled from them.

A part is serialised once, when its group finishes, into an anonymous temporary file; what stays
in memory per group is its offset and the numbers the summaries need (Table 1's technique ×
channel cells, the 3D summary's technique × joint cells per template, as arrays of floats).
``summary`` and ``summary_3d`` equal ``core.report``'s over the whole list. ``write_report`` streams
the parts into the report in group order, producing the bytes ``json.dumps(report, indent=2)``
would for the whole report held in memory.
"""

from __future__ import annotations

import json
import tempfile
import textwrap
from array import array
from pathlib import Path

import numpy as np

from ..core.atomic import atomic_open
from ..core.metrics import METRIC_KEYS, summarize, table1
from ..core.report import FIGURES_3D, cells, templates_3d

_GROUPS_MARK = "\0mocap-studio groups\0"


class ReportParts:
    def __init__(self):
        self._spool = tempfile.TemporaryFile()
        self._where: dict[int, tuple[int, int]] = {}  # group index -> (offset, length) in the spool
        self._cells: dict[int, dict[str, array]] = {}
        self.failed: dict[int, dict] = {}  # group index -> {"path", "errors"} of a group that failed
        self.joint_cells = JointCells()

    def __len__(self):
        return len(self._where)

    def add(self, index: int, part: dict) -> None:
        data = json.dumps(part, indent=2, allow_nan=False).encode("utf-8")
        self._spool.seek(0, 2)
        self._where[index] = (self._spool.tell(), len(data))
        self._spool.write(data)
        self._cells[index] = {key: array("d", values) for key, values in cells([part]).items()}
        self.joint_cells.add(index, part)
        if part["errors"] and not part["channels"]:
            self.failed[index] = {"path": part["path"], "errors": part["errors"]}

    def part(self, index: int) -> dict:
        return json.loads(self._text(index))

    def _text(self, index: int) -> str:
        offset, length = self._where[index]
        self._spool.seek(offset)
        return self._spool.read(length).decode("utf-8")

    def summary(self) -> dict:
        """Table 1 over every technique × channel cell, in group order (as `report.summary`)."""
        merged = {key: [] for key in METRIC_KEYS}
        for index in sorted(self._cells):
            for key, values in self._cells[index].items():
                merged[key].extend(values)
        return table1(merged)

    def write_report(self, path: str | Path, frame: dict) -> None:
        """The report: ``frame``'s keys in order, its "groups" the parts in group order."""
        report = {
            **frame,
            "groups": [_GROUPS_MARK],
            "summary": self.summary(),
            "summary_3d": self.joint_cells.summary(),
        }
        head, tail = json.dumps(report, indent=2, allow_nan=False).split(f"    {json.dumps(_GROUPS_MARK)}")
        with atomic_open(path, "w", newline="") as fh:
            fh.write(head)
            for n, index in enumerate(sorted(self._where)):
                if n:
                    fh.write(",\n")
                fh.write(textwrap.indent(self._text(index), "    "))
            fh.write(tail + "\n")

    def close(self) -> None:
        self._spool.close()


class JointCells:
    """Every averaged group's 3D figures per joint and template (its part's "joints"), kept as
    floats, and ``core.report.summary_3d`` computed from them: the same techniques × joints
    matrix per template and figure (joints in the order they first appear), the same cells."""

    def __init__(self):
        self._templates: set[str] = set()  # every template measured in any group's "errors_3d"
        self._rows: dict[int, tuple[tuple[str, ...], dict[str, np.ndarray]]] = {}  # joints, template -> figures
        self._names: dict[tuple[str, ...], tuple[str, ...]] = {}  # one tuple per skeleton, shared

    def add(self, index: int, part: dict) -> None:
        self._templates.update(part.get("errors_3d", {}))
        if not part["channels"]:
            return
        joints = part.get("joints", [])
        names = tuple(entry["name"] for entry in joints)
        names = self._names.setdefault(names, names)
        measured = dict.fromkeys(t for entry in joints for t in entry if t != "name")
        self._rows[index] = (names, {t: _figures(joints, t) for t in measured})

    def summary(self) -> dict[str, dict[str, dict | None]]:
        rows = [self._rows[i] for i in sorted(self._rows)]
        columns = {name: j for j, name in enumerate(dict.fromkeys(n for names, _ in rows for n in names))}
        out = {}
        for template in templates_3d([{"errors_3d": dict.fromkeys(self._templates)}]):
            matrix = np.full((len(rows), len(columns), len(FIGURES_3D)), np.nan)
            for i, (names, figures) in enumerate(rows):
                if template in figures:
                    matrix[i, [columns[n] for n in names]] = figures[template]
            out[template] = {f: summarize(matrix[:, :, k].ravel()) for k, f in enumerate(FIGURES_3D)}
        return out


def _figures(joints: list[dict], template: str) -> np.ndarray:
    """joints × FIGURES_3D of one template, NaN where a value is missing (as the matrix has it)."""
    values = [[(entry.get(template) or {}).get(f) for f in FIGURES_3D] for entry in joints]
    return np.array([[np.nan if v is None else v for v in row] for row in values], dtype=np.float64).reshape(
        -1, len(FIGURES_3D)
    )
