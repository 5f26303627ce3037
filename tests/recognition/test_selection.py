"""Choosing settings on training data only: the candidates, leave-one-set-out with the settings
chosen fold by fold on the other sets, and distances shared by the runs that choose."""

from __future__ import annotations

import pytest

from mocap_studio.cli.main import main
from mocap_studio.recognition import evaluation as evaluation_module
from mocap_studio.recognition.classifier import cross_set, feature_set, leave_one_set_out, load_labelled_set
from mocap_studio.recognition.labelled import LabelledSet
from mocap_studio.recognition.selection import choose_options, default_candidates, nested_leave_one_set_out
from mocap_studio.recognition.templates import TemplateCache
from support.recognition_sets import body_set


@pytest.fixture(scope="module")
def three_sessions(tmp_path_factory):
    root = tmp_path_factory.mktemp("three")
    for i, scale in enumerate((1.0, 0.85, 1.1), 1):
        body_set(root, 10 + i, repetitions=3, scale=scale, set_name=f"session{i}")
    return root


def test_candidates_over_several_methods_name_each_and_the_nearest_recording_once():
    names = list(default_candidates(methods=("la", "na")))
    assert names[:3] == ["paper/la", "paper/na", "paper/knn"] and len(names) == 12
    one = default_candidates("na")
    assert list(one)[:2] == ["paper", "paper/knn"] and one["paper"].method == "na"
    assert default_candidates(methods=("la", "na"), modes=("class",))["body/class/na"].templates == "class"


@pytest.mark.slow
def test_each_held_out_set_is_classified_with_the_settings_chosen_on_the_others(three_sessions):
    data = load_labelled_set(three_sessions)
    candidates = {name: default_candidates()[name] for name in ("paper/knn", "legs/knn", "body/knn", "body")}
    nested = nested_leave_one_set_out(data, candidates)
    assert [f["set"] for f in nested.folds] == ["session1", "session2", "session3"]
    predicted = {}
    for held_out in data.sets:  # the definition, fold by fold, with nothing shared
        train = LabelledSet(data.root, data.classes, [i for i in data.items if i.set != held_out])
        test = LabelledSet(data.root, data.classes, [i for i in data.items if i.set == held_out])
        selection = choose_options(train, candidates, cache=TemplateCache())
        fold = next(f for f in nested.folds if f["set"] == held_out)
        assert fold["chosen"] == selection.chosen and fold["by"] == "loso"  # two sets left: a class spans both
        predicted.update({i.file: i.predicted for i in cross_set(train, test, selection.options).items})
    assert {i.file: i.predicted for i in nested.items} == predicted
    assert len(nested.items) == len(data.items)


def test_one_set_cannot_be_held_out(three_sessions):
    from mocap_studio.core.errors import MocapInputError

    with pytest.raises(MocapInputError, match="at least two sets"):
        nested_leave_one_set_out(load_labelled_set(three_sessions / "session1"))


def test_runs_sharing_a_cache_share_their_distances_and_get_the_same_figures(three_sessions, monkeypatch):
    calls = []
    original = evaluation_module.sequence_distance
    monkeypatch.setattr(evaluation_module, "sequence_distance", lambda *a: calls.append(1) or original(*a))
    data = load_labelled_set(three_sessions)
    options = feature_set("body", templates="knn")
    alone = leave_one_set_out(data, options)
    once = len(calls)
    shared = TemplateCache(share_distances=True)
    first = leave_one_set_out(data, options, cache=shared)
    assert len(calls) == 2 * once
    second = leave_one_set_out(data, options, cache=shared)
    assert len(calls) == 2 * once  # nothing compared again
    for run in (first, second):
        assert [i.distances for i in run.items] == [i.distances for i in alone.items]
    windowed = leave_one_set_out(data, feature_set("body", templates="knn", window=5), cache=shared)
    assert len(calls) > 2 * once and windowed.options.window == 5  # another band: other distances


@pytest.mark.slow
def test_classify_by_default_chooses_the_settings_on_the_training_data_per_held_out_set(three_sessions, capsys):
    args = ["classify", "--train", str(three_sessions), "--loso", "--templates", "knn"]  # --features auto
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "Leave-one-set-out" in out and "chosen by loso on the other sets" in out
    assert (
        main(
            [
                "classify",
                "--train",
                str(three_sessions / "session1"),
                "--loo",
                "--features",
                "auto",
                "--templates",
                "knn",
            ]
        )
        == 0
    )
    assert "optimistic" in capsys.readouterr().out
