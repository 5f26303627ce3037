"""Cutting a take into repetitions (core/takes): the demo's takes, whose truth the generator
wrote; a count fixed; a technique found by its template in a mixed take; every bad input a
``TakeError`` saying what was found; real takes rebuilt from the lab's cuts."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.ndimage import gaussian_filter1d

from mocap_studio.core.bvh import read_bvh
from mocap_studio.core.dataset import load_group
from mocap_studio.core.demo_techniques import suit_skeleton
from mocap_studio.core.recording import Recording
from mocap_studio.core.skeleton import Joint, Skeleton
from mocap_studio.core.takes.cuts import TakeError
from mocap_studio.core.takes.cutter import TakeTemplate, cut_take, group_template
from mocap_studio.core.takes.features import pelvis_index, take_signals
from mocap_studio.core.takes.joining import join_with_blends
from support import real_takes
from support.demo import manifest_of

CLEAR_TAKES = ("kicks/mae_geri_right", "punches/tsuki_right", "blocks/gedan_barai_left", "kicks/mawashi_geri_right")


def demo_take(root, group):
    entry = next(t for t in manifest_of(root)["takes"] if t["group"] == group)
    return read_bvh(root / entry["file"]), entry["repetitions"]


@pytest.mark.parametrize("group", CLEAR_TAKES)
def test_the_demo_takes_are_cut_into_their_ten_repetitions_in_the_rests_between_them(demo_dataset, group):
    take, truth = demo_take(demo_dataset, group)
    cuts = cut_take(take)
    assert cuts.method == "repetitions" and len(cuts.repetitions) == len(truth) == 10
    reps = cuts.repetitions
    for k in range(9):
        assert reps[k].last == reps[k + 1].first  # back to back: one shared boundary frame
        assert truth[k]["moving_last"] <= reps[k].last <= truth[k + 1]["moving_first"]  # in the rest
    for rep, true in zip(reps, truth):  # every repetition holds one whole movement
        assert rep.first <= true["moving_first"] and rep.last >= true["moving_last"]
        assert 0.5 < rep.confidence <= 1.0 and rep.distance > 0.0


def test_a_count_fixes_the_number_and_a_count_too_large_says_what_the_take_holds(demo_dataset):
    take, _ = demo_take(demo_dataset, "kicks/mae_geri_right")
    assert len(cut_take(take, count=10).repetitions) == 10
    fewer = cut_take(take, count=7)
    assert fewer.method == "count" and len(fewer.repetitions) == 7
    with pytest.raises(TakeError, match=r"--count 200 is more than the take holds: .* at most \d+"):
        cut_take(take, count=200)


def test_a_template_finds_its_technique_in_a_mixed_take_and_leaves_the_other(demo_dataset):
    kick, kick_truth = demo_take(demo_dataset, "kicks/mae_geri_right")
    punch, _ = demo_take(demo_dataset, "punches/tsuki_right")
    mixed = join_with_blends([kick, punch]).recording
    kicks_end = kick.frames
    template = group_template(load_group(demo_dataset / "kicks" / "mae_geri_right").recordings, "mae_geri_right")
    cuts = cut_take(mixed, template=template)
    assert cuts.method == "template" and len(cuts.repetitions) == 10
    assert all(rep.last <= kicks_end + 20 for rep in cuts.repetitions)  # no punch taken for a kick
    for rep, true in zip(cuts.repetitions, kick_truth):
        assert rep.first <= true["moving_first"] and rep.last >= true["moving_last"]
    one = TakeTemplate(read_bvh(demo_dataset / "kicks" / "mae_geri_right" / "sample3.bvh"), "sample3")
    assert len(cut_take(mixed, template=one).repetitions) == 10


# --- bad input: one line saying what was found ------------------------------------------------


def _suit_take(motion):
    return Recording(suit_skeleton(), 0.01, motion)


def test_a_take_shorter_than_two_seconds(demo_dataset):
    sample = read_bvh(demo_dataset / "kicks" / "mae_geri_right" / "sample0.bvh")
    with pytest.raises(
        TakeError, match=rf"lasts {sample.duration:.2f} s \({sample.frames} frames\): cutting needs at least 2 s"
    ):
        cut_take(sample)


def test_a_take_with_one_repetition(demo_dataset):
    sample = read_bvh(demo_dataset / "kicks" / "mae_geri_right" / "sample0.bvh")
    take = join_with_blends([sample], lead_seconds=0.6).recording
    with pytest.raises(TakeError, match=r"holds one repetition only: one movement of \d\.\d\d s"):
        cut_take(take)


def test_a_still_pose_and_a_take_with_nothing_repeated(demo_dataset):
    rng = np.random.default_rng(1)
    guard = read_bvh(demo_dataset / "kicks" / "mae_geri_right" / "sample0.bvh").motion[0]
    still = np.tile(guard, (600, 1))
    still[:, 3:] += rng.normal(0.0, 0.05, (600, still.shape[1] - 3))
    with pytest.raises(TakeError, match=r"the body hardly moves in the take"):
        cut_take(_suit_take(still))
    wander = np.tile(guard, (600, 1))
    wander[:, 3:] += 400.0 * gaussian_filter1d(rng.normal(size=(600, still.shape[1] - 3)), 15, axis=0)
    with pytest.raises(TakeError, match=r"no repeated movement in the take: .* 0\.\d\d of the unrelated distance"):
        cut_take(_suit_take(wander))
    assert len(cut_take(_suit_take(wander), count=4).repetitions) == 4  # a count says how often, whatever repeats


def test_a_template_of_another_skeleton(demo_dataset):
    take, _ = demo_take(demo_dataset, "kicks/mae_geri_right")
    joints = list(take.skeleton.joints)
    joints[2] = Joint("Knee_L", joints[2].parent, joints[2].offset, joints[2].channels, joints[2].end_sites)
    other = Recording(Skeleton(tuple(joints)), 0.01, take.motion[:150])
    with pytest.raises(TakeError, match=r"another skeleton than the take: joint 3 is 'Knee_L', expected 'LeftLeg'"):
        cut_take(take, template=TakeTemplate(other, "knee.bvh"))


# --- the features ---------------------------------------------------------------------------


def test_the_features_do_not_depend_on_where_the_athlete_faces(demo_dataset):
    take, _ = demo_take(demo_dataset, "kicks/mae_geri_right")
    turned = take.motion.copy()
    turned[:, take.skeleton.channel_index("Hips.Ry")] += 90.0  # a quarter turn about the vertical
    a, b = take_signals(take, 0.04), take_signals(take.with_motion(turned), 0.04)
    assert np.allclose(a.features, b.features, atol=1e-9)
    assert pelvis_index(take.skeleton) == 0


# --- real takes rebuilt from the lab's cuts ---------------------------------------------------

REAL_CASES = [("session1", "mae_geri_right"), ("session1", "empi_left"), ("session2", "hiza_geri_right")]


@pytest.mark.real_data
@pytest.mark.parametrize(("session", "group"), REAL_CASES)
def test_a_rebuilt_take_is_cut_near_the_labs_cuts(session, group):
    if not real_takes.available():
        pytest.skip(f"real recordings not found at {real_takes.SHORIN}")
    take = real_takes.shorin_take(session, group)
    cuts = cut_take(take.recording)
    assert len(cuts.repetitions) == len(take.cuts) == 10
    errors = real_takes.boundary_errors([(r.first, r.last) for r in cuts.repetitions], take.cuts, 0.01)
    assert np.mean(errors <= 0.1) >= 0.75 and np.median(errors) <= 0.06
    assert pelvis_index(take.recording.skeleton) == 0


@pytest.mark.real_data
def test_bandai_namcos_skeleton_is_cut_too():
    if not (real_takes.BANDAI / "punch").is_dir():
        pytest.skip(f"Bandai Namco's recordings not found at {real_takes.BANDAI}")
    take = read_bvh(real_takes.BANDAI / "walk" / "dataset-1_walk_normal_001.bvh")
    assert pelvis_index(take.skeleton) == 1  # Hips below a static joint_Root
    cuts = cut_take(take)
    steps = [r.frames * take.frame_time for r in cuts.repetitions]
    assert len(steps) >= 4 and all(0.8 < s < 1.5 for s in steps)  # a walking cycle of two steps
