"""The report's group parts, spooled to disk as they arrive, and the report assembled from them.

A part is serialised once, when its group finishes, into an anonymous temporary file; what stays
in memory per group is its offset and the few numbers Table 1 needs. ``write_report`` streams
the parts into the report in group order, producing the bytes ``json.dumps(report, indent=2)``
would for the whole report held in memory.
"""

from __future__ import annotations

import json
import tempfile
import textwrap
from array import array
from pathlib import Path

from ..core.atomic import atomic_open
from ..core.metrics import METRIC_KEYS, table1
from ..core.report import cells

_GROUPS_MARK = "\0mocap-studio groups\0"


class ReportParts:
    def __init__(self):
        self._spool = tempfile.TemporaryFile()
        self._where: dict[int, tuple[int, int]] = {}  # group index -> (offset, length) in the spool
        self._cells: dict[int, dict[str, array]] = {}
        self.failed: dict[int, dict] = {}  # group index -> {"path", "errors"} of a group that failed

    def __len__(self):
        return len(self._where)

    def add(self, index: int, part: dict) -> None:
        data = json.dumps(part, indent=2, allow_nan=False).encode("utf-8")
        self._spool.seek(0, 2)
        self._where[index] = (self._spool.tell(), len(data))
        self._spool.write(data)
        self._cells[index] = {key: array("d", values) for key, values in cells([part]).items()}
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
        report = {**frame, "groups": [_GROUPS_MARK], "summary": self.summary()}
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
