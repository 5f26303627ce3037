"""core/pose_inputs.py and the check of core/la_rot.py's inputs: the recordings as rotations."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mocap_studio.core.la_rot import la_rot_inputs
from mocap_studio.core.pose_inputs import pose_inputs
from mocap_studio.core.recording import Recording
from support.rotation_support import random_motion, random_skeleton


def recordings_of(seed: int, count: int, joints: int = 4, frames: int = 6) -> list[Recording]:
    rng = np.random.default_rng(seed)
    skeleton = random_skeleton(rng, joints)
    out = []
    for _ in range(count):  # one structure, each recording with offsets of its own
        moved = [dataclasses.replace(j, offset=tuple(np.add(j.offset, rng.normal(0, 1, 3)))) for j in skeleton.joints]
        own = dataclasses.replace(skeleton, joints=tuple(moved))
        out.append(Recording(own, 0.01, random_motion(rng, own, frames)))
    return out


def test_every_recording_is_checked_against_the_first():
    good = recordings_of(4, 2)
    odd = recordings_of(5, 1, joints=5)[0]
    for order in ([odd, *good], [good[0], odd, good[1]], [*good, odd]):
        with pytest.raises(ValueError, match="does not match"):
            la_rot_inputs(order)


def test_the_reference_recording_gives_the_offsets_and_is_the_first_by_default():
    recordings = recordings_of(6, 3)
    offsets = [np.array([j.offset for j in r.skeleton.joints]) for r in recordings]
    assert not np.allclose(offsets[0], offsets[2])
    default = pose_inputs(recordings, 8)
    assert default.reference == 0 and np.allclose(default.offsets, offsets[0])
    third = pose_inputs(recordings, 8, reference=2)
    assert third.reference == 2 and np.allclose(third.offsets, offsets[2])
    assert default.quaternions.shape[:2] == (3, 8)
