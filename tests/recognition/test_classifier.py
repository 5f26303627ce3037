"""DTW template classifier: protocols, template modes, margins, absent classes, single-recording
templates, mixed skeletons, the JSON shape, the Table 2 layout, and clear errors."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from mocap_studio.cli.main import main
from mocap_studio.core.bvh import read_bvh, write_bvh
from mocap_studio.core.errors import MocapInputError
from mocap_studio.recognition import templates as templates_module
from mocap_studio.recognition.classifier import (
    IMPROVED_OPTIONS,
    PAPER_OPTIONS,
    ClassificationCancelled,
    ClassifierOptions,
    Recogniser,
    TemplateCache,
    cross_set,
    feature_set,
    leave_one_out,
    leave_one_set_out,
    load_labelled_set,
    sequence_features,
)
from mocap_studio.recognition.report import confusion_table
from support.recognition_sets import BODY_MOVES, LEG_MOVES, body_set, synthetic_set, write_bandai_like

MOVES = LEG_MOVES


@pytest.fixture(scope="module")
def two_sets(tmp_path_factory):
    base = tmp_path_factory.mktemp("sets")
    return synthetic_set(base / "a", 1), synthetic_set(base / "b", 2, scale=0.9)


@pytest.fixture(scope="module")
def two_sessions(tmp_path_factory):
    """One root, two sets (session folders) of the whole-body techniques."""
    root = tmp_path_factory.mktemp("sessions")
    body_set(root, 3, set_name="session1")
    body_set(root, 4, scale=0.85, set_name="session2")
    return root


def naive_dtwn(x, y) -> float:
    from dtw import dtw

    return dtw(x, y, step_pattern="symmetric2", distance_only=True).normalizedDistance


@pytest.mark.slow
def test_leave_one_out_rebuilds_the_own_class_template_without_the_recording(two_sets, monkeypatch):
    built = []
    original = templates_module.averaged_template

    def spy(label, set_name, items, method, base):
        built.append((label, {item.file for item in items}))
        return original(label, set_name, items, method, base)

    monkeypatch.setattr(templates_module, "averaged_template", spy)
    data = load_labelled_set(two_sets[0])
    evaluation = leave_one_out(data, PAPER_OPTIONS)
    assert evaluation.accuracy == 1.0
    assert evaluation.classes == sorted(MOVES)
    assert len(built) == len(MOVES) + len(data.items)  # one full template per class, one per held-out recording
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


def test_margin_is_the_second_best_distance_over_the_best(two_sets):
    evaluation = cross_set(*(load_labelled_set(p) for p in two_sets), PAPER_OPTIONS)
    for item in evaluation.items:
        best, second = sorted(item.distances.values())[:2]
        assert item.margin == pytest.approx(second / best) and item.margin >= 1.0
    summary = evaluation.margin_summary()
    assert summary["median_correct"] == pytest.approx(float(np.median([i.margin for i in evaluation.items])))
    assert summary["wrong"] == []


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


def test_travel_columns_are_neither_centred_nor_differentiated():
    measured = np.column_stack([np.linspace(0, 9, 10), np.full(10, 3.0)])
    features = sequence_features(
        measured, ClassifierOptions(centred=True, velocity_weight=2.0, velocity_smoothing=0.0), motion_columns=1
    )
    np.testing.assert_allclose(
        features, np.column_stack([np.linspace(-4.5, 4.5, 10), np.full(10, 2.0), np.full(10, 3.0)])
    )


def test_a_common_frame_rate_resamples_by_linear_interpolation():
    measured = np.linspace(0, 1, 101)[:, None] ** 2  # 1 s at 100 Hz
    features = sequence_features(measured, ClassifierOptions(base="legs", rate=20.0), frame_time=0.01)
    t = np.linspace(0, 1, 21)
    np.testing.assert_allclose(features[:, 0], np.interp(t, np.linspace(0, 1, 101), measured[:, 0]), atol=1e-12)


@pytest.mark.slow
def test_set_mode_makes_one_template_per_class_and_set_and_class_mode_one_per_class(two_sessions):
    data = load_labelled_set(two_sessions)
    assert data.sets == ["session1", "session2"] and data.classes == sorted(BODY_MOVES)
    options = feature_set("body")
    per_set = leave_one_out(data, options)
    per_class = leave_one_out(data, feature_set("body", templates="class"))
    assert per_set.accuracy == per_class.accuracy == 1.0
    for item in per_set.items:
        for label, name in item.nearest.items():
            own_set_without_it = label == item.true and name.startswith(f"{label} in {item.set}:")
            assert name in (f"{label} in session1: LA of 4", f"{label} in session2: LA of 4") or (
                own_set_without_it and name.endswith("LA of 3")
            ), (item.file, name)
    for item in per_class.items:
        for label, name in item.nearest.items():
            assert name == f"{label}: LA of {7 if label == item.true else 8}"


@pytest.mark.slow
def test_the_arms_tell_a_punch_from_a_block_and_the_paper_features_barely_do(two_sessions):
    data = load_labelled_set(two_sessions)
    body = leave_one_set_out(data, feature_set("body"))
    paper = leave_one_set_out(data, PAPER_OPTIONS)
    assert body.accuracy == 1.0

    def punch_over_block(evaluation):  # how much nearer a punch is to punches than to blocks
        return [i.distances["block"] / i.distances["punch"] for i in evaluation.items if i.true == "punch"]

    # the twelve angles see only the legs, which stand still in both: only noise tells them apart
    assert max(punch_over_block(paper)) < min(punch_over_block(body))


def test_knn_mode_is_the_nearest_training_recording(two_sets):
    train, test = (load_labelled_set(p) for p in two_sets)
    options = feature_set("paper", templates="knn")
    evaluation = cross_set(train, test, options)
    for item, recording in zip(evaluation.items, test.items):
        distances = [(naive_dtwn(recording.features(options), t.features(options)), t.label) for t in train.items]
        nearest = min(distances)
        assert item.predicted == nearest[1]
        assert item.distances[item.predicted] == pytest.approx(nearest[0], rel=1e-9)
    assert evaluation.notes == []  # the nearest recordings are no templates made of one recording


def test_k_nearest_recordings_vote(two_sets):
    train, test = (load_labelled_set(p) for p in two_sets)
    options = feature_set("paper", templates="knn", k=3)
    evaluation = cross_set(train, test, options)
    for item, recording in zip(evaluation.items, test.items):
        ranked = sorted((naive_dtwn(recording.features(options), t.features(options)), t.label) for t in train.items)
        votes = {}
        for _, label in ranked[:3]:
            votes[label] = votes.get(label, 0) + 1
        assert item.predicted == max(votes, key=lambda c: (votes[c], -min(d for d, l in ranked if l == c)))


def test_a_class_absent_from_training_is_reported_apart_and_not_counted(two_sets, tmp_path):
    train = load_labelled_set(two_sets[0], "front_kick|side_kick")
    test = load_labelled_set(two_sets[1])
    evaluation = cross_set(train, test, PAPER_OPTIONS)
    assert evaluation.classes == ["front_kick", "side_kick"]
    assert len(evaluation.items) == 8 and evaluation.accuracy == 1.0
    assert [i.true for i in evaluation.absent] == ["knee_bend"] * 4
    assert all(i.predicted in evaluation.classes for i in evaluation.absent)
    assert evaluation.to_json()["absent"][0]["true"] == "knee_bend"


@pytest.mark.slow
def test_a_class_with_one_recording_is_its_own_template_and_said_so(two_sets, tmp_path):
    import shutil

    root = tmp_path / "train"
    shutil.copytree(two_sets[0], root)
    for extra in sorted((root / "knee_bend").glob("*.bvh"))[1:]:
        extra.unlink()
    train, test = load_labelled_set(root), load_labelled_set(two_sets[1])
    evaluation = cross_set(train, test, PAPER_OPTIONS)
    assert evaluation.notes == ["knee_bend: one recording (knee_bend/sample0.bvh), its own template"]
    only = train.of_class("knee_bend")[0]
    for item, recording in zip(evaluation.items, test.items):
        assert item.distances["knee_bend"] == pytest.approx(
            naive_dtwn(recording.features(PAPER_OPTIONS), only.features(PAPER_OPTIONS)), rel=1e-9
        )
    # leave-one-out: the lone recording has no class left to be right about
    loo = leave_one_out(train, PAPER_OPTIONS)
    assert [i.file for i in loo.absent] == ["knee_bend/sample0.bvh"] and len(loo.items) == 8


@pytest.mark.slow
def test_leave_one_set_out_is_cross_set_both_ways(two_sessions):
    options = feature_set("paper")
    data = load_labelled_set(two_sessions)
    loso = leave_one_set_out(data, options)
    one = load_labelled_set(two_sessions / "session1")
    two = load_labelled_set(two_sessions / "session2")
    expected = {
        (i.true, i.predicted, round(d, 9))
        for e in (cross_set(two, one, options), cross_set(one, two, options))
        for i in e.items
        for d in [i.distances[i.true]]
    }
    assert {(i.true, i.predicted, round(i.distances[i.true], 9)) for i in loso.items} == expected
    assert [(f["set"], f["recordings"]) for f in loso.folds] == [("session1", 12), ("session2", 12)]
    with pytest.raises(MocapInputError, match="at least two sets"):
        leave_one_set_out(one, options)


def test_sets_from_a_file_name_pattern(two_sessions):
    data = load_labelled_set(two_sessions, sets=r"sample(\d)\.bvh$")
    assert data.sets == ["0", "1", "2", "3"]
    with pytest.raises(MocapInputError, match="one group in parentheses"):
        load_labelled_set(two_sessions, sets=r"sample\d")
    with pytest.raises(MocapInputError, match="does not match this path"):
        load_labelled_set(two_sessions, sets=r"take(\d+)")


@pytest.mark.slow
@pytest.mark.parametrize("features", ["paper", "legs", "body"])
def test_mixed_skeletons_are_classified_through_roles(two_sessions, tmp_path, features):
    other = write_bandai_like(two_sessions / "session2", tmp_path / "bandai_like")
    train = load_labelled_set(two_sessions / "session1")
    same, renamed = load_labelled_set(two_sessions / "session2"), load_labelled_set(other)
    assert "'bandai-namco' naming" in renamed.items[0].roles.naming
    options = feature_set(features)
    a, b = cross_set(train, same, options), cross_set(train, renamed, options)
    for x, y in zip(a.items, b.items):
        assert x.predicted == y.predicted
        for label in x.distances:
            assert y.distances[label] == pytest.approx(x.distances[label], rel=1e-9, abs=1e-12)


def test_mixed_skeletons_without_the_roles_get_one_clear_error(two_sets, two_sessions):
    train = load_labelled_set(two_sessions / "session1")
    legs_only = load_labelled_set(two_sets[1])  # no arms, neck or head
    with pytest.raises(MocapInputError) as error:
        cross_set(train, legs_only, feature_set("body"))
    message = error.value.describe()
    assert "no usable recordings" in message and "lacks neck, head, left_elbow, left_wrist, right_shoulder" in message
    assert "its joints are Hips, LeftThigh" in message


def test_recogniser_ranks_the_classes_for_one_recording(two_sessions):
    data = load_labelled_set(two_sessions / "session1")
    recogniser = Recogniser(data, feature_set("body"))
    assert recogniser.classes == sorted(BODY_MOVES) and len(recogniser.templates) == 3
    recording = read_bvh(two_sessions / "session2" / "punch" / "sample2.bvh")
    decision = recogniser.classify(recording)
    ranking = decision.ranking
    assert ranking[0][0] == decision.predicted == "punch"
    assert [d for _, d in ranking] == sorted(d for _, d in ranking)
    assert decision.margin == pytest.approx(ranking[1][1] / ranking[0][1])
    assert decision.templates["punch"].members[0].label == "punch"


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
    args = ["classify", "--train", str(demo_dataset), "--loo", "--classes", "geri|dachi", "--features", "paper"]
    assert main([*args, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data) >= {
        "protocol",
        "method",
        "classes",
        "accuracy",
        "confusion",
        "items",
        "margins",
        "absent",
        "notes",
    }
    assert data["protocol"] == "loo" and data["method"] == "la" and data["features"] == "paper"
    assert {"kiba_dachi", "mae_geri_right", "yoko_geri_left"} <= set(data["classes"])
    assert data["classes"] == sorted(data["classes"])
    n = 10 * len(data["classes"])
    assert data["accuracy"] == 1.0
    assert np.array_equal(np.diag(data["confusion"]), [10] * len(data["classes"]))
    assert np.sum(data["confusion"]) == n and len(data["items"]) == n
    for item in data["items"]:
        assert set(item) == {"file", "set", "true", "predicted", "margin", "template", "distances"}
        assert item["true"] == item["predicted"] and set(item["distances"]) == set(data["classes"])
        assert item["file"].endswith(".bvh") and item["file"].split("/")[-2] == item["true"]


def test_demo_dataset_hand_techniques_are_told_apart_by_the_whole_body(demo_dataset, capsys):
    assert main(["classify", "--train", str(demo_dataset), "--loo", "--features", "body", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert {"gedan_barai_left", "tsuki_right"} <= set(data["classes"]) and len(data["classes"]) == 6
    assert data["accuracy"] == 1.0


def test_classify_command_text_and_errors(two_sets, capsys):
    a, b = two_sets
    assert main(["classify", "--train", str(a), "--test", str(b), "--features", "improved"]) == 0
    out = capsys.readouterr().out
    assert "accuracy 100.0%" in out and "front kick" in out and "Margins (second-best class distance" in out
    assert main(["classify", "--train", str(a), "--loo", "--classes", "punch"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("mocap-studio: error:") and "no readable recordings" in err and err.count("\n") == 1
    assert main(["classify", "--train", str(a), "--loo", "--classes", "("]) == 2
    assert "regular expression" in capsys.readouterr().err
    assert main(["classify", "--train", str(a / "missing"), "--loo"]) == 2
    assert "no such folder" in capsys.readouterr().err
    assert main(["classify", "--train", str(a), "--loso"]) == 2
    assert "at least two sets" in capsys.readouterr().err
    assert main(["classify", "--train", str(a), "--loo", "--roles", str(a / "none.json")]) == 2
    assert "cannot read the roles file" in capsys.readouterr().err
    assert main(["classify", "--train", str(a), "--loo", "--k", "0"]) == 2
    assert "--k must be ≥ 1" in capsys.readouterr().err


@pytest.mark.slow
def test_classify_command_leave_one_set_out_knn_and_absent_classes(two_sessions, capsys):
    args = ["classify", "--train", str(two_sessions), "--loso", "--features", "body", "--templates", "knn"]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "Leave-one-set-out" in out and "1 nearest recording," in out and "session1: 12/12" in out
    assert (
        main(
            [
                "classify",
                "--train",
                str(two_sessions / "session1"),
                "--test",
                str(two_sessions / "session2"),
                "--classes",
                "kick|punch",
                "--features",
                "body",
            ]
        )
        == 0
    )
    assert "accuracy 100.0%" in capsys.readouterr().out


@pytest.mark.slow
def test_classify_command_with_a_roles_file_and_auto_features(two_sessions, tmp_path, capsys):
    roles = tmp_path / "roles.json"
    roles.write_text(json.dumps({"roles": {"chest": "SpineMid"}}))
    assert (
        main(
            ["classify", "--train", str(two_sessions), "--loo", "--features", "paper", "--roles", str(roles), "--json"]
        )
        == 0
    )
    data = json.loads(capsys.readouterr().out)
    assert data["accuracy"] <= 1.0 and len(data["items"]) == 24
    assert (
        main(
            [
                "classify",
                "--train",
                str(two_sessions / "session1"),
                "--test",
                str(two_sessions / "session2"),
                "--features",
                "auto",
                "--json",
            ]
        )
        == 0
    )
    data = json.loads(capsys.readouterr().out)
    assert data["selection"]["protocol"] == "loo" and len(data["selection"]["candidates"]) == 8
    best = max(data["selection"]["candidates"], key=lambda r: (r["accuracy"], r["separation"]))
    assert data["selection"]["chosen"] == best["name"]
    assert data["features"] == best["name"].split("/")[0]
    assert not math.isnan(data["accuracy"])


def test_real_sessions_leave_one_out_is_perfect_with_the_paper_protocol(real_session1, real_session2):
    for session in (real_session1, real_session2):
        evaluation = leave_one_out(load_labelled_set(session, "geri"), PAPER_OPTIONS)
        assert len(evaluation.items) == 60 and evaluation.accuracy == 1.0


def test_real_sessions_across_improved_beats_the_paper_protocol(real_session1, real_session2):
    train, test = load_labelled_set(real_session1, "geri"), load_labelled_set(real_session2, "geri")
    cache = TemplateCache()
    paper = cross_set(train, test, PAPER_OPTIONS, cache=cache)
    improved = cross_set(train, test, IMPROVED_OPTIONS, cache=cache)
    assert improved.accuracy > paper.accuracy


def test_a_template_is_made_by_any_registered_averaging_method(toy_method):
    from mocap_studio.core.methods import method_keys

    assert [ClassifierOptions(method=m).method for m in method_keys()] == ["la", "na", "la-rot", "na-rot", "median"]
    with pytest.raises(ValueError, match="method must be one of la, na, la-rot, na-rot, median"):
        ClassifierOptions(method="mean")


def test_run_recognition_offers_every_protocol_roles_and_sets(two_sessions, tmp_path):
    from mocap_studio.recognition.classifier import run_recognition

    roles = tmp_path / "roles.json"
    roles.write_text(json.dumps({"roles": {"chest": "Chest"}}))
    run = run_recognition(two_sessions, protocol="loso", options=feature_set("body", templates="knn"), roles=roles)
    assert run.evaluation.protocol == "loso" and run.evaluation.accuracy == 1.0
    assert str(roles) in run.train.items[0].roles.naming
    item = run.evaluation.items[0]
    members = run.template_members(item.file, item.predicted)
    assert len(members) == 1 and members[0].set != item.set  # the nearest recording, from the other session
    with pytest.raises(MocapInputError, match="only it, needs a test folder"):
        run_recognition(two_sessions, protocol="cross-set")
    with pytest.raises(MocapInputError, match="unknown protocol"):
        run_recognition(two_sessions, protocol="leave-two-out")


def test_a_one_frame_recording_is_not_used_and_said_why(two_sets, tmp_path):
    import shutil

    root = tmp_path / "train"
    shutil.copytree(two_sets[0], root)
    still = read_bvh(root / "knee_bend" / "sample0.bvh")
    write_bvh(still.with_motion(still.motion[:1]), root / "knee_bend" / "sample0.bvh")
    evaluation = leave_one_out(load_labelled_set(root), PAPER_OPTIONS)
    assert len(evaluation.items) == 11
    assert evaluation.skipped == ["knee_bend/sample0.bvh: 1 frame(s); a movement needs at least 2"]
