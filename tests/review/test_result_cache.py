"""Results kept on disk beside the session (review/result_cache.py): a reopened dataset shows
every group's state, flags, edits and curves without averaging; anything changed or damaged is
averaged again. The oracle is the result averaged in memory."""

from __future__ import annotations

import os

import numpy as np
import pytest

from mocap_studio.core.edits import ExcludeRecordingEdit
from mocap_studio.review.workspace import GroupState, Workspace
from support.review_datasets import write_small_dataset

GROUP = "session1/kick_left"


@pytest.fixture
def dataset(tmp_path):
    return write_small_dataset(tmp_path / "ds")


def _averaged(dataset):
    workspace = Workspace()
    workspace.open_dataset(dataset)
    for group in workspace.groups_to_average():
        workspace.average_now(group)
    return workspace


def _reopened(dataset, monkeypatch=None, *, after=None):
    if after is not None:
        after.close_session()  # one workspace holds a dataset's session at a time (the others read only)
    workspace = Workspace()
    if monkeypatch is not None:  # averaging would raise: the results must come from the disk
        monkeypatch.setattr(workspace, "run_job", lambda *a, **k: pytest.fail("averaged again"))
    workspace.open_dataset(dataset)
    return workspace


def _assert_same(a, b):
    assert a.recording_names == b.recording_names and a.channels == b.channels and a.frames == b.frames
    assert [(f.channel, f.kind, f.reason, f.recordings) for f in a.flags] == [
        (f.channel, f.kind, f.reason, f.recordings) for f in b.flags
    ]
    for method in a.methods:
        for channel in a.channels:
            np.testing.assert_array_equal(a.curves[method][channel], b.curves[method][channel])
            assert a.metrics[method][channel].rmsd == b.metrics[method][channel].rmsd
            np.testing.assert_array_equal(
                a.metrics[method][channel].rmsd_per_recording, b.metrics[method][channel].rmsd_per_recording
            )
    for channel in a.channels:
        for stage in ("raw", "corrected", "rescaled"):
            np.testing.assert_array_equal(getattr(a.stages[channel], stage), getattr(b.stages[channel], stage))
    for method in a.variances:
        for channel in a.variances[method]:
            np.testing.assert_array_equal(a.variances[method][channel], b.variances[method][channel])
    for x, y in zip(a.sources, b.sources):
        np.testing.assert_array_equal(x.motion, y.motion)
    np.testing.assert_array_equal(a.base_motion, b.base_motion)
    for method in a.methods:
        np.testing.assert_array_equal(a.template(method).motion, b.template(method).motion)
    assert list(a.rotation_motion) == list(b.rotation_motion) and a.method_details == b.method_details
    for method in a.rotation_motion:
        np.testing.assert_array_equal(a.rotation_motion[method], b.rotation_motion[method])
    assert list(a.pose_errors) == list(b.pose_errors) and (a.medoid_errors is None) == (b.medoid_errors is None)
    for method, errors in a.pose_errors.items():  # the 3D measures, computed again on loading
        for measure in ("aligned", "plain"):
            ours, theirs = vars(getattr(errors, measure)), vars(getattr(b.pose_errors[method], measure))
            assert any(isinstance(v, np.ndarray) for v in ours.values())
            for name, value in ours.items():
                if isinstance(value, tuple):  # one array per recording (the alignment paths)
                    assert len(value) == len(theirs[name])
                    for mine, other in zip(value, theirs[name]):
                        np.testing.assert_array_equal(mine, other)
                else:
                    np.testing.assert_array_equal(value, theirs[name])


@pytest.mark.slow
def test_a_reopened_dataset_has_every_result_state_flag_and_edit_without_averaging(dataset, monkeypatch):
    first = _averaged(dataset)
    channel = first.result(GROUP).channels[3]
    first.apply_lcac(channel, group_path=GROUP)
    before_flag = first.flagged_channels(GROUP)
    first.set_manual_flag("Chest.Rx", True, GROUP)
    states = {g: first.group_state_label(g) for g in first.group_paths()}
    second = _reopened(dataset, monkeypatch, after=first)
    assert {g: second.group_state_label(g) for g in second.group_paths()} == states
    assert all(
        second.group_state(g) is not GroupState.NOT_AVERAGED
        for g in second.group_paths()
        if len(second.group(g).recordings) >= 2
    )
    for group in first.group_paths():
        if first.result(group) is not None:
            _assert_same(first.result(group), second.result(group))
    assert [e.describe() for e in second.edits(GROUP)] == [e.describe() for e in first.edits(GROUP)]
    assert second.can_undo(GROUP)
    assert "Chest.Rx" in second.flagged_channels(GROUP)
    second.undo_edit(group_path=GROUP)  # the edits work on a result read back from the disk
    assert second.flagged_channels(GROUP) == before_flag
    assert second.table1() == first.table1()


