"""core/metrics.py (docs/method.md §8, Table 1) against the naive eq. 6, RMSD, DTWn and statistics.

Grid angles (multiples of 1/8°) make every difference, square and DTW sum exact, so RMSD and
DTWn are compared exactly; Table 1's mean and SD of arbitrary floats to 1e-12 relative (the
product sums pairwise, the naive one left to right).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mocap_studio.core.metrics import (
    METRIC_KEYS,
    PAPER_TABLE1,
    STATISTICS,
    channel_metrics,
    channel_metrics_many,
    dtwn_per_recording,
    format_table1,
    rmsd_per_recording,
    summarize,
    table1,
)
from support import fixed_examples, naive
from support.real_data import BANDAI_CROSSING, SHORIN_CROSSING, group_channels
from support.strategies import grid_angle, grid_groups

# the paper's Table 1 as printed (Multimed Tools Appl 77:30353, p. 30370)
PAPER = {
    "rmsd_la": (61.76, 0.23, 4.04, 5.03, 2.60),
    "rmsd_na": (65.89, 0.26, 5.57, 6.27, 3.70),
    "dtwn_la": (26.49, 0.05, 0.90, 1.58, 0.59),
    "dtwn_na": (23.40, 0.04, 0.93, 1.23, 0.66),
}


@st.composite
def template_and_recordings(draw, same_length=False):
    recordings, _ = draw(grid_groups(min_k=1, max_k=5, max_length=15))
    length = recordings.shape[1] if same_length else draw(st.integers(1, 15))
    template = np.array(draw(st.lists(grid_angle, min_size=length, max_size=length)))
    return template, recordings


# ---- per recording ----------------------------------------------------------------------------


@pytest.mark.slow
@fixed_examples(120)
@given(template_and_recordings(same_length=True))
def test_rmsd_is_the_root_mean_square_of_eq6(pair):
    template, recordings = pair
    np.testing.assert_array_equal(
        rmsd_per_recording(template, recordings), [naive.rmsd(template, r) for r in recordings]
    )


def test_rmsd_by_hand():
    # differences 200 → 160 (folded), 90, 0 and 10 − (−350) = 360 → 0
    recordings = np.array([[200.0, 90.0, 0.0, 10.0], [0.0, 0.0, 0.0, 0.0]])
    template = np.array([0.0, 0.0, 0.0, -350.0])
    np.testing.assert_allclose(
        rmsd_per_recording(template, recordings), [math.sqrt((160**2 + 90**2) / 4), math.sqrt(10**2 / 4)], rtol=1e-15
    )


@pytest.mark.slow
@fixed_examples(120)
@given(template_and_recordings(), st.sampled_from([None, 0, 2, 6]))
def test_dtwn_is_symmetric2_dtw_over_n_plus_m(pair, window):
    template, recordings = pair
    if window is not None and abs(len(template) - recordings.shape[1]) > window:
        with pytest.raises(ValueError, match="window"):
            dtwn_per_recording(template, recordings, window=window)
        return
    ours = dtwn_per_recording(template, recordings, window=window)
    np.testing.assert_array_equal(ours, [naive.dtwn(template, r, window) for r in recordings])


def test_dtwn_by_hand_uses_the_angular_cost():
    # one sample each: the cost is eq. 6 of 170 and −170, 20°, and N + M = 2
    assert dtwn_per_recording(np.array([170.0]), np.array([[-170.0]])).tolist() == [10.0]
    # a template one sample longer: the cheapest path (0, 0) → (1, 0) → (2, 1) costs 180 + 180 + 2·90
    template = np.array([0.0, 0.0, 90.0])
    recordings = np.array([[0.0, 90.0], [180.0, -180.0]])
    expected = [naive.dtwn(template, r) for r in recordings]
    np.testing.assert_array_equal(dtwn_per_recording(template, recordings), expected)
    assert expected == [0.0, (180 + 180 + 2 * 90) / 5]


@pytest.mark.slow
@fixed_examples(60)
@given(template_and_recordings(same_length=True))
def test_channel_metrics_are_the_means_over_recordings(pair):
    template, recordings = pair
    m = channel_metrics(template, recordings)
    rmsd = [naive.rmsd(template, r) for r in recordings]
    dtwn = [naive.dtwn(template, r) for r in recordings]
    np.testing.assert_array_equal(m.rmsd_per_recording, rmsd)
    np.testing.assert_array_equal(m.dtwn_per_recording, dtwn)
    assert m.rmsd == pytest.approx(sum(rmsd) / len(rmsd), rel=1e-14)
    assert m.dtwn == pytest.approx(sum(dtwn) / len(dtwn), rel=1e-14)


def test_metrics_take_plain_lists():
    template, recordings = [0, 90, 180], [[10, 80, -170], [0, 0, 0, 0]][:1]
    m = channel_metrics(template, recordings)
    assert m.rmsd_per_recording.tolist() == [naive.rmsd(template, recordings[0])]
    assert m.dtwn_per_recording.tolist() == [naive.dtwn(template, recordings[0])]
    assert dtwn_per_recording([5, 6], [[5, 6, 7]]).tolist() == [naive.dtwn([5, 6], [5, 6, 7])]


def test_channel_metrics_many_keeps_the_order():
    rng = np.random.default_rng(4)
    pairs = [(rng.uniform(-180, 180, 12), rng.uniform(-180, 180, (k, 12))) for k in (2, 5, 3, 4, 2)]
    many = channel_metrics_many(pairs, n_jobs=2)
    assert len(many) == len(pairs)
    for m, (template, recordings) in zip(many, pairs):
        np.testing.assert_allclose(m.rmsd_per_recording, [naive.rmsd(template, r) for r in recordings], rtol=1e-13)
        np.testing.assert_allclose(m.dtwn_per_recording, [naive.dtwn(template, r) for r in recordings], rtol=1e-12)


@pytest.mark.parametrize("case", [SHORIN_CROSSING, BANDAI_CROSSING], ids=["shorin_ryu", "bandai_namco_1"])
def test_metrics_of_real_recordings(case):
    group, channel, _ = case
    (raw,) = group_channels(group, [channel], count=6, frames=40)
    corrected = np.array([naive.correct(row) for row in raw])
    template = corrected[0][::-1].copy()  # some template of the right length and range
    m = channel_metrics(template, corrected)
    np.testing.assert_allclose(m.rmsd_per_recording, [naive.rmsd(template, r) for r in corrected], rtol=1e-13)
    np.testing.assert_allclose(m.dtwn_per_recording, [naive.dtwn(template, r) for r in corrected], rtol=1e-12)


# ---- Table 1 ----------------------------------------------------------------------------------


def test_the_papers_table1_is_copied_right():
    assert list(PAPER_TABLE1) == list(METRIC_KEYS) == list(PAPER)
    assert STATISTICS == ("max", "min", "mean", "sd", "median")
    for key, row in PAPER.items():
        assert tuple(PAPER_TABLE1[key][s] for s in STATISTICS) == row


cells = st.lists(
    st.one_of(st.floats(0.0, 100.0), st.just(None), st.just(float("nan")), st.just(float("inf"))), max_size=30
)


@pytest.mark.slow
@fixed_examples(150)
@given(cells)
def test_summarize_equals_the_naive_statistics(values):
    ours = summarize(values)
    expected = naive.table1_statistics(values)
    if expected is None:
        assert ours is None
        return
    assert list(ours) == list(STATISTICS)
    for stat in ("max", "min", "median"):
        assert ours[stat] == expected[stat]
    assert ours["mean"] == pytest.approx(expected["mean"], rel=1e-12, abs=1e-300)
    assert ours["sd"] == pytest.approx(expected["sd"], rel=1e-12, abs=1e-12)


def test_summarize_by_hand_uses_n_minus_1():
    out = summarize([1.0, 2.0, 3.0, 4.0, None, float("nan")])
    assert out == {"max": 4.0, "min": 1.0, "mean": 2.5, "sd": pytest.approx(math.sqrt(5 / 3)), "median": 2.5}
    assert summarize([7.0]) == {"max": 7.0, "min": 7.0, "mean": 7.0, "sd": 0.0, "median": 7.0}
    assert summarize([]) is None and summarize([None, float("inf")]) is None


def test_table1_has_every_metric():
    cells = {"rmsd_la": [1.0, 3.0], "dtwn_na": [0.5, 0.25, 0.75]}
    out = table1(cells)
    assert list(out) == list(METRIC_KEYS)
    assert out["rmsd_la"] == naive.table1_statistics([1.0, 3.0])
    assert out["dtwn_na"]["median"] == 0.5 and out["rmsd_na"] is None and out["dtwn_la"] is None


def test_format_table1_lines_up_its_columns():
    ours = table1({"rmsd_la": [1.0, 2.0, 4.5], "dtwn_la": [10.25, 0.125]})
    la, dtwn = naive.table1_statistics([1.0, 2.0, 4.5]), naive.table1_statistics([10.25, 0.125])
    rows = [["", "RMSD LA", "RMSD NA", "DTWN LA", "DTWN NA"]]
    for stat, label in (("max", "max"), ("min", "min"), ("mean", "mean ± SD"), ("median", "median")):
        cell = (lambda s: f"{s['mean']:.2f} ± {s['sd']:.2f}") if stat == "mean" else (lambda s, k=stat: f"{s[k]:.2f}")
        rows.append([label, cell(la), "—", cell(dtwn), "—"])
    widths = [max(len(r[j]) for r in rows) for j in range(5)]
    lines = format_table1(ours, with_paper=False).splitlines()
    assert lines[1] == "  ".join("-" * w for w in widths)
    starts = [sum(widths[:j]) + 2 * j for j in range(5)]
    for line, row in zip([lines[0], *lines[2:]], rows):
        assert len(line) == len(lines[1])
        for start, width, text in zip(starts, widths, row):
            assert line[start : start + width] == text.ljust(width)


def test_format_table1_prints_ours_beside_the_papers():
    ours = table1({"rmsd_la": [1.0, 2.0, 4.5], "rmsd_na": [2.0, 2.0], "dtwn_la": [0.125]})
    text = format_table1(ours)
    lines = text.splitlines()
    assert lines[0].split() == ["RMSD", "LA", "RMSD", "NA", "DTWN", "LA", "DTWN", "NA"]
    assert set(lines[1]) <= {"-", " "}
    stats = naive.table1_statistics([1.0, 2.0, 4.5])
    assert lines[2].split()[:3] == ["max", f"{stats['max']:.2f}", "(61.76)"]
    assert lines[3].split()[:3] == ["min", f"{stats['min']:.2f}", "(0.23)"]
    assert f"{stats['mean']:.2f} ± {stats['sd']:.2f} (4.04 ± 5.03)" in lines[4]
    assert lines[5].split()[:3] == ["median", f"{stats['median']:.2f}", "(2.60)"]
    assert "— (23.40)" in lines[2] and "0.12 (0.05)" in lines[3] and "2.00 ± 0.00 (5.57 ± 6.27)" in lines[4]
    assert lines[-1].startswith("(in brackets: the paper's Table 1")
    plain = format_table1(ours, with_paper=False).splitlines()
    assert len(plain) == 6 and "(" not in "".join(plain)
    mean_sd = f"{stats['mean']:.2f} ± {stats['sd']:.2f}".split()
    assert plain[4].split() == ["mean", "±", "SD", *mean_sd, "2.00", "±", "0.00", "0.12", "±", "0.00", "—"]
