"""A take's group (core/takes/slices.py, GroupInput.from_take) and the edits of its cuts
(core/edits/take_cuts.py): exact slices with stable names; every edit's cuts against the list
written out by hand; what an edit cannot do said in words (a take changed on disk, a cut gone,
crossing cuts, a repetition too short, one left); JSON round trips; the engine averaging the
slices as it averages the same frames as recordings of their own."""

from __future__ import annotations

import numpy as np
import pytest

from mocap_studio.core.edits import (
    DropRepetitionEdit,
    ExcludeRecordingEdit,
    FlagEdit,
    MergeRepetitionsEdit,
    MoveCutEdit,
    SplitRepetitionEdit,
    cuts_after,
    edit_from_json,
)
from mocap_studio.core.engine import average_group
from mocap_studio.core.errors import GroupError
from mocap_studio.core.group_input import GroupInput
from mocap_studio.core.parameters import AveragingParameters
from mocap_studio.core.recording import Recording
from mocap_studio.core.takes.slices import TakeSlices, slice_name
from support.synthetic import SKELETON, synthetic_group

SPANS = ((0, 20), (20, 45), (45, 70), (75, 99))  # back to back, then a gap of frames 71-74


@pytest.fixture(scope="module")
def slices():
    motion = np.arange(100 * 9, dtype=float).reshape(100, 9) % 97
    take = Recording(SKELETON, 0.01, motion, source_sha256="a" * 64)
    return TakeSlices("kicks/front.take.bvh", take, SPANS)


def sha(slices):
    return slices.sha256


def test_a_take_group_averages_exact_slices_named_by_their_frames(slices):
    group_input = GroupInput.from_take("kicks/front.take.bvh", slices)
    assert group_input.names == (
        "kicks/front@0-20.bvh",
        "kicks/front@20-45.bvh",
        "kicks/front@45-70.bvh",
        "kicks/front@75-99.bvh",
    )
    for recording, (first, last) in zip(group_input.recordings, SPANS):
        np.testing.assert_array_equal(recording.motion, slices.take.motion[first : last + 1])
        assert recording.frame_time == 0.01 and recording.skeleton is slices.take.skeleton
    hashes = {r.source_sha256 for r in group_input.recordings}
    assert len(hashes) == 4 and slices.sha256 not in hashes  # each slice its own content
    assert slice_name("a/take.bvh", (3, 9)) == "a/take@3-9.bvh" and slice_name("x.take.bvh", (0, 1)) == "x@0-1.bvh"


@pytest.mark.parametrize(
    ("make", "expected"),
    [
        (lambda s: MoveCutEdit(20, 25, s, 0.01), ((0, 25), (25, 45), (45, 70), (75, 99))),  # both sides move
        (lambda s: MoveCutEdit(70, 72, s, 0.01), ((0, 20), (20, 45), (45, 72), (75, 99))),  # an end before a gap
        (lambda s: MoveCutEdit(0, 5, s, 0.01), ((5, 20), (20, 45), (45, 70), (75, 99))),  # the lead trimmed
        (lambda s: SplitRepetitionEdit(30, s, 0.01), ((0, 20), (20, 30), (30, 45), (45, 70), (75, 99))),
        (lambda s: MergeRepetitionsEdit(45, s, 0.01), ((0, 20), (20, 70), (75, 99))),
        (lambda s: MergeRepetitionsEdit(70, s, 0.01), ((0, 20), (20, 45), (45, 99))),  # across the gap
        (lambda s: DropRepetitionEdit(0, 20, s, 0.01, "false start"), ((20, 45), (45, 70), (75, 99))),
    ],
)
def test_each_edit_of_the_cuts_gives_the_cuts_written_out_by_hand(slices, make, expected):
    edit = make(sha(slices))
    group_input = edit.apply_to_input(GroupInput.from_take("kicks/front.take.bvh", slices))
    assert group_input.take.spans == expected
    assert group_input.names == tuple(slice_name("kicks/front.take.bvh", span) for span in expected)
    assert edit_from_json(edit.to_json()) == edit and edit.acts_before_averaging and edit.channels == ()


@pytest.mark.parametrize(
    ("make", "why"),
    [
        (lambda s: MoveCutEdit(21, 25, s, 0.01), r"no cut at frame 21 \(0\.21 s\) any more"),
        (lambda s: MoveCutEdit(20, 46, s, 0.01), "would cross the cut at frame 45"),
        (lambda s: MoveCutEdit(45, 20, s, 0.01), "would cross the cut at frame 20"),
        (lambda s: MoveCutEdit(99, 100, s, 0.01), "outside the take"),
        (lambda s: SplitRepetitionEdit(72, s, 0.01), "no repetition runs through frame 72"),
        (lambda s: SplitRepetitionEdit(20, s, 0.01), "no repetition runs through frame 20"),
        (lambda s: MergeRepetitionsEdit(99, s, 0.01), r"no repetition ends at frame 99 \(0\.99 s\) before another"),
        (lambda s: DropRepetitionEdit(0, 21, s, 0.01), "no repetition from frame 0 to 21 any more"),
        (lambda s: MoveCutEdit(20, 25, "b" * 64, 0.01), "the take changed on disk since this edit"),
    ],
)
def test_what_an_edit_cannot_do_is_said_and_averaging_refuses_it(slices, make, why):
    edit = make(sha(slices))
    assert edit.problem_on(slices) is not None
    with pytest.raises(GroupError, match=why):
        edit.apply_to_input(GroupInput.from_take("kicks/front.take.bvh", slices))


