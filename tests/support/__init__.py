"""Helpers shared by the tests: naive reference implementations and real-data loaders.

``naive`` (docs/method.md §3, DTW, §6's warping and median filter, §7, §8), ``naive_la`` (docs/method.md §4 as one
dense Gaussian) and ``naive_dba`` (docs/method.md §5) are written from docs/method.md and the paper's pseudo-code,
slow and plain on purpose, as stumpy's ``tests/naive.py``: the product is compared with them and
never with itself. ``real_data`` reads channels of the recordings in ``../shared/data``.
"""

from hypothesis import settings


def fixed_examples(count: int) -> settings:
    """Hypothesis settings for CI: a modest, reproducible number of examples, nothing saved."""
    return settings(max_examples=count, derandomize=True, deadline=None, database=None)
