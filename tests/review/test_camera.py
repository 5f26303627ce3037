"""Camera framing as model code: a preset sees the whole take from its side, and not from too far."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mocap_studio.review.camera import MARGIN, frame_scene, framing_points
from mocap_studio.review.scene import UP, ReviewScene
from support.review_synthetic import synthetic_result


def project(pose, points, view_angle, aspect):
    """Normalised screen coordinates (x, y in [-1, 1] inside the view) of a pinhole camera."""
    position, focal, up = (np.asarray(v) for v in (pose.position, pose.focal_point, pose.up))
    back = (position - focal) / np.linalg.norm(position - focal)
    right = np.cross(up, back)
    rel = points - position
    depth = -(rel @ back)
    tan_half = math.tan(math.radians(view_angle) / 2)
    return (rel @ right) / (depth * tan_half * aspect), (rel @ up) / (depth * tan_half), depth


@pytest.fixture(scope="module", params=["row", "arc"])
def scene(request):
    return ReviewScene.from_result(synthetic_result(count=6, frames=30), arrangement=request.param)


@pytest.mark.parametrize("preset", ["front", "side", "top"])
@pytest.mark.parametrize("aspect", [0.6, 1.0, 2.4])
def test_every_point_of_the_take_is_in_view_and_the_fit_is_tight(scene, preset, aspect):
    pose = frame_scene(scene, preset, view_angle=30.0, aspect=aspect)
    x, y, depth = project(pose, framing_points(scene), 30.0, aspect)
    assert (depth > 0).all()
    assert np.abs(x).max() <= 1.0 and np.abs(y).max() <= 1.0
    assert max(np.abs(x).max(), np.abs(y).max()) > 0.75 / MARGIN  # not from across the room


def test_the_presets_look_from_where_they_say(scene):
    views = {p: frame_scene(scene, p, view_angle=30.0, aspect=1.5) for p in ("front", "side", "top")}
    seen_from = {p: np.subtract(v.position, v.focal_point) for p, v in views.items()}
    assert seen_from["front"] @ scene.facing > 0 and seen_from["front"] @ UP > 0  # in front, a little above
    assert seen_from["side"] @ scene.across > 0  # from the performers' left
    assert seen_from["top"] / np.linalg.norm(seen_from["top"]) == pytest.approx(UP)
    assert np.asarray(views["top"].up) @ scene.facing == pytest.approx(-1.0)  # their front at the bottom
    for view in views.values():
        assert np.asarray(view.up) @ seen_from_unit(view) == pytest.approx(0.0, abs=1e-12)


def seen_from_unit(view):
    d = np.subtract(view.position, view.focal_point)
    return d / np.linalg.norm(d)


def test_free_is_not_a_framing(scene):
    with pytest.raises(ValueError):
        frame_scene(scene, "free", view_angle=30.0, aspect=1.0)
