"""BVH reading and writing.

The hierarchy is parsed line by line (``bvh_hierarchy``: it is small and errors must name the line); the motion block,
which is nearly all of a file, is converted to floats by numpy in one call. A UTF-8 byte-order mark
at the start is skipped; values beyond ``VALUE_LIMIT`` (see ``recording.py``) are an error. Reading
and writing are iterative, so a hierarchy of any depth round-trips.
"""

from __future__ import annotations

import hashlib
import io
import re
from pathlib import Path

import numpy as np

from .atomic import atomic_write_text
from .bvh_hierarchy import parse_hierarchy
from .errors import BvhError
from .recording import DEFAULT_FRAME_TIME, FRAME_TIME_RANGE, VALUE_LIMIT, Recording, first_value_beyond_limit
from .skeleton import SHORT_TO_BVH, Skeleton
from .textfile import decode_text, read_file_bytes

_FRAMES_RE = re.compile(r"^Frames\s*:\s*(\S+)\s*$", re.IGNORECASE)
_FRAME_TIME_RE = re.compile(r"^Frame\s+Time\s*:\s*(\S*)\s*$", re.IGNORECASE)


def read_bvh(path: str | Path) -> Recording:
    """Read a BVH file; raise :class:`BvhError` naming the file and line for anything malformed."""
    path = Path(path)
    data = read_file_bytes(path, BvhError)
    recording = parse_bvh(decode_text(data, path, BvhError, "BVH"), source=path)
    recording.source_sha256 = hashlib.sha256(data).hexdigest()
    return recording


def parse_bvh(text: str, source: str | Path | None = None) -> Recording:
    src = Path(source) if source is not None else None
    where = str(source) if source is not None else "<bvh>"
    lines = text.removeprefix("\ufeff").splitlines()
    if not any(line.strip() for line in lines):
        raise BvhError("empty file", where)

    motion_line = None
    for i, line in enumerate(lines):
        if line.strip().upper() == "MOTION":
            motion_line = i
            break
    skeleton = parse_hierarchy(lines, motion_line, where)
    if motion_line is None:
        raise BvhError("no MOTION section", where, len(lines))
    motion, frame_time, warnings = _parse_motion(lines, motion_line, skeleton, where)
    return Recording(skeleton=skeleton, frame_time=frame_time, motion=motion, source=src, warnings=warnings)


def motion_layout(lines: list[str], where="<bvh>") -> tuple[int, int]:
    """(index of the 'Frames:' line, index of the first frame line) among a BVH file's lines, as
    the reader finds them; for writing exact slices of a file's own frame lines."""
    motion_line = next((i for i, line in enumerate(lines) if line.strip().upper() == "MOTION"), None)
    if motion_line is None:
        raise BvhError("no MOTION section", where, len(lines))
    _, frames_line, _, _, first = _parse_motion_header(lines, motion_line, where)
    return frames_line, first


def _parse_motion(lines: list[str], motion_line: int, skeleton: Skeleton, where):
    declared, frames_line, frame_time, warnings, first = _parse_motion_header(lines, motion_line, where)
    # Blank lines between frames carry nothing; keep each frame's line number for errors.
    rows, numbers = [], []
    for k in range(first, len(lines)):
        row = lines[k].split()
        if row:
            rows.append(row)
            numbers.append(k + 1)
    channels = skeleton.channel_count
    lengths = np.fromiter((len(r) for r in rows), dtype=np.int64, count=len(rows))
    bad = np.flatnonzero(lengths != channels)
    if bad.size:
        k = int(bad[0])
        raise BvhError(f"frame line has {lengths[k]} values, expected {channels} (one per channel)", where, numbers[k])
    if len(rows) != declared:
        raise BvhError(
            f"'Frames: {declared}' but {len(rows)} frame lines follow (truncated file?)", where, frames_line + 1
        )
    if channels == 0:
        motion = np.zeros((declared, 0))
    else:
        try:
            motion = np.array(rows, dtype=np.float64) if rows else np.zeros((0, channels))
        except ValueError:
            raise _non_numeric(rows, numbers, where) from None
    finite = np.isfinite(motion)
    if not finite.all():
        k, c = (int(v) for v in np.argwhere(~finite)[0])
        raise BvhError(f"value {rows[k][c]!r} in column {c + 1} is not finite", where, numbers[k])
    _check_range(motion, skeleton, numbers, where)
    return motion, frame_time, warnings


def _parse_motion_header(lines: list[str], motion_line: int, where):
    """'Frames: N' and 'Frame Time: T': (N, its line index, T, warnings, index of the first frame line)."""
    frames_line = _skip_blank(lines, motion_line + 1)
    if frames_line >= len(lines):
        raise BvhError("MOTION without 'Frames:' line (truncated file?)", where, motion_line + 1)
    declared = _parse_frames(lines[frames_line].strip(), where, frames_line + 1)
    i = _skip_blank(lines, frames_line + 1)
    frame_time = None
    if i < len(lines) and _FRAME_TIME_RE.match(lines[i].strip()):
        frame_time = _parse_frame_time(lines[i].strip(), where, i + 1)
        i += 1
    warnings: list[str] = []
    if frame_time is None:
        warnings.append(f"no Frame Time; using {DEFAULT_FRAME_TIME} s (100 Hz)")
        frame_time = DEFAULT_FRAME_TIME
    elif frame_time <= 0:
        warnings.append(f"Frame Time {frame_time:g} is not positive; using {DEFAULT_FRAME_TIME} s (100 Hz)")
        frame_time = DEFAULT_FRAME_TIME
    return declared, frames_line, frame_time, warnings, i


def _skip_blank(lines: list[str], i: int) -> int:
    while i < len(lines) and not lines[i].strip():
        i += 1
    return i


