"""Small synthetic datasets for the review workspace and GUI tests (written as BVH files).

Each group has K recordings of a few joints with slightly different lengths and noise. In every
group ``Chest.Rz`` swings through ±180°, so recordings wrap at different moments: the case the
paper's preprocessing exists for and the one that gets flagged when it goes wrong.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mocap_studio.core.bvh import write_bvh
from mocap_studio.core.recording import Recording
from mocap_studio.core.skeleton import Joint, Skeleton

ROTATIONS = ("Rz", "Ry", "Rx")


def small_skeleton() -> Skeleton:
    return Skeleton(
        joints=(
            Joint("Hips", -1, (0.0, 90.0, 0.0), ("Dx", "Dy", "Dz", *ROTATIONS)),
            Joint("Chest", 0, (0.0, 20.0, 0.0), ROTATIONS),
            Joint("Head", 1, (0.0, 25.0, 0.0), ROTATIONS, end_sites=((0.0, 10.0, 0.0),)),
            Joint("LeftArm", 1, (15.0, 20.0, 0.0), ROTATIONS, end_sites=((25.0, 0.0, 0.0),)),
            Joint("LeftThigh", 0, (8.0, -5.0, 0.0), ROTATIONS),
            Joint("LeftLeg", 4, (0.0, -40.0, 0.0), ROTATIONS, end_sites=((0.0, -40.0, 0.0),)),
        )
    )


def synthetic_recording(skeleton: Skeleton, frames: int, rng: np.random.Generator, phase: float = 0.0) -> Recording:
    t = np.linspace(0.0, 1.0, frames)
    motion = np.zeros((frames, skeleton.channel_count))
    for j, name in enumerate(skeleton.channel_names):
        joint, axis = name.rsplit(".", 1)
        if axis.startswith("D"):
            motion[:, j] = {"Dx": 0.0, "Dy": 90.0, "Dz": 0.0}[axis]
            continue
        amplitude = 20.0 + 7.0 * (j % 5)
        motion[:, j] = amplitude * np.sin(2 * np.pi * (t + phase) + j) + rng.normal(0, 1.0, frames)
    chest = skeleton.channel_index("Chest.Rz")
    # swings from 150° to 210° and back: wrapped into [−180, 180) it jumps by 360 twice
    motion[:, chest] = 180.0 + 30.0 * np.sin(2 * np.pi * (t + phase)) + rng.normal(0, 1.0, frames)
    motion[:, chest] = np.mod(motion[:, chest] + 180.0, 360.0) - 180.0
    return Recording(skeleton=skeleton, frame_time=0.01, motion=motion)


def write_group(directory: Path, count: int = 5, seed: int = 0, base_frames: int = 60) -> list[Path]:
    rng = np.random.default_rng(seed)
    skeleton = small_skeleton()
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for k in range(count):
        recording = synthetic_recording(skeleton, base_frames + 3 * k, rng, phase=0.01 * k)
        path = directory / f"sample{k}.bvh"
        write_bvh(recording, path)
        paths.append(path)
    return paths


def write_small_dataset(root: Path, count: int = 5) -> Path:
    """root/session1/{kick_left,kick_right}, root/session2/punch: three groups."""
    write_group(root / "session1" / "kick_left", count, seed=1)
    write_group(root / "session1" / "kick_right", count, seed=2, base_frames=50)
    write_group(root / "session2" / "punch", count, seed=3, base_frames=45)
    return root


def write_broken_dataset(root: Path) -> dict[str, str]:
    """A group with good recordings and a few broken files; returns file -> what is wrong."""
    group = root / "mixed"
    write_group(group, 4, seed=4)
    broken = {
        "mixed/empty.bvh": "",
        "mixed/truncated.bvh": (group / "sample0.bvh").read_text().split("MOTION")[0],
        "mixed/garbage.bvh": "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 zero\n}\n",
    }
    for rel, text in broken.items():
        (root / rel).write_text(text)
    write_group(root / "only_good", 3, seed=5)
    return broken
