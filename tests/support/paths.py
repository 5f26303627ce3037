"""Where the tests find the repository and the real recordings beside it, and whether a screen is there."""

from __future__ import annotations

import os
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
SHARED_DATA = REPO.parent / "shared" / "data"
REAL_SESSION1 = SHARED_DATA / "shorin_ryu" / "session1"
REAL_SESSION2 = SHARED_DATA / "shorin_ryu" / "session2"
TEST_DATA = REPO / "tests" / "data"  # small files of the tests' own (old session formats)


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY")) or os.environ.get("QT_QPA_PLATFORM") == "offscreen"
