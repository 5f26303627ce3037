"""Hypothesis strategies for angle data.

Angles are multiples of 1/8 degree: exact in binary floating point, so sums and differences are
exact and a test can compare the product with the naive reference exactly. The edges are put in
on purpose: ±180, ±τc = ±120, gaps of exactly τr = 300, and each one grid step either side.
"""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

EDGES = [
    e + s
    for e in (-540.0, -360.0, -300.0, -180.0, -120.0, 0.0, 120.0, 180.0, 300.0, 360.0)
    for s in (-0.125, 0.0, 0.125)
]
grid_angle = st.one_of(st.sampled_from(EDGES), st.integers(-8 * 720, 8 * 720).map(lambda i: i / 8.0))
grid_series = st.lists(grid_angle, min_size=2, max_size=40)


@st.composite
def grid_groups(draw, min_k=2, max_k=6, min_length=1, max_length=30):
    """((K, L) grid angles, a reference index); K and L drawn independently, so K ≠ L mostly."""
    k = draw(st.integers(min_k, max_k))
    length = draw(st.integers(min_length, max_length))
    rows = [draw(st.lists(grid_angle, min_size=length, max_size=length)) for _ in range(k)]
    return np.array(rows), draw(st.integers(0, k - 1))
