"""The engine's warm-up: its steps cover the default averaging, and the progress it reports is the
steps really done, with the time left at the pace so far."""

from __future__ import annotations

from types import SimpleNamespace

from mocap_studio.core.parameters import AveragingParameters
from mocap_studio.review import warm_up


def test_the_steps_cover_every_method_and_end_with_the_defaults():
    methods = {m for step in warm_up.STEPS for m in step.parameters.methods}
    assert {"la", "na", "la-rot", "na-rot"} <= methods
    assert warm_up.STEPS[-1].parameters == AveragingParameters()
    assert abs(sum(step.share for step in warm_up.STEPS) - 1.0) < 1e-9


def test_progress_is_heard_before_each_step_and_at_the_end(monkeypatch):
    ran = []

    def average_group(recordings, parameters, **_):
        ran.append(parameters)
        return SimpleNamespace(channels=["Chest.Yrotation"])

    monkeypatch.setattr(warm_up, "average_group", average_group)
    monkeypatch.setattr(warm_up.LcacEdit, "on", lambda *_: type("Edit", (), {"apply": lambda self, r: None})())
    heard = []
    warm_up.warm_up_engine(progress=lambda share, step: heard.append((round(share, 6), step)))
    assert ran == [step.parameters for step in warm_up.STEPS]
    shares = [0.0]
    for step in warm_up.STEPS[:-1]:
        shares.append(round(shares[-1] + step.share, 6))
    assert heard == [*zip(shares, [s.label for s in warm_up.STEPS]), (1.0, "ready")]


def test_the_time_left_follows_the_pace_so_far():
    assert warm_up.seconds_left(0.0, 12.0) is None
    assert warm_up.seconds_left(0.25, 30.0) == 90.0 and warm_up.seconds_left(0.5, 30.0) == 30.0
    assert warm_up.seconds_left(1.0, 30.0) == 0.0
    first = warm_up.describe_progress(0.0, warm_up.STEPS[0].label, 3.0)
    assert first.startswith(f"step 1 of {len(warm_up.STEPS)}, compiling LA") and "on two idle cores" in first
    assert warm_up.describe_progress(0.5, warm_up.STEPS[2].label, 40.0).endswith("about 40 s left")
    assert warm_up.describe_progress(0.25, warm_up.STEPS[1].label, 60.0).endswith("about 3 min left")
