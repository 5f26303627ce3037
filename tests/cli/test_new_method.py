"""A new averaging method is one object: registered, it is a choice of ``average --methods``, a
template file, a column of the JSON report and a template of the review report, with no other
change (the GUI's part: ``tests/gui/test_new_method_gui.py``)."""

from __future__ import annotations

import json

import numpy as np

from mocap_studio.cli.main import main
from mocap_studio.core.bvh import read_bvh
from mocap_studio.core.dataset import load_group
from mocap_studio.core.engine import average_group
from mocap_studio.core.parameters import AveragingParameters

GROUP = "kicks/clean"


def test_an_unregistered_method_is_refused_by_the_cli(dataset, tmp_path, capsys):
    assert main(["average", str(dataset / GROUP), "--methods", "la,median", "--out", str(tmp_path), "--quiet"]) == 2
    assert "--methods: unknown averaging method 'median'; choose from la, na, la-rot, na-rot" in capsys.readouterr().err


def test_a_registered_method_is_averaged_written_and_reported(toy_method, dataset, tmp_path):
    out, report_path = tmp_path / "templates", tmp_path / "r.json"
    argv = ["average", str(dataset / GROUP), "--methods", "la,median", "--jobs", "1", "--out", str(out)]
    assert main([*argv, "--report", str(report_path), "--quiet"]) == 0
    [group] = json.loads(report_path.read_text())["groups"]
    assert group["templates"] == ["la", "median"]
    expected = average_group(load_group(dataset / GROUP, root=dataset), AveragingParameters(methods=("la", "median")))
    for entry in group["channels"]:
        channel = entry["name"]
        np.testing.assert_allclose(expected.curves["median"][channel], np.median(expected.stages[channel].rescaled, 0))
        assert entry["rmsd_median"] == expected.metrics["median"][channel].rmsd
    assert group["errors_3d"]["median"] == expected.pose_errors["median"].group_json()
    written = read_bvh(out / "template_median.bvh")  # the group is the folder named
    np.testing.assert_allclose(written.motion, expected.template("median").motion, atol=1e-6)


def test_a_registered_method_is_a_template_of_the_review_report(toy_method, dataset, tmp_path):
    from mocap_studio.render.report_still import review_report_text
    from mocap_studio.review.workspace import Workspace

    workspace = Workspace()
    workspace.autosave = False
    workspace.open_dataset(dataset)
    workspace.set_parameters(AveragingParameters(methods=("la", "median")))
    workspace.average_now(GROUP)
    text = review_report_text(workspace, stills=False)
    assert "templates LA (Kalman), Median (per frame)." in text