def test_a_take_keeps_two_repetitions_and_a_plain_group_has_no_cuts(slices):
    two = slices.with_spans(((0, 40), (40, 99)))
    for edit in (DropRepetitionEdit(0, 40, sha(slices), 0.01), MergeRepetitionsEdit(40, sha(slices), 0.01)):
        assert "would leave one repetition; averaging needs two" in edit.problem_on(two)
    plain = GroupInput.from_recordings(synthetic_group(3), path="g")
    with pytest.raises(GroupError, match="the group is no take"):
        MoveCutEdit(20, 25, sha(slices), 0.01).apply_to_input(plain)


def test_edits_apply_in_order_and_one_that_no_longer_can_is_set_aside_with_why(slices):
    s = sha(slices)
    edits = [
        SplitRepetitionEdit(30, s, 0.01),
        MoveCutEdit(30, 33, s, 0.01),  # the cut the split made
        FlagEdit("Arm.Rz", "flagged"),  # no edit of the cuts: not theirs to judge
        MoveCutEdit(30, 35, s, 0.01),  # that cut is at 33 now
        DropRepetitionEdit(75, 99, s, 0.01),
    ]
    spans, refused = cuts_after(slices, edits)
    assert spans == ((0, 20), (20, 33), (33, 45), (45, 70))
    assert refused == [(edits[3], "no cut at frame 30 (0.30 s) any more")]


def test_a_repetition_left_out_stays_out_when_the_cuts_change(slices):
    group_input = GroupInput.from_take("kicks/front.take.bvh", slices)
    group_input = ExcludeRecordingEdit("kicks/front@75-99.bvh", "stumbled").apply_to_input(group_input)
    group_input = MoveCutEdit(20, 25, sha(slices), 0.01).apply_to_input(group_input)
    assert group_input.names == ("kicks/front@0-25.bvh", "kicks/front@25-45.bvh", "kicks/front@45-70.bvh")
    assert [left.name for left in group_input.left_out] == ["kicks/front@75-99.bvh"]


def test_edits_describe_themselves_in_seconds_and_bad_fields_are_refused(slices):
    s = sha(slices)
    assert MoveCutEdit(20, 25, s, 0.01).describe() == "moved the cut at 0.20 s to 0.25 s (frame 20 → 25)"
    assert SplitRepetitionEdit(30, s, 0.01).describe() == "split the repetition at 0.30 s in two (frame 30)"
    assert MergeRepetitionsEdit(45, s, 0.01).describe() == (
        "merged the repetitions either side of 0.45 s into one (frame 45)"
    )
    assert DropRepetitionEdit(0, 20, s, 0.01, " false start ").describe() == (
        "dropped the repetition 0.00–0.20 s (frames 0–20): false start"
    )
    for bad in (
        lambda: MoveCutEdit(-1, 3, s, 0.01),
        lambda: MoveCutEdit(True, 3, s, 0.01),
        lambda: SplitRepetitionEdit(3.5, s, 0.01),
        lambda: SplitRepetitionEdit(3, "abc", 0.01),
        lambda: SplitRepetitionEdit(3, s, 0.0),
    ):
        with pytest.raises(ValueError):
            bad()


@pytest.mark.slow
def test_the_engine_averages_a_take_as_it_averages_its_repetitions_as_files():
    recordings = synthetic_group(4, seed=3)
    motion = np.concatenate([r.motion for r in recordings])
    ends = np.cumsum([r.frames for r in recordings])
    spans = tuple((int(e - r.frames), int(e - 1)) for e, r in zip(ends, recordings))
    take = Recording(SKELETON, 0.01, motion, source_sha256="c" * 64)
    slices = TakeSlices("t.take.bvh", take, spans)
    parameters = AveragingParameters(methods=("la", "na"))
    drop = DropRepetitionEdit(*spans[1], "c" * 64, 0.01, "false start")
    as_take = average_group(GroupInput.from_take("t.take.bvh", slices), parameters, edits=[drop])
    as_files = average_group([r for i, r in enumerate(recordings) if i != 1], parameters, group_path="t.take.bvh")
    assert as_take.recording_names == [slice_name("t.take.bvh", s) for i, s in enumerate(spans) if i != 1]
    for method in ("la", "na"):
        for channel in as_files.channels:
            np.testing.assert_array_equal(as_take.curves[method][channel], as_files.curves[method][channel])
    assert [r.describe() for r in as_take.applied] == [drop.describe()]
