"""``average_group(..., templates_only=True)``: the preprocess and average steps alone, for the
classifier's templates. What it leaves out (metrics, 3D measures, flags, the rotation-space twin
of the 3D flag) never changes a chosen method's template: they are the full engine's, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from mocap_studio.core.edits import FlagEdit
from mocap_studio.core.engine import average_group
from mocap_studio.core.methods import method_keys
from mocap_studio.core.parameters import AveragingParameters
from support.synthetic import synthetic_group


@pytest.mark.parametrize("method", method_keys())
def test_the_templates_are_the_full_engines_bit_for_bit(method):
    recordings = synthetic_group(k=5, seed=3, flip=(2,))  # a flipped branch: the full run flags it
    parameters = AveragingParameters(methods=(method,))
    full = average_group(recordings, parameters)
    lean = average_group(recordings, parameters, templates_only=True)
    assert np.array_equal(lean.template(method).motion, full.template(method).motion)
    assert lean.flags == [] and lean.metrics == {method: {}} and "metrics" not in lean.timings
    assert lean.methods == full.methods == (method,)
    assert (lean.poses is None) == (method in ("la", "na"))  # the rotations only where a method reads them


def test_real_templates_bit_for_bit(real_session1):
    from mocap_studio.core.dataset import load_group

    group = load_group(real_session1 / "yoko_geri_left")
    for method in method_keys():
        parameters = AveragingParameters(methods=(method,))
        full, lean = average_group(group, parameters), average_group(group, parameters, templates_only=True)
        assert np.array_equal(lean.template(method).motion, full.template(method).motion), method


def test_templates_only_takes_no_edits_nor_automatic_lcac():
    recordings = synthetic_group(k=4)
    with pytest.raises(ValueError, match="no edits"):
        average_group(recordings, AveragingParameters(lcac="flagged"), templates_only=True)
    with pytest.raises(ValueError, match="no edits"):
        average_group(recordings, edits=(FlagEdit("Arm.Rz", "flagged"),), templates_only=True)


def test_the_classifiers_templates_are_the_full_engines_on_another_producer(shared_data):
    """Bandai Namco's skeleton, each feature base's reduced (and heading-turned) recordings: the
    classifier's template of every method is what the full engine makes of the same recordings."""
    from mocap_studio.recognition.feature_sets import BASES
    from mocap_studio.recognition.labelled import load_labelled_set
    from mocap_studio.recognition.templates import averaged_template

    items = load_labelled_set(shared_data / "bandai_namco_1", "^bow$").items[:5]
    for base in BASES:
        reduced = [item.reduced(base) for item in items]
        for method in method_keys():
            full = average_group(reduced, AveragingParameters(methods=(method,)), group_path="bow")
            template = averaged_template("bow", None, items, method, base)
            assert np.array_equal(template.recording.motion, full.template(method).motion), (base, method)