@pytest.mark.slow
def test_a_changed_recording_a_changed_parameter_or_a_damaged_file_is_averaged_again(dataset):
    first = _averaged(dataset)
    cache = first._cache.folder
    assert len(list(cache.glob("*.npz"))) == len([g for g in first.group_paths() if first.result(g) is not None])
    recording = first.group(GROUP).recordings[0].source
    stat = recording.stat()
    os.utime(recording, ns=(stat.st_atime_ns, stat.st_mtime_ns + 10**9))  # touched, same content: still valid
    reopened = _reopened(dataset, after=first)
    assert reopened.result(GROUP) is not None
    text = recording.read_text()
    recording.write_text(text.replace("\n0", "\n1", 1) if "\n0" in text else text + "\n")  # another content
    reopened = _reopened(dataset, after=reopened)
    assert reopened.result(GROUP) is None and reopened.group_state(GROUP) is GroupState.NOT_AVERAGED
    other = next(g for g in first.group_paths() if g != GROUP and first.result(g) is not None)
    assert reopened.result(other) is not None
    for entry in cache.glob("*.npz"):
        entry.write_bytes(entry.read_bytes()[: len(entry.read_bytes()) // 2])  # truncated by a crash
    damaged = _reopened(dataset, after=reopened)
    assert all(damaged.result(g) is None for g in damaged.group_paths())  # ignored, never fatal
    damaged.average_now(other)
    assert _reopened(dataset, after=damaged).result(other) is not None  # and replaced by the next averaging


def test_parameters_and_left_out_recordings_have_entries_of_their_own(dataset):
    from dataclasses import replace

    first = _averaged(dataset)
    names = first.result(GROUP).recording_names
    first.add_edits([ExcludeRecordingEdit(names[1], "duplicate")], GROUP)
    assert first.result(GROUP) is None  # what is averaged changed
    excluded = first.average_now(GROUP)
    assert names[1] not in excluded.recording_names
    reopened = _reopened(dataset, after=first)
    assert reopened.result(GROUP).recording_names == excluded.recording_names
    reopened.undo_edit(group_path=GROUP)  # the recording back in: its earlier result is on disk too
    assert reopened.result(GROUP) is not None and reopened.result(GROUP).recording_names == names
    reopened.set_parameters(replace(reopened.parameters, outlier_factor=4.0))
    assert reopened.result(GROUP) is None
    changed = []
    reopened.events.group_changed.connect(changed.append)
    reopened.set_parameters(replace(reopened.parameters, outlier_factor=3.0))
    assert reopened.result(GROUP) is not None and GROUP in changed


def test_a_changed_recording_with_the_same_size_and_time_is_averaged_again(dataset):
    """A copy tool that keeps modification times, a restored backup: the size and the time say
    nothing changed; the content does, and the content decides."""
    first = _averaged(dataset)
    recording = first.group(GROUP).recordings[0].source
    stat = recording.stat()
    text = recording.read_text()
    digit = next(i for i in range(len(text) - 1, 0, -1) if text[i] in "12345678")
    recording.write_text(text[:digit] + str(int(text[digit]) + 1) + text[digit + 1 :])  # one digit, same length
    os.utime(recording, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    assert (recording.stat().st_size, recording.stat().st_mtime_ns) == (stat.st_size, stat.st_mtime_ns)
    reopened = _reopened(dataset, after=first)
    assert reopened.result(GROUP) is None and reopened.group_state(GROUP) is GroupState.NOT_AVERAGED
    assert reopened.average_now(GROUP) is not None
    again = _reopened(dataset, after=reopened)
    assert again.result(GROUP) is not None  # the new content's result is kept in its turn