def _parse_frames(text: str, where, line: int) -> int:
    match = _FRAMES_RE.match(text)
    if not match:
        raise BvhError(f"expected 'Frames: N', found {text[:40]!r}", where, line)
    try:
        declared = int(match.group(1))
    except ValueError:
        raise BvhError(f"Frames value {match.group(1)!r} is not a whole number", where, line) from None
    if declared < 0:
        raise BvhError(f"Frames value {declared} is negative", where, line)
    return declared


def _parse_frame_time(text: str, where, line: int) -> float:
    raw = _FRAME_TIME_RE.match(text).group(1)
    try:
        frame_time = float(raw)
    except ValueError:
        raise BvhError(f"Frame Time {raw!r} is not a number", where, line) from None
    if not np.isfinite(frame_time):
        raise BvhError(f"Frame Time {raw!r} is not finite", where, line)
    low, high = FRAME_TIME_RANGE
    if frame_time > 0 and not low <= frame_time <= high:  # zero or less: said, and the default used
        raise BvhError(
            f"Frame Time {raw} s is beyond the sane range of {low:g} to {high:g} s ({1 / low:g} to {1 / high:g} "
            "frames a second)",
            where,
            line,
        )
    return frame_time


def _check_range(motion: np.ndarray, skeleton: Skeleton, numbers: list[int], where) -> None:
    found = first_value_beyond_limit(motion)
    if found is not None:
        k, c = found
        raise BvhError(
            f"value {float(motion[k, c])!r} of {skeleton.channel_names[c]} (column {c + 1}) in frame {k} (counting from 0) "
            f"is beyond ±{VALUE_LIMIT:g}, the sane range of angles and positions",
            where,
            numbers[k],
        )


def _non_numeric(rows, numbers, where) -> BvhError:
    for k, row in enumerate(rows):
        for c, token in enumerate(row):
            try:
                float(token)
            except ValueError:
                return BvhError(f"value {token[:40]!r} in column {c + 1} is not a number", where, numbers[k])
    return BvhError("motion values are not numbers", where)


def format_bvh(recording: Recording, precision: int = 6) -> str:
    """The BVH text of a recording: tabs for indentation, one frame a line."""
    lines, order = _hierarchy_lines(recording.skeleton)
    out = ["HIERARCHY", *lines]
    out.append("MOTION")
    out.append(f"Frames: {recording.frames}")
    out.append(f"Frame Time: {_fmt_exact(recording.frame_time)}")
    buffer = io.StringIO()
    buffer.write("\n".join(out))
    buffer.write("\n")
    if recording.frames and recording.motion.shape[1]:
        np.savetxt(
            buffer, recording.motion[:, _file_columns(recording.skeleton, order)], fmt=f"%.{precision}f", delimiter=" "
        )
    return buffer.getvalue()


def _file_columns(skeleton: Skeleton, order: list[int]) -> np.ndarray:
    """Motion columns in the order the hierarchy is written (depth first): a skeleton built in
    code may list a joint's sibling before its children, and a reader expects the file's order."""
    slices = skeleton.joint_channel_slices()
    return np.concatenate([np.arange(slices[i].start, slices[i].stop) for i in order] or [np.arange(0)]).astype(
        np.int64
    )


# Deeper blocks are written at this indentation: readers ignore it, and a pathological chain of
# thousands of joints would otherwise cost depth² tabs.
_MAX_INDENT = 64


def _hierarchy_lines(skeleton: Skeleton) -> tuple[list[str], list[int]]:
    """The lines and the joints in the order they are written: a pre-order walk with an explicit
    stack (a recursive one fails on a 1000-joint-deep chain)."""
    children: dict[int, list[int]] = {i: [] for i in range(len(skeleton.joints))}
    for i, joint in enumerate(skeleton.joints):
        if joint.parent >= 0:
            children[joint.parent].append(i)
    out: list[str] = []
    order: list[int] = []
    stack: list[tuple[int, int, bool]] = [(0, 0, False)]  # (joint, depth, its children are written)
    while stack:
        index, depth, closing = stack.pop()
        joint = skeleton.joints[index]
        pad = "\t" * min(depth, _MAX_INDENT)
        inner = "\t" * min(depth + 1, _MAX_INDENT)
        if closing:
            for site in joint.end_sites:
                out += [f"{inner}End Site", f"{inner}{{", f"{inner}\tOFFSET {_fmt_offset(site)}", f"{inner}}}"]
            out.append(f"{pad}}}")
            continue
        order.append(index)
        out.append(f"{pad}{'ROOT' if joint.parent < 0 else 'JOINT'} {joint.name}")
        out.append(f"{pad}{{")
        # offsets keep every digit they were read with (1.87007e-05 must not become 1.9e-05)
        out.append(f"{inner}OFFSET {_fmt_offset(joint.offset)}")
        if joint.channels:
            out.append(f"{inner}CHANNELS {len(joint.channels)} {' '.join(SHORT_TO_BVH[c] for c in joint.channels)}")
        stack.append((index, depth, True))
        stack.extend((child, depth + 1, False) for child in reversed(children[index]))
    return out, order


def _fmt_offset(values) -> str:
    return " ".join(_fmt_exact(v) for v in values)


def _fmt_exact(value: float) -> str:
    """The shortest positional decimal that reads back as the same float."""
    text = np.format_float_positional(float(value), trim="-")
    return "0" if text == "-0" else text


def write_bvh(recording: Recording, path: str | Path, precision: int = 6) -> None:
    """Write atomically: the file is complete or untouched."""
    if not np.isfinite(recording.motion).all():
        raise ValueError("cannot write a recording with NaN or infinite values")
    atomic_write_text(path, format_bvh(recording, precision))
