"""Small synthetic groups for the 3D review tests: a stick humanoid doing a slow arm swing.

One joint can be made noisy across the recordings, so the test data itself decides which joint
a template deviates from the sources most.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mocap_studio.core.bvh import write_bvh
from mocap_studio.core.recording import Recording
from mocap_studio.core.skeleton import Joint, Skeleton

ROT = ("Rz", "Ry", "Rx")


def humanoid_skeleton() -> Skeleton:
    """Y up, facing +Z (the performer's left is +X), lengths in cm like the suit."""
    return Skeleton(
        (
            Joint("Hips", -1, (0.0, 0.0, 0.0), ("Dx", "Dy", "Dz") + ROT),
            Joint("LeftThigh", 0, (9.0, -5.0, 0.0), ROT),
            Joint("LeftLeg", 1, (0.0, -42.0, 0.0), ROT, end_sites=((0.0, -40.0, 0.0),)),
            Joint("RightThigh", 0, (-9.0, -5.0, 0.0), ROT),
            Joint("RightLeg", 3, (0.0, -42.0, 0.0), ROT, end_sites=((0.0, -40.0, 0.0),)),
            Joint("Spine", 0, (0.0, 10.0, 0.0), ROT),
            Joint("Neck", 5, (0.0, 40.0, 0.0), ROT, end_sites=((0.0, 20.0, 0.0),)),
            Joint("LeftArm", 5, (18.0, 36.0, 0.0), ROT),
            Joint("LeftForearm", 7, (28.0, 0.0, 0.0), ROT, end_sites=((26.0, 0.0, 0.0),)),
            Joint("RightArm", 5, (-18.0, 36.0, 0.0), ROT),
            Joint("RightForearm", 9, (-28.0, 0.0, 0.0), ROT, end_sites=((-26.0, 0.0, 0.0),)),
        )
    )


def synthetic_recordings(
    count: int = 4,
    frames: int = 40,
    *,
    seed: int = 0,
    noisy_joint: str | None = "LeftForearm",
    noise_degrees: float = 35.0,
    frame_time: float = 0.01,
) -> list[Recording]:
    rng = np.random.default_rng(seed)
    skeleton = humanoid_skeleton()
    t = np.linspace(0.0, 1.0, frames)
    base = np.zeros((frames, skeleton.channel_count))
    base[:, skeleton.channel_index("Hips.Dy")] = 90.0
    base[:, skeleton.channel_index("LeftArm.Rz")] = 60.0 * np.sin(np.pi * t)  # raise the left arm
    base[:, skeleton.channel_index("RightArm.Rz")] = -30.0 * np.sin(np.pi * t)
    base[:, skeleton.channel_index("RightThigh.Rx")] = -50.0 * np.sin(np.pi * t)  # a slow knee lift
    base[:, skeleton.channel_index("RightLeg.Rx")] = 60.0 * np.sin(np.pi * t)
    noisy = set()
    if noisy_joint is not None:
        noisy = {skeleton.channel_index(f"{noisy_joint}.{c}") for c in ROT}
    recordings = []
    for i in range(count):
        motion = base.copy()
        for column in range(6, skeleton.channel_count):
            spread = noise_degrees if column in noisy else 1.5
            motion[:, column] += rng.normal(0.0, spread) + 0.3 * spread * np.sin(2 * np.pi * t + rng.uniform(0, 6))
        recordings.append(Recording(skeleton, frame_time, motion, source=Path(f"take{i + 1}.bvh")))
    return recordings


def synthetic_result(count: int = 4, frames: int = 40, **options):
    from mocap_studio.core.engine import average_group

    return average_group(synthetic_recordings(count, frames, **options), group_path="synthetic")


def write_group(directory: Path, recordings: list[Recording]) -> Path:
    directory.mkdir(parents=True, exist_ok=True)
    for i, recording in enumerate(recordings):
        write_bvh(recording, directory / f"sample{i}.bvh")
    return directory


def overlapping_pairs(scene) -> list[tuple[str, str]]:
    """Shown skeletons of a ReviewScene whose floor footprints overlap (overlaid templates do so
    on purpose and count once)."""
    shown = [s for s in scene.skeletons if s.visible or s.role == "source"]
    if scene.overlay_templates:
        shown = [s for s in shown if s.role == "source"] + [t for t in shown if t.role == "template"][:1]
    prints = [(s.key, scene.footprint(s)) for s in shown]
    return [(a, b) for i, (a, fa) in enumerate(prints) for b, fb in prints[i + 1 :] if footprints_overlap(fa, fb)]


def footprints_overlap(a, b) -> bool:
    return (
        a.across[0] < b.across[1]
        and b.across[0] < a.across[1]
        and a.forward[0] < b.forward[1]
        and b.forward[0] < a.forward[1]
    )


def drawn_centres(mesh) -> np.ndarray:
    """(P, 3) where a skeleton mesh draws its points now: the centre of each sphere of a
    SkeletonMesh, the vertices of a LineSkeletonMesh."""
    if hasattr(mesh, "joints_mesh"):
        return np.asarray(mesh.joints_mesh.points).reshape(mesh.point_count, -1, 3).mean(axis=1)
    return np.asarray(mesh.mesh.points).copy()
