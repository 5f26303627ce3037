"""A take opened as a group (core/takes/take_group.py): the demo's take read and cut into the
repetitions its manifest holds, the slices exact, the speed the cutter settles on; a take the
cutter refuses is one line, and the file is only ever read."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from mocap_studio.core.bvh import read_bvh
from mocap_studio.core.errors import MocapInputError
from mocap_studio.core.takes.cutter import DEFAULTS
from mocap_studio.core.takes.features import take_signals
from mocap_studio.core.takes.take_group import TakeGroup, cut_take_file
from support.bvh_samples import VALID
from support.demo import manifest_of


def test_a_demo_take_becomes_a_group_of_its_ten_repetitions(demo_dataset):
    entry = next(t for t in manifest_of(demo_dataset)["takes"] if t["group"] == "kicks/mae_geri_right")
    file = demo_dataset / entry["file"]
    before = hashlib.sha256(file.read_bytes()).hexdigest()
    steps = []
    group = cut_take_file(demo_dataset, file, lambda done, total, message: steps.append((done, total)))
    assert group.path == entry["file"] and steps[0] == (0, 3) and steps[-1] == (3, 3)
    take = read_bvh(file)
    group_input = group.group_input()
    assert len(group_input.recordings) == 10 and group_input.path == entry["file"]
    for recording, repetition, truth in zip(group_input.recordings, group.cuts.repetitions, entry["repetitions"]):
        np.testing.assert_array_equal(recording.motion, take.motion[repetition.first : repetition.last + 1])
        assert repetition.first <= truth["moving_first"] and repetition.last >= truth["moving_last"]
    np.testing.assert_array_equal(group.speed, take_signals(take, DEFAULTS.speed_smoothing).speed)
    assert group.slices.sha256 == before == hashlib.sha256(file.read_bytes()).hexdigest()  # read, never written


def test_a_take_the_cutter_refuses_is_one_line_naming_it(tmp_path):
    file = tmp_path / "short.take.bvh"
    file.write_text(VALID)
    with pytest.raises(MocapInputError) as refused:
        cut_take_file(tmp_path, file)
    assert refused.value.describe().startswith(f"{file}: the take lasts ") and "\n" not in refused.value.describe()
    with pytest.raises(MocapInputError, match="not cut yet"):
        TakeGroup(tmp_path, file).group_input()
