"""Quaternion algebra against scipy's Rotation (the yardstick; the product does not import it)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from mocap_studio.core.quaternions import (
    IDENTITY,
    align_to_hemisphere,
    geodesic_angle,
    make_continuous,
    normalise,
    quaternion_conjugate,
    quaternion_inner,
    quaternion_multiply,
    quaternion_to_matrix,
)


def random_unit(rng, *shape):
    return normalise(rng.normal(size=shape + (4,)))


def to_scipy(q):
    """scipy keeps the scalar last."""
    return Rotation.from_quat(np.asarray(q)[..., [1, 2, 3, 0]].reshape(-1, 4))


def from_scipy(rotation):
    return rotation.as_quat()[..., [3, 0, 1, 2]]


def test_product_is_composition_in_the_written_order():
    rng = np.random.default_rng(1)
    p, q = random_unit(rng, 50), random_unit(rng, 50)
    expected = (to_scipy(p) * to_scipy(q)).as_matrix()
    assert np.allclose(quaternion_to_matrix(quaternion_multiply(p, q)), expected, atol=1e-14)
    assert np.allclose(quaternion_to_matrix(p) @ quaternion_to_matrix(q), expected, atol=1e-14)


def test_product_broadcasts_over_leading_axes():
    rng = np.random.default_rng(2)
    p, q = random_unit(rng, 3, 1), random_unit(rng, 1, 5)
    out = quaternion_multiply(p, q)
    assert out.shape == (3, 5, 4)
    assert np.allclose(out[2, 4], quaternion_multiply(p[2, 0], q[0, 4]))


def test_matrix_equals_scipy():
    rng = np.random.default_rng(3)
    q = random_unit(rng, 200)
    assert np.allclose(quaternion_to_matrix(q), to_scipy(q).as_matrix(), atol=1e-14)
    assert np.allclose(quaternion_to_matrix(-q), quaternion_to_matrix(q), atol=1e-15)
    assert np.array_equal(quaternion_to_matrix(IDENTITY), np.eye(3))


def test_conjugate_is_the_inverse():
    rng = np.random.default_rng(4)
    q = random_unit(rng, 20)
    assert np.allclose(quaternion_multiply(q, quaternion_conjugate(q)), IDENTITY, atol=1e-15)
    assert np.allclose(np.abs(from_scipy(to_scipy(quaternion_conjugate(q)) * to_scipy(q))), IDENTITY, atol=1e-15)


def test_normalise_and_bad_input():
    q = normalise([[0.0, 3.0, 0.0, 4.0]])
    assert np.allclose(q, [[0.0, 0.6, 0.0, 0.8]])
    with pytest.raises(ValueError, match="zero"):
        normalise([0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"\(\.\.\., 4\)"):
        normalise([1.0, 0.0, 0.0])


def naive_make_continuous(track):
    """The definition, one frame at a time."""
    out = np.array(track, copy=True)
    for t in range(1, len(out)):
        if np.dot(out[t], out[t - 1]) < 0:
            out[t] = -out[t]
    return out


def test_make_continuous_matches_the_sequential_definition():
    rng = np.random.default_rng(5)
    smooth = normalise(np.cumsum(rng.normal(scale=0.1, size=(300, 4)), axis=0) + [3, 0, 0, 0])
    flips = np.where(rng.random(300) < 0.3, -1.0, 1.0)
    track = smooth * flips[:, None]
    out = make_continuous(track)
    assert np.array_equal(out, naive_make_continuous(track))
    assert np.allclose(out, smooth * flips[0], atol=0)
    assert np.all(np.sum(out[1:] * out[:-1], axis=-1) >= 0)


def test_make_continuous_along_another_axis():
    rng = np.random.default_rng(6)
    tracks = random_unit(rng, 3, 40)  # (joints, frames, 4)
    out = make_continuous(tracks, axis=1)
    for j in range(3):
        assert np.array_equal(out[j], naive_make_continuous(tracks[j]))
    with pytest.raises(ValueError, match="time axis"):
        make_continuous(tracks, axis=-1)


def test_align_to_hemisphere():
    rng = np.random.default_rng(7)
    q = random_unit(rng, 100, 3)
    reference = random_unit(rng, 3)
    out = align_to_hemisphere(q, reference)
    assert np.all(quaternion_inner(out, reference) >= 0)
    assert np.allclose(np.abs(out), np.abs(q), atol=0)


def test_geodesic_angle_equals_scipy_and_keeps_tiny_angles():
    rng = np.random.default_rng(8)
    p, q = random_unit(rng, 100), random_unit(rng, 100)
    expected = np.degrees((to_scipy(q).inv() * to_scipy(p)).magnitude())
    assert np.allclose(geodesic_angle(p, q), expected, atol=1e-10)
    assert np.allclose(geodesic_angle(p, -q), expected, atol=1e-10)
    tiny = np.radians(1e-7)
    turned = quaternion_multiply(p, [np.cos(tiny / 2), np.sin(tiny / 2), 0.0, 0.0])
    assert np.allclose(geodesic_angle(turned, p), 1e-7, rtol=1e-6)
