"""DTW template classifier: leave-one-out and cross-set on demo and real recordings, the JSON shape,
the Table 2 layout, and clear errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mocap_studio.cli.main import main
from mocap_studio.core.bvh import write_bvh
from mocap_studio.core.recording import Recording
from mocap_studio.recognition import classifier as clf
from mocap_studio.recognition.classifier import (
    IMPROVED_OPTIONS,
    PAPER_OPTIONS,
    ClassificationCancelled,
    ClassifierOptions,
    TemplateCache,
    cross_set,
    leave_one_out,
    load_labelled_set,
    sequence_features,
)
from mocap_studio.recognition.report import confusion_table
from test_features import legs_skeleton

# three leg techniques, each a different joint doing the work
MOVES = {
    "front_kick": ("LeftThigh.Rx", -80.0),
    "side_kick": ("LeftThigh.Ry", 70.0),
    "knee_bend": ("RightLeg.Rx", 90.0),
}


def synthetic_set(root, seed, repetitions=4, scale=1.0):
    rng = np.random.default_rng(seed)
    skeleton = legs_skeleton()
    for label, (channel, amplitude) in MOVES.items():
        for k in range(repetitions):
            frames = int(rng.integers(50, 70))
            u = np.linspace(0, 1, frames)
            motion = rng.normal(0, 0.5, size=(frames, skeleton.channel_count))
            motion[:, skeleton.channel_index("Hips.Rx")] = -90.0
            motion[:, skeleton.channel_index(channel)] += scale * amplitude * np.sin(np.pi * u**rng.uniform(0.8, 1.25)) ** 2
            write_bvh(Recording(skeleton, 0.01, motion), root / label / f"sample{k}.bvh")
    return root


@pytest.fixture(scope="module")
def two_sets(tmp_path_factory):
    base = tmp_path_factory.mktemp("sets")
    return synthetic_set(base / "a", 1), synthetic_set(base / "b", 2, scale=0.9)


def test_leave_one_out_rebuilds_the_own_class_template_without_the_recording(two_sets, monkeypatch):
    built = []
    original = clf.build_template

    def spy(label, items, method):
        built.append((label, {item.file for item in items}))
        return original(label, items, method)

    monkeypatch.setattr(clf, "build_template", spy)
    data = load_labelled_set(two_sets[0])
    evaluation = leave_one_out(data, PAPER_OPTIONS)
    assert evaluation.accuracy == 1.0
    assert evaluation.classes == sorted(MOVES)
    # one full template per class, one per held-out recording
    assert len(built) == len(MOVES) + len(data.items)
    for item in evaluation.items:
        assert set(item.distances) == set(MOVES)
        own = [members for label, members in built if label == item.true and item.file not in members]
        assert own and all(len(m) == 3 for m in own)
    np.testing.assert_array_equal(evaluation.confusion, np.diag([4, 4, 4]))


def test_cross_set_and_the_nearest_template_wins(two_sets):
    train, test = (load_labelled_set(p) for p in two_sets)
    cache = TemplateCache()
    for options in (PAPER_OPTIONS, IMPROVED_OPTIONS, ClassifierOptions(method="na")):
        evaluation = cross_set(train, test, options, cache=cache)
        assert evaluation.accuracy == 1.0, options
        for item in evaluation.items:
            assert item.predicted == min(item.distances, key=item.distances.get)
    assert len(cache) == 2 * len(MOVES)  # LA templates shared by the paper and improved runs


def test_classes_regex_and_cancel(two_sets):
    data = load_labelled_set(two_sets[0], "kick")
    assert data.classes == ["front_kick", "side_kick"]
    with pytest.raises(ClassificationCancelled):
        leave_one_out(data, PAPER_OPTIONS, cancel=lambda: True)
    seen = []
    leave_one_out(data, PAPER_OPTIONS, progress=lambda d, t, m: seen.append((d, t)))
    assert seen[-1] == (len(data.classes) + len(data.items),) * 2


def test_improved_features_are_centred_angles_and_their_rates():
    angles = np.column_stack([np.linspace(0, 99, 100)] * 12)
    features = sequence_features(angles, ClassifierOptions(centred=True, velocity_weight=10.0, velocity_smoothing=0.0))
    assert features.shape == (100, 24)
    np.testing.assert_allclose(features[:, :12].mean(axis=0), 0.0, atol=1e-9)
    np.testing.assert_allclose(features[:, 12:], 10.0)  # one degree per frame × 10
    np.testing.assert_array_equal(sequence_features(angles, PAPER_OPTIONS), angles)


def test_confusion_table_layout_as_table_2():
    text = confusion_table(["mae_geri_left", "mae_geri_right"], np.array([[19, 1], [0, 20]]))
    lines = text.splitlines()
    assert lines[0].split() == ["mae", "geri", "mae", "geri"]
    assert lines[1].split() == ["left", "right"]
    assert lines[2].split() == ["mae", "geri", "left", "19", "1"]
    assert lines[3].split() == ["mae", "geri", "right", "20"]  # zero cells blank
    assert lines[3].rstrip().endswith("20") and len(lines[3]) == len(lines[2])


def test_demo_dataset_leave_one_out_gets_every_leg_technique_right(demo_dataset, capsys):
    # kicks and the stance are told apart by the leg features; arm techniques are not (the
    # twelve angles see only the legs), so they are left out with --classes
    assert main(["classify", "--train", str(demo_dataset), "--loo", "--classes", "geri|dachi", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data) >= {"protocol", "method", "classes", "accuracy", "confusion", "items"}
    assert data["protocol"] == "loo" and data["method"] == "la"
    assert {"kiba_dachi", "mae_geri_right", "yoko_geri_left"} <= set(data["classes"])
    assert data["classes"] == sorted(data["classes"])
    assert all("geri" in c or "dachi" in c for c in data["classes"])
    n = 10 * len(data["classes"])
    assert data["accuracy"] == 1.0
    assert np.array_equal(np.diag(data["confusion"]), [10] * len(data["classes"]))
    assert np.sum(data["confusion"]) == n and len(data["items"]) == n
    for item in data["items"]:
        assert set(item) == {"file", "true", "predicted", "distances"}
        assert item["true"] == item["predicted"] and set(item["distances"]) == set(data["classes"])
        assert item["file"].endswith(".bvh") and item["file"].split("/")[-2] == item["true"]


def test_classify_command_text_and_errors(two_sets, capsys):
    a, b = two_sets
    assert main(["classify", "--train", str(a), "--test", str(b), "--features", "improved"]) == 0
    out = capsys.readouterr().out
    assert "accuracy 100.0%" in out and "front kick" in out
    assert main(["classify", "--train", str(a), "--loo", "--classes", "punch"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("mocap-studio: error:") and "no usable recordings" in err and err.count("\n") == 1
    assert main(["classify", "--train", str(a), "--loo", "--classes", "("]) == 2
    assert "regular expression" in capsys.readouterr().err
    assert main(["classify", "--train", str(a / "missing"), "--loo"]) == 2
    assert "no such folder" in capsys.readouterr().err


def test_real_session_leave_one_out_is_perfect(real_session1):
    data = load_labelled_set(real_session1, "geri")
    evaluation = leave_one_out(data, PAPER_OPTIONS)
    assert len(evaluation.items) == 60 and evaluation.accuracy == 1.0


def test_real_sessions_across_improved_beats_the_paper_protocol(real_session1, real_session2):
    train, test = load_labelled_set(real_session1, "geri"), load_labelled_set(real_session2, "geri")
    cache = TemplateCache()
    paper = cross_set(train, test, PAPER_OPTIONS, cache=cache)
    improved = cross_set(train, test, IMPROVED_OPTIONS, cache=cache)
    assert improved.accuracy > paper.accuracy
