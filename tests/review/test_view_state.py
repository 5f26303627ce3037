"""The Qt-free view model of the review window: one event per field, commands that validate,
playback on the model's own clock, and what comes back when a dataset is opened again."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from mocap_studio.core.methods import method_keys
from mocap_studio.review.camera import CameraPreset
from mocap_studio.review.playback import DEFAULT_SPEED, MAX_SPEED, Playback
from mocap_studio.review.session import SESSION_FILENAME
from mocap_studio.review.view_state import ReviewView
from mocap_studio.review.workspace import Workspace
from support.review_datasets import write_small_dataset

GROUPS = ("s1/kick", "s1/punch", "s2/kick")


@pytest.fixture(autouse=True)
def private_config(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))


def opened(ui=None, saves=None):
    view = ReviewView()
    view.open(GROUPS, {} if ui is None else ui, (lambda: saves.append(1)) if saves is not None else None)
    return view


def test_every_field_has_an_event_and_cannot_be_assigned():
    view = opened()
    seen = []
    view.events.group.connect(lambda g: seen.append(("group", g)))
    view.events.camera.connect(lambda c: seen.append(("camera", c)))
    any_field = []
    view.events.all.connect(lambda change: any_field.append((change.signal.name, change.args)))
    view.select_group("s2/kick")
    view.set_camera("top")
    view.set_camera("top")  # no change, no event
    assert seen == [("group", "s2/kick"), ("camera", CameraPreset.TOP)]
    assert any_field == [("group", ("s2/kick", "s1/kick")), ("camera", (CameraPreset.TOP, CameraPreset.FRONT))]
    with pytest.raises(AttributeError, match="commands"):
        view.group = "s1/punch"
    with pytest.raises(AttributeError, match="commands"):
        view.playback.frame = 3
    assert view.group == "s2/kick"


def test_commands_refuse_what_the_views_cannot_show():
    view = opened()
    with pytest.raises(KeyError):
        view.select_group("nowhere")
    for bad in ((), ("la", "la"), ("la", "na", "la-rot"), ("xx",)):
        with pytest.raises(ValueError):
            view.show_templates(bad)
    with pytest.raises(ValueError):
        view.show_templates(("la", "na"), "stacked")
    for command, value in (
        (view.set_camera, "below"),
        (view.set_arrangement, "circle"),
        (view.set_colour_mode, "hue"),
        (view.set_page, "help"),
        (view.focus_recording, -1),
    ):
        with pytest.raises(ValueError):
            command(value)
    view.show_templates(("la-rot", "na-rot"), "split")
    assert view.templates == ("la-rot", "na-rot") and view.split and view.overlaid
    view.show_templates(("na",), "overlaid")  # one template stands alone: nothing to overlay
    assert view.template_layout == "side" and not view.overlaid


def test_any_two_of_the_four_templates_and_what_a_result_has():
    view = opened()
    pairs = [(a, b) for a in method_keys() for b in method_keys() if a != b]
    assert len(pairs) == 12
    for pair in pairs:
        view.show_templates(pair)
        assert view.templates == pair
    view.show_templates(("na-rot", "la"))
    assert view.templates_to_show(("la", "na")) == ("la",)
    assert view.templates_to_show(("la", "na", "la-rot", "na-rot")) == ("na-rot", "la")
    view.show_templates(("la-rot",))
    assert view.templates_to_show(("la", "na")) == ("la", "na")  # none of the chosen: all there are


def test_focus_and_solo_belong_to_the_group():
    view = opened()
    view.set_solo(True)
    assert not view.solo  # nothing in focus to play solo
    view.focus_recording(3)
    view.set_solo(True)
    assert view.focus == 3 and view.solo
    view.focus_recording(None)
    assert not view.solo
    view.focus_recording(2)
    view.set_solo(True)
    view.select_group("s1/punch")  # X3 of another group is another recording
    assert view.focus is None and not view.solo


def test_playback_clock_drives_frame_and_position_events():
    playback = Playback()
    frames, positions, playing = [], [], []
    playback.events.frame.connect(frames.append)
    playback.events.position.connect(positions.append)
    playback.events.playing.connect(playing.append)
    playback.set_time_axis(100, 0.01)
    playback.set_speed(0.25)
    playback.play()
    for _ in range(10):
        playback.advance(0.01)  # a quarter of a frame per tick
    assert playback.frame == 2 and frames == [1, 2]
    assert positions == pytest.approx([0.25 * k for k in range(1, 11)])  # every tick, between the frames too
    playback.step(5)
    assert playback.frame == 7 and not playback.playing and playing == [True, False]
    playback.set_speed(10.0)
    assert playback.speed == MAX_SPEED


def test_a_frame_set_before_the_time_axis_waits_for_it():
    playback = Playback()
    playback.set_frame(80)
    playback.play()  # nothing to play yet
    assert playback.frame == 80 and not playback.playing
    playback.set_time_axis(50, 0.01)
    assert playback.frame == 49
    playback.set_frame(12)
    playback.set_loop(False)
    playback.play()
    playback.set_time_axis(0, 0.01)  # the pane is empty for a moment
    assert not playback.playing and playback.frame == 12
    playback.set_time_axis(30, 0.02)
    assert playback.frame == 12 and playback.frame_time == 0.02 and not playback.loop
    playback.play()
    playback.advance(10.0)
    assert playback.frame == 29 and not playback.playing


def test_changes_are_written_to_the_ui_dict_and_saved_except_the_frame():
    ui, saves = {}, []
    view = opened(ui, saves)
    assert ui == {"group": "s1/kick"} and saves == []  # opening writes nothing to disk
    view.select_group("s1/punch")
    view.select_channel("Chest.Rz")
    view.set_camera("side")
    view.show_templates(("la-rot", "na"), "overlaid")
    view.set_arrangement("arc")
    view.set_colour_mode("overall")
    view.playback.set_speed(0.5)
    assert len(saves) == 8  # group, channel, camera, templates, layout, arrangement, colour, speed
    view.playback.set_time_axis(60, 0.01)
    view.playback.set_frame(33)
    view.focus_recording(1)
    view.set_page("metrics")
    assert len(saves) == 8  # frame, focus and page are not worth a write of their own
    assert json.loads(json.dumps(ui)) == {
        "group": "s1/punch",
        "channel": "Chest.Rz",
        "camera": "side",
        "templates": ["la-rot", "na"],
        "template_layout": "overlaid",
        "arrangement": "arc",
        "colour_mode": "overall",
        "speed": 0.5,
        "frame": 33,
    }

    again = opened(json.loads(json.dumps(ui)))
    assert (again.group, again.channel, again.camera, again.templates, again.template_layout) == (
        "s1/punch",
        "Chest.Rz",
        "side",
        ("la-rot", "na"),
        "overlaid",
    )
    assert (again.arrangement, again.colour_mode, again.playback.speed, again.playback.frame) == (
        "arc",
        "overall",
        0.5,
        33,
    )


def test_values_that_are_no_longer_valid_fall_back_to_the_defaults():
    ui = {
        "group": "gone",
        "channel": 7,
        "camera": "below",
        "templates": ["la", "zz"],
        "template_layout": "stacked",
        "arrangement": "circle",
        "colour_mode": None,
        "speed": "fast",
        "frame": -4.5,
    }
    view = opened(ui)
    assert view.group == GROUPS[0] and view.channel is None and view.camera == "front"
    assert view.templates == ("la", "na") and view.template_layout == "side"
    assert (view.arrangement, view.colour_mode, view.playback.speed, view.playback.frame) == (
        "auto",
        "off",
        DEFAULT_SPEED,
        0,
    )


def test_close_forgets_the_dataset_and_writes_nothing_more():
    ui, saves = {}, []
    view = opened(ui, saves)
    view.close()
    assert view.group is None and view.groups == ()
    with pytest.raises(KeyError):
        view.select_group("s1/kick")
    view.set_camera("top")
    assert saves == [] and "camera" not in ui


def test_reopening_a_dataset_brings_back_group_channel_frame_camera_and_templates(tmp_path):
    dataset = write_small_dataset(tmp_path / "ds")
    first = Workspace()
    first.open_dataset(dataset)
    groups = first.group_paths()
    first.view.select_group(groups[-1])  # not the first: the default would hide a lost selection
    first.view.select_channel("Head.Ry")
    first.view.set_camera("top")
    first.view.show_templates(("na",))
    result = first.average_now()
    first.view.playback.set_time_axis(result.frames, result.frame_time)
    session = dataset / SESSION_FILENAME
    before = session.read_bytes()
    first.view.playback.set_frame(17)
    assert session.read_bytes() == before  # stepping through frames does not write the session file
    first.save_session()

    second = Workspace()
    second.open_dataset(dataset)
    view = second.view
    assert (second.current_group, second.current_channel) == (groups[-1], "Head.Ry")
    assert (view.camera, view.templates, view.playback.frame) == ("top", ("na",), 17)


@pytest.mark.slow
def test_the_view_models_load_no_qt():
    code = "import sys, mocap_studio.review.view_state; print(any(m.startswith(('PySide6', 'vtk', 'pyvista')) for m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
