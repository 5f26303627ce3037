"""The engine against the demo dataset's ground truth (its manifest): accuracy, LCAC, flagging."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mocap_studio.core.angles import angular_difference
from mocap_studio.core.dataset import scan_dataset
from mocap_studio.core.edits import LcacEdit, apply_edit
from mocap_studio.core.engine import average_group


def rmsd(a, b) -> float:
    return float(np.sqrt(np.mean(angular_difference(a, b) ** 2)))


@pytest.fixture(scope="module")
def averaged(demo_dataset):
    manifest = json.loads((demo_dataset / "manifest.json").read_text())
    dataset = scan_dataset(demo_dataset)
    results = {g.path: average_group(g) for g in dataset.groups}
    truth = {g["path"]: {c: np.array(v) for c, v in g["truth"].items()} for g in manifest["groups"]}
    failures = {(f["group"], f["channel"]) for f in manifest["correction_failures"]}
    return results, truth, failures


def test_templates_match_the_truth_where_correction_works(averaged):
    results, truth, failures = averaged
    assert len(results) >= 5
    for path, result in results.items():
        for channel in result.channels:
            if (path, channel) in failures:
                continue
            t = truth[path][channel]
            assert rmsd(result.curves["la"][channel], t) < 3.0, (path, channel)
            # NA keeps the medoid's timing, so fast channels carry a time shift: allow 10% of the range
            assert rmsd(result.curves["na"][channel], t) < max(3.0, 0.1 * np.ptp(t)), (path, channel)


def test_injected_failures_defeat_plain_la_and_lcac_repairs_them(averaged):
    results, truth, failures = averaged
    assert len(failures) >= 2
    for path, channel in failures:
        result = results[path]
        t = truth[path][channel]
        assert rmsd(result.curves["la"][channel], t) > 15.0, (path, channel)
        apply_edit(result, LcacEdit.on(result, channel, targets=("la",)))
        assert rmsd(result.curves["la"][channel], t) < 5.0, (path, channel)


def test_flagging_recall_and_precision(averaged):
    results, _, failures = averaged
    flagged = {(path, c) for path, r in results.items() for c in r.flagged_channels()}
    found = flagged & failures
    assert found == failures, f"missed: {failures - flagged}"
    assert len(found) / len(flagged) >= 0.9, f"false flags: {flagged - failures}"
