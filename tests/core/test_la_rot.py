"""LA-rot (docs/method.md §12): the oracle is §4's fit (itself proven against statsmodels in test_kalman.py)
applied to hemisphere-aligned quaternion components, composed here from the pieces."""

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from mocap_studio.core.angles import wrap
from mocap_studio.core.bvh import read_bvh, write_bvh
from mocap_studio.core.la import fit_local_level
from mocap_studio.core.la_rot import hemisphere_aligned, la_rot_average, la_rot_inputs, la_rot_recordings
from mocap_studio.core.quaternions import align_to_hemisphere, geodesic_angle
from mocap_studio.core.rotations import (
    joint_quaternions,
    other_euler_branch,
    rotation_joints,
    template_motion,
    translation_columns,
)

SHARED_DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"
GROUPS = {  # the suit (ZYX) and Bandai Namco (ZXY, six channels a joint, styles instead of repetitions)
    "shorin_ryu": "shorin_ryu/session1/mae_geri_left",
    "bandai_namco_1": "bandai_namco_1/walk",
}


@pytest.fixture(scope="module", params=sorted(GROUPS))
def group(request):
    folder = SHARED_DATA / GROUPS[request.param]
    if not folder.is_dir():
        pytest.skip(f"real recordings not found at {folder} (the shared/ folder beside the repo)")
    return [read_bvh(p) for p in sorted(folder.glob("*.bvh"))[:10]]


def naive_aligned(quaternions, reference):
    """The definition, loop by loop: the reference track made continuous (sequential flips) with
    w ≥ 0 at frame 0, then every sample flipped into the reference's hemisphere at its frame."""
    k, length, joints, _ = quaternions.shape
    out = np.array(quaternions, copy=True)
    ref = np.array(quaternions[reference], copy=True)
    for j in range(joints):
        for t in range(1, length):
            if np.dot(ref[t, j], ref[t - 1, j]) < 0:
                ref[t, j] = -ref[t, j]
        if ref[0, j, 0] < 0:
            ref[:, j] = -ref[:, j]
        for r in range(k):
            for t in range(length):
                if np.dot(out[r, t, j], ref[t, j]) < 0:
                    out[r, t, j] = -out[r, t, j]
    return out


def oracle_template(quaternions, shared_variance, reference=0):
    aligned = naive_aligned(quaternions, reference)
    k, length, joints, _ = aligned.shape
    mean = np.empty((length, joints, 4))
    for j in range(joints):
        for c in range(4):
            mean[:, j, c] = fit_local_level(aligned[:, :, j, c].T, shared_variance=shared_variance).mean
    return mean / np.linalg.norm(mean, axis=-1, keepdims=True)


def randomly_flipped(quaternions, seed):
    rng = np.random.default_rng(seed)
    return quaternions * rng.choice([-1.0, 1.0], quaternions.shape[:-1] + (1,))


@pytest.mark.slow
@pytest.mark.parametrize("shared_variance", [True, False])
def test_la_rot_is_section4_on_each_aligned_component(group, shared_variance):
    quaternions, translations = la_rot_inputs(group)
    quaternions = randomly_flipped(quaternions, 1)  # stored signs are arbitrary
    result = la_rot_average(quaternions, translations, shared_variance=shared_variance)
    expected = oracle_template(quaternions, shared_variance)
    assert np.max(np.abs(result.quaternions - expected)) < 1e-12
    assert np.allclose(np.linalg.norm(result.quaternions, axis=-1), 1.0, atol=1e-14)
    assert np.array_equal(result.translations, translations.mean(axis=0))
    assert result.variance.shape == result.quaternions.shape and np.all(result.variance >= 0)
    assert result.observation_variance.shape == result.quaternions.shape[1:] + (len(group),)
    assert result.converged.all()


@pytest.mark.slow
def test_hemisphere_alignment_equals_the_definition(group):
    quaternions = randomly_flipped(la_rot_inputs(group)[0], 2)
    for reference in (0, 3):
        assert np.array_equal(hemisphere_aligned(quaternions, reference), naive_aligned(quaternions, reference))


