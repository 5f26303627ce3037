"""The review edits: leave a recording out of the average (with a reason), and mark
a flag resolved. Oracles: averaging the other recordings directly; the edit list itself."""

from __future__ import annotations

import numpy as np
import pytest

from mocap_studio.core.edits import (
    ExcludeRecordingEdit,
    FlagEdit,
    ResolveFlagEdit,
    apply_edits,
    edit_from_json,
    excluded_recordings,
    resolution_of,
)
from mocap_studio.core.engine import average_group
from mocap_studio.core.errors import GroupError
from mocap_studio.core.group_input import GroupInput
from support.synthetic import synthetic_group


@pytest.fixture(scope="module")
def recordings():
    return synthetic_group(5, flip=(2,))


def test_excluding_a_recording_averages_the_others_and_says_why(recordings):
    group = GroupInput.from_recordings(recordings, path="g")
    edit = ExcludeRecordingEdit(group.names[2], "duplicate of recording2")
    edited = average_group(group, edits=[edit])
    others = GroupInput.from_recordings([r for i, r in enumerate(recordings) if i != 2], path="g")
    direct = average_group(others)
    assert edited.recording_names == [n for n in group.names if n != group.names[2]]
    for method in ("la", "na"):
        np.testing.assert_array_equal(edited.curves[method]["Arm.Rz"], direct.curves[method]["Arm.Rz"])
    assert [f.reason for f in edited.flags] == [f.reason for f in direct.flags]
    assert any("left out recording3.bvh" in w or "left out recording3" in w for w in edited.warnings)
    assert any("duplicate of recording2" in w for w in edited.warnings)
    assert edited.applied[-1].describe() == f"excluded {group.names[2]} from the average (duplicate of recording2)"
    assert excluded_recordings(edited.edits) == {group.names[2]: "duplicate of recording2"}


def test_exclusion_round_trips_and_refuses_to_leave_fewer_than_two(recordings):
    edit = ExcludeRecordingEdit("a/b.bvh", "  late start ")
    assert edit.reason == "late start"
    assert edit.to_json() == {"kind": "exclude_recording", "recording": "a/b.bvh", "reason": "late start"}
    assert edit_from_json(edit.to_json()) == edit
    two = GroupInput.from_recordings(recordings[:2], path="g")
    with pytest.raises(GroupError, match="needs 2"):
        ExcludeRecordingEdit(two.names[0]).apply_to_input(two)
    assert ExcludeRecordingEdit("not/there.bvh").apply_to_input(two) is two
    with pytest.raises(ValueError):
        ExcludeRecordingEdit("")


def test_a_resolved_flag_is_the_latest_resolve_edit_of_its_channel(recordings):
    result = average_group(recordings, group_path="g")
    flagged = result.flagged_channels()[0]
    edits = [ResolveFlagEdit(flagged, True, "fixed by LCAC"), FlagEdit("Arm.Ry", "flagged")]
    assert apply_edits(result, edits) == []
    assert result.flagged_channels()[0] == flagged  # still flagged: resolved is a note, not an unflag
    assert resolution_of(result.edits, flagged).note == "fixed by LCAC"
    assert resolution_of(result.edits, "Arm.Ry") is None
    apply_edits(result, [*edits, ResolveFlagEdit(flagged, False)])
    assert resolution_of(result.edits, flagged) is None
    assert ResolveFlagEdit(flagged, False).describe() == f"reopened the flag of {flagged}"
    assert edit_from_json(edits[0].to_json()) == edits[0]


def test_flag_reasons_count_frames_as_the_3d_view_and_give_the_plots_seconds():
    from mocap_studio.core.flagging import residual_jump_flags
    from mocap_studio.core.preprocessing import ChannelStages

    rescaled = np.zeros((3, 50))
    rescaled[1, 21:] = 200.0  # X2 jumps between index 20 and 21: the 3D view's frames 21 and 22
    stages = ChannelStages(rescaled, rescaled, rescaled)
    (flag,) = residual_jump_flags("A.Rz", stages, {}, 120.0, frame_time=0.01)
    assert "X2" in flag.reason and "between frames 21 and 22 (0.20 s)" in flag.reason
    assert flag.recordings == (1,)
