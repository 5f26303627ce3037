"""Template quality (docs/method.md §8): RMSD and DTWn against the preprocessed recordings; Table 1."""

from __future__ import annotations

import numpy as np

from ..kernels.dtw import dtw_distances_to
from ..kernels.parallel import parallel_map
from .angles import angular_difference
from .results import ChannelMetrics

PAPER_TABLE1 = {
    "rmsd_la": {"max": 61.76, "min": 0.23, "mean": 4.04, "sd": 5.03, "median": 2.60},
    "rmsd_na": {"max": 65.89, "min": 0.26, "mean": 5.57, "sd": 6.27, "median": 3.70},
    "dtwn_la": {"max": 26.49, "min": 0.05, "mean": 0.90, "sd": 1.58, "median": 0.59},
    "dtwn_na": {"max": 23.40, "min": 0.04, "mean": 0.93, "sd": 1.23, "median": 0.66},
}
METRIC_KEYS = ("rmsd_la", "rmsd_na", "dtwn_la", "dtwn_na")
STATISTICS = ("max", "min", "mean", "sd", "median")


def rmsd_per_recording(template: np.ndarray, recordings: np.ndarray) -> np.ndarray:
    """sqrt(mean_t diff²) of the template against each recording (K, L), diff = eq. 6."""
    d = angular_difference(np.asarray(recordings), np.asarray(template)[None, :])
    return np.sqrt(np.mean(d * d, axis=1))


def dtwn_per_recording(template: np.ndarray, recordings: np.ndarray, window: int | None = None) -> np.ndarray:
    """symmetric2 DTW with the angular local cost, divided by N + M, against each recording
    (K, M); the K distances come from one batched pass (equal to K single-pair calls)."""
    template = np.asarray(template, dtype=np.float64)
    recordings = np.asarray(recordings, dtype=np.float64)
    n = template.shape[0]
    return dtw_distances_to(template, recordings, metric="angle", window=window) / (n + recordings.shape[1])


def channel_metrics(template: np.ndarray, recordings: np.ndarray) -> ChannelMetrics:
    rmsd = rmsd_per_recording(template, recordings)
    dtwn = dtwn_per_recording(template, recordings)
    return ChannelMetrics(
        rmsd=float(rmsd.mean()), dtwn=float(dtwn.mean()), rmsd_per_recording=rmsd, dtwn_per_recording=dtwn
    )


def channel_metrics_many(pairs, n_jobs: int | None = None) -> list[ChannelMetrics]:
    """channel_metrics(template, recordings) for every (template, recordings) pair, spread
    over all cores (the DTW kernels release the GIL); same results, in the same order."""
    return parallel_map(lambda pair: channel_metrics(*pair), pairs, n_jobs)


def summarize(values) -> dict | None:
    """Table 1's statistics over all cells: max, min, mean, SD (n − 1, as R's sd), median."""
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], dtype=np.float64)
    if v.size == 0:
        return None
    return {
        "max": float(v.max()),
        "min": float(v.min()),
        "mean": float(v.mean()),
        "sd": float(v.std(ddof=1)) if v.size > 1 else 0.0,
        "median": float(np.median(v)),
    }


def table1(cells: dict[str, list[float]]) -> dict[str, dict | None]:
    """cells: metric key ("rmsd_la", ...) -> values of every technique × channel cell."""
    return {key: summarize(cells.get(key, [])) for key in METRIC_KEYS}


def format_table1(ours: dict[str, dict | None], with_paper: bool = True) -> str:
    """Table 1 as text, ours beside the paper's."""
    head = ["", *(f"{k.split('_')[0].upper()} {k.split('_')[1].upper()}" for k in METRIC_KEYS)]
    rows = []
    labels = {"max": "max", "min": "min", "mean": "mean ± SD", "median": "median"}
    for stat in ("max", "min", "mean", "median"):
        row = [labels[stat]]
        for key in METRIC_KEYS:
            cell = ours.get(key)
            if cell is None:
                row.append("—")
            elif stat == "mean":
                row.append(f"{cell['mean']:.2f} ± {cell['sd']:.2f}")
            else:
                row.append(f"{cell[stat]:.2f}")
            if with_paper:
                paper = PAPER_TABLE1[key]
                p = f"{paper['mean']:.2f} ± {paper['sd']:.2f}" if stat == "mean" else f"{paper[stat]:.2f}"
                row[-1] = f"{row[-1]} ({p})"
        rows.append(row)
    widths = [max(len(str(r[i])) for r in [head, *rows]) for i in range(len(head))]
    lines = ["  ".join(str(c).ljust(w) for c, w in zip(r, widths)) for r in [head, *rows]]
    lines.insert(1, "  ".join("-" * w for w in widths))
    if with_paper:
        lines.append("(in brackets: the paper's Table 1, 28 techniques × 48 channels, another athlete)")
    return "\n".join(lines)
