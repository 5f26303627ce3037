"""core/group_input.py: what a group hands to the averaging, and what it says about left-out files."""

from __future__ import annotations

import pytest

from mocap_studio.core.bvh import read_bvh
from mocap_studio.core.dataset import scan_dataset
from mocap_studio.core.errors import BvhError, GroupError
from mocap_studio.core.group_input import GroupInput
from support.bvh_samples import VALID


def test_a_left_out_file_is_named_with_the_line_of_its_problem(tmp_path):
    group = tmp_path / "kick"
    group.mkdir()
    for name in ("a.bvh", "b.bvh"):
        (group / name).write_text(VALID)
    (group / "bad.bvh").write_text(VALID.replace("1.5 2 3 11", "1.5 two 3 11"))
    (group / "empty.bvh").write_text("")
    with pytest.raises(BvhError) as bad:
        read_bvh(group / "bad.bvh")
    assert bad.value.line is not None
    with pytest.raises(BvhError) as empty:
        read_bvh(group / "empty.bvh")
    reasons = {left.name: left.reason for left in GroupInput.from_group(scan_dataset(tmp_path).groups[0]).left_out}
    assert reasons["kick/bad.bvh"] == f"line {bad.value.line}: {bad.value.message}"
    if empty.value.line is None:  # a problem of the whole file has no line
        assert reasons["kick/empty.bvh"] == empty.value.message


def test_one_recording_is_not_a_group(tmp_path):
    (tmp_path / "a.bvh").write_text(VALID)
    recordings = scan_dataset(tmp_path).groups[0].recordings
    with pytest.raises(GroupError, match="1 recording"):
        GroupInput.from_recordings(recordings, path="solo").check_averageable()
