"""Shared pieces of the fuzz and kill suites: how many cases, real samples, mutations, counts.

``MOCAP_FUZZ_EXAMPLES=5000 python -m pytest tests/test_fuzz_*.py`` runs every property with 5000
examples (the kill harness with a hundredth as many kills, at least 3); without it CI runs a few.
``MOCAP_FUZZ_REPORT=counts.jsonl`` appends each suite's counts (cases tried, clear errors, ...).
"""

from __future__ import annotations

import functools
import json
import os
import re
from collections import Counter
from pathlib import Path

import pytest
from hypothesis import strategies as st

SHARED_DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"


def fuzz_examples(default: int) -> int:
    value = os.environ.get("MOCAP_FUZZ_EXAMPLES")
    return max(1, int(value)) if value else default


# ---- counts -----------------------------------------------------------------------------------

COUNTS: dict[str, Counter] = {}


def count(suite: str, outcome: str, how_many: int = 1) -> None:
    COUNTS.setdefault(suite, Counter())[outcome] += how_many


@pytest.fixture(scope="module", autouse=False)
def fuzz_counts():
    """Module fixture: writes the counts of the module's suites where MOCAP_FUZZ_REPORT says."""
    yield COUNTS
    target = os.environ.get("MOCAP_FUZZ_REPORT")
    if target:
        with open(target, "a", encoding="utf-8") as fh:
            for suite, counter in sorted(COUNTS.items()):
                fh.write(json.dumps({"suite": suite, **counter}) + "\n")
    COUNTS.clear()


# ---- real samples -----------------------------------------------------------------------------


def real_sample_files() -> list[Path]:
    """Two recordings of each real dataset (first file of the first two groups), or none."""
    files = []
    for dataset in ("shorin_ryu", "bandai_namco_1"):
        groups = sorted({p.parent for p in (SHARED_DATA / dataset).rglob("*.bvh")})
        files += [sorted(g.glob("*.bvh"))[0] for g in groups[:2]]
    return files


def trimmed(text: str, frames: int) -> str:
    """The file's own text with only its first ``frames`` frame lines (and Frames: adjusted)."""
    head, motion = re.split(r"(?m)^MOTION\s*$", text, maxsplit=1)
    lines = motion.strip("\n").splitlines()
    frame_time = next(i for i, line in enumerate(lines) if line.lower().startswith("frame time"))
    kept = [line for line in lines[frame_time + 1 :] if line.strip()][:frames]
    return head + "MOTION\n" + f"Frames: {len(kept)}\n" + lines[frame_time] + "\n" + "\n".join(kept) + "\n"


def real_bases(frames: int = 30) -> list[bytes]:
    bases = _real_bases(frames)
    if not bases:
        pytest.skip(f"real recordings not found at {SHARED_DATA}")
    return bases


@functools.cache
def _real_bases(frames: int) -> list[bytes]:
    return [trimmed(f.read_text(encoding="utf-8"), frames).encode() for f in real_sample_files()]


# ---- mutations --------------------------------------------------------------------------------

INTERESTING = [
    b"nan",
    b"inf",
    b"-inf",
    b"1e100",
    b"-1e100",
    b"1e309",
    b"1e6",
    b"-1000000.5",
    b"0x10",
    b"1_0",
    b"{",
    b"}",
    b"{ }",
    b"ROOT",
    b"JOINT",
    b"End",
    b"End Site",
    b"Site",
    b"CHANNELS",
    b"CHANNELS 0",
    b"OFFSET",
    b"MOTION",
    b"HIERARCHY",
    b"Frames:",
    b"Frames: 0",
    b"Frame Time: 0",
    b"Frame Time:",
    b"99999999999999999999",
    b"-3",
    b"0",
    b"",
    b"Xrotation",
    b"Zposition",
    b"Wrotation",
    b"\xef\xbb\xbf",
    b"\xe9",
    b"\x00",
    b"\r",
    b"\t",
    b"\xc3\xa9",
    b"Hips",
    b"joint_Root",
]
LINES = [
    b"JOINT x",
    b"{",
    b"}",
    b"End Site",
    b"OFFSET 0 0 0",
    b"CHANNELS 3 Zrotation Xrotation Yrotation",
    b"MOTION",
    b"Frames: 1",
    b"Frame Time: 0.01",
    b"ROOT r",
    b"",
]
KINDS = [
    "delete",
    "insert",
    "replace",
    "truncate",
    "token",
    "line_delete",
    "line_copy",
    "line_swap",
    "line_insert",
    "bom",
    "crlf",
]


def _tokens(data: bytes, hierarchy_only: bool) -> list[tuple[int, int]]:
    end = data.find(b"MOTION") if hierarchy_only else -1
    spans = [m.span() for m in re.finditer(rb"\S+", data[: end if end > 0 else len(data)])]
    return spans or [(0, 0)]


def mutate(data: bytes, kind: str, where: int, payload: bytes, focus: bool) -> bytes:
    """One mutation at a position picked by ``where`` (modulo the size of what it picks from)."""
    if kind in ("delete", "insert", "replace", "truncate"):
        at = where % max(len(data), 1)
        if kind == "delete":
            return data[:at] + data[at + max(len(payload), 1) :]
        if kind == "insert":
            return data[:at] + payload + data[at:]
        if kind == "replace":
            return data[:at] + payload + data[at + len(payload) :]
        return data[:at]
    if kind == "token":
        spans = _tokens(data, focus)
        start, end = spans[where % len(spans)]
        return data[:start] + payload + data[end:]
    if kind == "bom":
        return b"\xef\xbb\xbf" + data
    if kind == "crlf":
        return data.replace(b"\n", b"\r\n")
    lines = data.split(b"\n")
    i, j = where % len(lines), (where // 7) % len(lines)
    if kind == "line_delete":
        del lines[i]
    elif kind == "line_copy":
        lines.insert(j, lines[i])
    elif kind == "line_swap":
        lines[i], lines[j] = lines[j], lines[i]
    else:
        lines.insert(i, payload)
    return b"\n".join(lines)


def mutation_lists(max_size: int = 4):
    payload = st.one_of(st.sampled_from(INTERESTING), st.sampled_from(LINES), st.binary(min_size=1, max_size=6))
    one = st.tuples(st.sampled_from(KINDS), st.integers(0, 2**31), payload, st.booleans())
    return st.lists(one, min_size=1, max_size=max_size)


def apply_mutations(data: bytes, mutations) -> bytes:
    for kind, where, payload, focus in mutations:
        data = mutate(data, kind, where, payload, focus)
    return data