def test_inputs_are_slerp_time_normalised_to_the_longest_recording(group):
    quaternions, translations = la_rot_inputs(group)
    length = max(r.frames for r in group)
    assert quaternions.shape == (len(group), length, len(group[0].skeleton.joints), 4)
    times = np.arange(length) * (group[1].frames - 1) / (length - 1)
    columns = translation_columns(group[1].skeleton)
    for j in rotation_joints(group[1].skeleton):
        own = Rotation.from_euler(j.order, group[1].motion[:, j.columns], degrees=True)
        expected = Slerp(np.arange(group[1].frames), own)(times).as_quat()[:, [3, 0, 1, 2]]
        assert np.max(geodesic_angle(quaternions[1, :, j.index], expected)) < 1e-9
    for c, column in enumerate(columns):
        assert np.allclose(
            translations[1, :, c], np.interp(times, np.arange(group[1].frames), group[1].motion[:, column])
        )


@pytest.mark.slow
@pytest.mark.parametrize("shared_variance", [True, False])
def test_flipping_signs_on_random_frames_leaves_the_template_unchanged(group, shared_variance):
    quaternions, translations = la_rot_inputs(group)
    base = la_rot_average(quaternions, translations, shared_variance=shared_variance)
    for seed in (3, 4):
        flipped = la_rot_average(randomly_flipped(quaternions, seed), translations, shared_variance=shared_variance)
        assert np.max(np.abs(flipped.quaternions - base.quaternions)) < 1e-9


def rewritten_on_the_other_branch(recording, frames):
    motion = recording.motion.copy()
    for joint in rotation_joints(recording.skeleton):
        columns = list(joint.columns)
        motion[frames, columns] = wrap(other_euler_branch(motion[frames, columns]))
    return recording.with_motion(motion)


@pytest.mark.slow
@pytest.mark.parametrize("shared_variance", [True, False])
def test_a_stretch_on_the_other_euler_branch_leaves_the_template_unchanged(group, shared_variance):
    """The same rotations from other file values. With per-recording variances the ML fit (K + 1
    parameters) stops within BFGS's gradient tolerance (1e-6) of the optimum and input rounding
    (1e-16) moves that stopping point: measured 2e-9 at worst on the suit's groups."""
    base = la_rot_recordings(group, shared_variance=shared_variance)
    changed = list(group)
    changed[3] = rewritten_on_the_other_branch(group[3], slice(5, 40))
    assert not np.allclose(changed[3].motion, group[3].motion)
    result = la_rot_recordings(changed, shared_variance=shared_variance)
    difference = np.abs(align_to_hemisphere(result.quaternions, base.quaternions) - base.quaternions)
    assert np.max(difference) < (1e-9 if shared_variance else 1e-8)


def test_identical_recordings_give_themselves(group):
    result = la_rot_recordings([group[0]] * 5)
    own = joint_quaternions(group[0].skeleton, group[0].motion)
    assert np.max(geodesic_angle(result.quaternions, own)) < 1e-8
    assert np.max(np.abs(align_to_hemisphere(result.quaternions, own) - own)) < 1e-9


@pytest.mark.slow
def test_the_reference_chooses_only_the_hemisphere(group):
    """With one shared variance the model does not care about the order of the recordings."""
    order = [2] + [i for i in range(len(group)) if i != 2]
    moved = la_rot_recordings(group, reference=2)
    first = la_rot_recordings([group[i] for i in order], reference=0)
    assert moved.reference == 2
    assert np.max(geodesic_angle(moved.quaternions, first.quaternions)) < 1e-9


def test_a_written_la_rot_template_reads_back_to_the_same_rotations(group, tmp_path):
    """Seven decimals: the BVH writer's default six round each angle by up to 5e-7°, and three
    such errors reached 1.1e-6° on Bandai Namco's walk template."""
    result = la_rot_recordings(group)
    skeleton = group[0].skeleton
    motion = template_motion(skeleton, result.quaternions, result.translations)
    rotation = np.setdiff1d(np.arange(skeleton.channel_count), translation_columns(skeleton))
    motion[:, rotation] = wrap(motion[:, rotation])
    write_bvh(group[0].with_motion(motion), tmp_path / "template_la_rot.bvh", precision=7)
    back = read_bvh(tmp_path / "template_la_rot.bvh")
    assert np.max(geodesic_angle(joint_quaternions(back.skeleton, back.motion), result.quaternions)) < 1e-6


def test_bad_input(group):
    quaternions, translations = la_rot_inputs(group)
    with pytest.raises(ValueError, match="reference recording 11 is not among the 10"):
        la_rot_average(quaternions, reference=10)
    with pytest.raises(ValueError, match=r"\(K, L, J, 4\)"):
        la_rot_average(quaternions[0])
    with pytest.raises(ValueError, match="translations"):
        la_rot_average(quaternions, translations[:, :-1])
    with pytest.raises(ValueError, match="no recordings"):
        la_rot_inputs([])
