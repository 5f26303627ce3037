"""CSV motion files: a `Time` column, then one `<Joint>.<channel>` column per channel."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from .atomic import atomic_write_text
from .errors import CsvError
from .recording import DEFAULT_FRAME_TIME, VALUE_LIMIT, Recording, first_value_beyond_limit
from .skeleton import Skeleton
from .textfile import read_text_file


def format_csv(recording: Recording, precision: int = 6) -> str:
    times = np.arange(recording.frames) * recording.frame_time
    table = (
        np.column_stack([times, recording.motion]) if recording.frames else np.zeros((0, 1 + recording.motion.shape[1]))
    )
    buffer = io.StringIO()
    buffer.write(",".join(["Time", *recording.channel_names]) + "\n")
    np.savetxt(buffer, table, fmt=f"%.{precision}f", delimiter=",")
    return buffer.getvalue()


def write_csv(recording: Recording, path: str | Path, precision: int = 6) -> None:
    atomic_write_text(path, format_csv(recording, precision))


def read_csv_table(path: str | Path) -> tuple[list[str], np.ndarray]:
    """Header (channel names, without Time) and values (frames, 1 + channels), Time first."""
    path = Path(path)
    lines = read_text_file(path, CsvError, "CSV").splitlines()
    header = _read_header(lines, path)
    rows, numbers = [], []
    for k, line in enumerate(lines[1:], start=2):
        if line.strip():
            rows.append(line.split(","))
            numbers.append(k)
    values = _parse_values(rows, numbers, header, path)
    names = header[1:]
    found = first_value_beyond_limit(values[:, 1:])
    if found is not None:
        k, c = found
        raise CsvError(
            f"value {float(values[k, c + 1])!r} in column {names[c]!r} is beyond ±{VALUE_LIMIT:g}, "
            "the sane range of angles and positions",
            path,
            numbers[k],
        )
    return names, values


def _read_header(lines: list[str], path: Path) -> list[str]:
    if not lines or not lines[0].strip():
        raise CsvError("empty file", path, 1)
    header = [h.strip() for h in lines[0].split(",")]
    if header[0] != "Time":
        raise CsvError(f"first column must be 'Time', found {header[0]!r}", path, 1)
    names = header[1:]
    for name in names:
        if "." not in name:
            raise CsvError(f"column {name!r} is not '<Joint>.<channel>'", path, 1)
    if len(set(names)) != len(names):
        raise CsvError("a column name is repeated", path, 1)
    return header


def _parse_values(rows: list[list[str]], numbers: list[int], header: list[str], path: Path) -> np.ndarray:
    """The rows as numbers (frames, columns); the first bad row's line named."""
    for row, number in zip(rows, numbers):
        if len(row) != len(header):
            raise CsvError(f"{len(row)} values, expected {len(header)}", path, number)
    try:
        values = np.array(rows, dtype=np.float64) if rows else np.zeros((0, len(header)))
    except ValueError:
        for row, number in zip(rows, numbers):
            for c, token in enumerate(row):
                try:
                    float(token)
                except ValueError:
                    raise CsvError(
                        f"value {token.strip()[:40]!r} in column {header[c]!r} is not a number", path, number
                    ) from None
        raise
    bad = ~np.isfinite(values)
    if bad.any():
        k, c = np.argwhere(bad)[0]
        raise CsvError(f"value in column {header[c]!r} is not finite", path, numbers[k])
    return values


def read_csv(path: str | Path, skeleton: Skeleton) -> Recording:
    """A recording from CSV columns, given the skeleton they belong to (CSV carries no hierarchy)."""
    names, values = read_csv_table(path)
    expected = skeleton.channel_names
    if names != expected:
        missing = [n for n in expected if n not in names]
        extra = [n for n in names if n not in expected]
        detail = (
            f"missing {missing[0]!r}"
            if missing
            else f"unexpected {extra[0]!r}"
            if extra
            else "columns in another order"
        )
        raise CsvError(f"columns do not match the skeleton: {detail}", path, 1)
    warnings = []
    frame_time = DEFAULT_FRAME_TIME
    if values.shape[0] >= 2:
        step = float(np.median(np.diff(values[:, 0])))
        if step > 0:
            frame_time = step
        else:
            warnings.append(f"Time does not increase; using {DEFAULT_FRAME_TIME} s")
    return Recording(skeleton, frame_time, values[:, 1:], source=Path(path), warnings=warnings)
