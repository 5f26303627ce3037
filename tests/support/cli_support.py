"""The command line in a child process, and a small dataset on disk for it."""

from __future__ import annotations

import subprocess
import sys

import pytest

from mocap_studio.core.bvh import write_bvh
from support.synthetic import synthetic_group


def cli(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "mocap_studio", *map(str, args)], capture_output=True, text=True, cwd=cwd
    )


@pytest.fixture()
def dataset(tmp_path):
    root = tmp_path / "data"
    for name, flip in (("kicks/clean", ()), ("kicks/flipped", (1, 3))):
        for i, rec in enumerate(synthetic_group(5, seed=len(name), flip=flip)):
            write_bvh(rec, root / name / f"sample{i}.bvh")
    return root
