"""Continuous takes rebuilt from the real recordings in ``../shared/data``, with the lab's cuts
as the truth (read in place, never copied).

- Shorin-Ryu, sessions 1 and 2, one take per group (24 takes): the group's files in order,
  joined by ``core/takes/joining.join_with_blends``: where consecutive files share their boundary
  frame (most kick and empi groups), each shared frame once, which rebuilds the lab's take
  exactly; where they were cut with gaps (the blocks), the last pose held for 0.1 s and a slerp
  return to the next file's first pose at rest at both ends (the largest joint turn at 250°/s,
  0.15–1 s).
- Bandai Namco: its files are separate takes of one action in fifteen styles, not cuts of one
  take; several styles of one action joined with the same hold and return make a take of that
  action's repetitions (each a different style: a harder case than one athlete's set).
- A mixed take (a kick group's files, then a block group's) for the template search, and a long
  take (a rebuilt take repeated, joined with returns) for speed and memory.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mocap_studio.core.bvh import read_bvh
from mocap_studio.core.dataset import natural_key
from mocap_studio.core.recording import Recording
from mocap_studio.core.takes.joining import JoinedTake, join_with_blends

SHARED_DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"
SHORIN = SHARED_DATA / "shorin_ryu"
BANDAI = SHARED_DATA / "bandai_namco_1"
SESSIONS = ("session1", "session2")
GROUPS = tuple(
    f"{technique}_{side}"
    for technique in ("age_uke", "empi", "gedan_barai", "hiza_geri", "mae_geri", "yoko_geri")
    for side in ("left", "right")
)
BLOCKS = ("age_uke_left", "age_uke_right", "gedan_barai_left", "gedan_barai_right")
# Bandai Namco: actions done once per style, a few styles each joined into one take
BANDAI_TAKES = {
    "bow": ("normal", "happy", "proud", "sad", "tired", "old"),
    "guide": ("normal", "active", "happy", "proud", "masculinity", "feminine"),
    "dash": ("normal", "active", "angry", "happy", "proud", "masculinity"),
}


def available() -> bool:
    return SHORIN.is_dir()


def group_files(folder: Path) -> list[Path]:
    return sorted(folder.glob("*.bvh"), key=lambda p: natural_key(p.name))


def read_group(folder: Path) -> list[Recording]:
    return [read_bvh(f) for f in group_files(folder)]


def shorin_take(session: str, group: str, **join) -> JoinedTake:
    """One group's take with the lab's cuts (module docstring); ``join``: other hold and return
    settings for ``join_with_blends``."""
    return join_with_blends(read_group(SHORIN / session / group), **join)


def shorin_take_text(session: str, group: str) -> str:
    """A consecutive group's take as BVH text made of the files' own lines: the first file's
    header (up to its first frame line) with the take's frame count, then every file's frame
    lines, each shared one once."""
    header, rows = None, []
    for k, file in enumerate(group_files(SHORIN / session / group)):
        lines = file.read_text().splitlines()
        start = next(i for i, line in enumerate(lines) if line.strip().lower().startswith("frame time")) + 1
        while not lines[start].split():
            start += 1
        header = header or lines[:start]
        rows += [line for line in lines[start:] if line.split()][1 if k else 0 :]
    frames_line = next(i for i, line in enumerate(header) if line.strip().lower().startswith("frames"))
    header = header[:frames_line] + [f"Frames: {len(rows)}"] + header[frames_line + 1 :]
    return "\n".join(header + rows) + "\n"


def bandai_take(action: str, styles=None) -> JoinedTake:
    styles = BANDAI_TAKES[action] if styles is None else styles
    files = [BANDAI / action / f"dataset-1_{action}_{style}_001.bvh" for style in styles]
    return join_with_blends([read_bvh(f) for f in files])


def mixed_take(session: str, kick: str, block: str) -> tuple[JoinedTake, int]:
    """A kick group's files then a block group's, one take; and how many of its cuts are kicks."""
    kicks = read_group(SHORIN / session / kick)
    blocks = read_group(SHORIN / session / block)
    return join_with_blends(kicks + blocks), len(kicks)


def long_take(take: JoinedTake, frames: int) -> JoinedTake:
    """The take repeated (joined to itself with returns) and cut to ``frames`` frames; its cuts
    are those that end inside."""
    copies = -(-frames // take.recording.frames) + 1
    joined = join_with_blends([take.recording] * copies)
    starts = [first for first, _ in joined.cuts]
    cuts = [(s + a, s + b) for s in starts for a, b in take.cuts if s + b < frames]
    return JoinedTake(joined.recording.with_motion(joined.recording.motion[:frames]), tuple(cuts))


def boundary_errors(found, truth, frame_time: float) -> np.ndarray:
    """Seconds between every true repetition's first and last frame and the nearest found
    boundary of the same kind (a start to the nearest found start, an end to the nearest end)."""
    found_starts = np.array([a for a, _ in found]) if found else np.array([np.inf])
    found_ends = np.array([b for _, b in found]) if found else np.array([np.inf])
    out = []
    for a, b in truth:
        out.append(np.min(np.abs(found_starts - a)))
        out.append(np.min(np.abs(found_ends - b)))
    return np.array(out) * frame_time
