"""docs/method.md §6 / the paper's Alg. 4 written out step by step on the naive pieces.

``variances`` chooses where LA's q and h come from: ``naive_la.fit`` (a general-purpose
optimiser on the dense-Gaussian likelihood) by default; a test that wants a comparison to
rounding passes the product's fitted variances instead, because the likelihood is flat near its
optimum and two optimisers agree on the state only to about 1e-5.
"""

from __future__ import annotations

import math

import numpy as np

from . import naive, naive_la


def warped_sines_and_cosines(channel, companion, reference=0):
    """Steps 1–3: (K, L) sin c and cos c, every recording but the reference warped onto the
    reference's time axis by the DTW path of (sin c, sin c2) to the reference's."""
    length = len(channel[0])
    # 1. S = sin c, C = cos c, S2 = sin c2
    sines = [[math.sin(math.radians(v)) for v in row] for row in channel]
    cosines = [[math.cos(math.radians(v)) for v in row] for row in channel]
    sines2 = [[math.sin(math.radians(v)) for v in row] for row in companion]
    # 2. R = [S_r, S2_r]
    reference_signal = list(zip(sines[reference], sines2[reference]))
    # 3. align every other recording to R, warp its S and C onto R's time axis
    warped_sin = [list(row) for row in sines]
    warped_cos = [list(row) for row in cosines]
    for k in range(len(channel)):
        if k == reference:
            continue
        _, path = naive.dtw(reference_signal, list(zip(sines[k], sines2[k])), naive.euclidean_cost)
        warped_sin[k] = naive.warp_onto_reference(path, sines[k], length)
        warped_cos[k] = naive.warp_onto_reference(path, cosines[k], length)
    return np.array(warped_sin), np.array(warped_cos)


def last_chance_correction(channel, companion, reference=0, median_window=5, shared=True, variances=None):
    """channel, companion: K rows of L resampled raw angles (degrees). Returns L angles in [−180, 180)."""
    fit = variances or (lambda z: naive_la.fit(z, shared)[:2])
    averaged = []
    for warped in warped_sines_and_cosines(channel, companion, reference):
        # 4. LA of each, then the median filter
        z = warped.T
        q, h = fit(z)
        mean, _ = naive_la.smooth(z, q, h)
        averaged.append(naive.median_filter(list(mean), median_window))
    # 5. back to an angle with atan2, in [−180, 180)
    return [naive.wrap(math.degrees(math.atan2(s, c))) for s, c in zip(*averaged)]
