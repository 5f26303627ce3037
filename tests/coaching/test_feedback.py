"""Per-repetition feedback (coaching/): the departures against naive references from positions,
the body's words on two producers' skeletons, the picking of moments against a loop, and the
demo's known technique errors found where its manifest says they are."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from mocap_studio.coaching.anatomy import body_of
from mocap_studio.coaching.departures import departures, departures_within, facing_as_the_template, posture
from mocap_studio.coaching.feedback import FLOOR_DEGREES, feedback_template, group_feedback
from mocap_studio.coaching.moments import matched_frames, pick_moments
from mocap_studio.core.dataset import load_group
from mocap_studio.core.demo_techniques import suit_skeleton
from mocap_studio.core.engine import average_group
from mocap_studio.core.errors import MocapInputError
from mocap_studio.core.parameters import AveragingParameters
from mocap_studio.core.pose_positions import root_relative_positions, skeleton_arrays
from mocap_studio.core.rotations import joint_quaternions
from mocap_studio.kernels.pose import pose_dtw
from support.demo import manifest_of
from support.naive_feedback import naive_departure, naive_matched_frames, naive_pick_moments
from support.producer_skeletons import producer_recording
from support.rotation_support import scipy_to_wxyz, wxyz_to_scipy

NA_ROT = AveragingParameters(methods=("na-rot",))
UP = np.array([0.0, 1.0, 0.0])
# the child each joint's segment runs to where it has several (the others have one, or none)
PRINCIPAL = {"Hips": ("SpineLow", "Spine"), "Chest": ("Neck",)}


def skeleton_and_rest(producer: str):
    if producer == "suit":
        skeleton = suit_skeleton()
        motion = np.zeros((1, skeleton.channel_count))
        motion[0, skeleton.channel_index("Hips.Rx")] = -90.0  # stand the Z-up body up in the Y-up world
        return skeleton, joint_quaternions(skeleton, motion)[0]
    recording, _ = producer_recording("bandai-namco")
    return recording.skeleton, joint_quaternions(recording.skeleton, recording.motion)[0]


def perturbed(rest: np.ndarray, frames: int, rng, degrees: float) -> np.ndarray:
    """(frames, J, 4): the rest pose with every joint turned by a random rotation up to ``degrees``."""
    out = np.empty((frames,) + rest.shape)
    for f in range(frames):
        turns = Rotation.from_rotvec(rng.normal(size=(len(rest), 3)) * np.radians(degrees) / 2)
        out[f] = scipy_to_wxyz(wxyz_to_scipy(rest) * turns)
    return out


def naive_setup(skeleton, body):
    parents, offsets = skeleton_arrays(skeleton)
    names = skeleton.joint_names
    children = {j: [c for c in range(len(names)) if parents[c] == j] for j in range(len(names))}

    def child(j):
        kids = children[j]
        chosen = [c for c in kids if names[c] in PRINCIPAL.get(names[j], ())]
        return chosen[0] if chosen else (kids[0] if len(kids) == 1 else None)

    def end_site(j):
        return skeleton.joints[j].end_sites[0] if skeleton.joints[j].end_sites else None

    return parents, offsets, child, end_site


@pytest.mark.parametrize("producer", ["suit", "bandai-namco"])
def test_departures_equal_the_naive_reference_from_positions(producer):
    rng = np.random.default_rng(3)
    skeleton, rest = skeleton_and_rest(producer)
    body = body_of(skeleton)
    parents, offsets, child, end_site = naive_setup(skeleton, body)
    q_t, q_r = perturbed(rest, 6, rng, 50.0), perturbed(rest, 7, rng, 50.0)
    shape_t = posture(q_t, root_relative_positions(q_t, parents, offsets), body, UP)
    shape_r = posture(q_r, root_relative_positions(q_r, parents, offsets), body, UP)
    ti, rj = np.array([0, 2, 5, 5, 3]), np.array([6, 0, 1, 4, 3])
    found = departures(shape_t, shape_r, ti, rj, body)
    checked = {kind: 0 for kind in ("bend", "direction", "pelvis")}
    for p, (i, n) in enumerate(zip(ti, rj)):
        for joint in body.reported:
            kind = body.joints[joint].kind
            size, flexion, towards, turn = naive_departure(
                q_t[i],
                q_r[n],
                joint,
                kind,
                parents=parents,
                offsets=offsets,
                child=child(joint),
                end_site=end_site(joint),
                roles=body.heading,
                up=UP,
            )
            assert found.degrees[p, joint] == pytest.approx(size, abs=1e-6), (skeleton.joint_names[joint], kind)
            if kind == "bend":
                assert found.flexion[p, joint] == pytest.approx(flexion, abs=1e-6)
            else:
                np.testing.assert_allclose(found.towards[p, joint], towards, atol=1e-9)
            if kind == "pelvis":
                assert found.turn[p] == pytest.approx(turn, abs=1e-6)
            checked[kind] += 1
    assert all(checked.values()), checked


def test_departures_within_the_tolerance_are_the_smallest_over_the_shifts():
    rng = np.random.default_rng(5)
    skeleton, rest = skeleton_and_rest("suit")
    body = body_of(skeleton)
    parents, offsets = skeleton_arrays(skeleton)
    q_t, q_r = perturbed(rest, 9, rng, 30.0), perturbed(rest, 12, rng, 30.0)
    shape_t = posture(q_t, root_relative_positions(q_t, parents, offsets), body, UP)
    shape_r = posture(q_r, root_relative_positions(q_r, parents, offsets), body, UP)
    matched = np.array([0, 1, 1, 3, 5, 6, 8, 10, 11])
    found = departures_within(shape_t, shape_r, matched, body, 2)
    for i in range(9):
        for joint in body.reported:
            sizes = {}
            for s in range(-2, 3):
                n = int(np.clip(matched[i] + s, 0, 11))
                sizes[n] = departures(shape_t, shape_r, np.array([i]), np.array([n]), body).degrees[0, joint]
            assert found.degrees[i, joint] == pytest.approx(min(sizes.values()), abs=1e-9)
            assert sizes[int(found.frames[i, joint])] == pytest.approx(found.degrees[i, joint], abs=1e-9)


def test_a_repetition_facing_another_wall_departs_nowhere():
    """Turned as a whole about the vertical, the repetition is the template: its pelvis turn is
    counted from where it starts facing, and every other departure is the joint's own."""
    rng = np.random.default_rng(8)
    skeleton, rest = skeleton_and_rest("suit")
    body = body_of(skeleton)
    parents, offsets = skeleton_arrays(skeleton)
    q_t = perturbed(rest, 10, rng, 20.0)
    q_r = q_t.copy()
    q_r[:, body.pelvis] = scipy_to_wxyz(
        Rotation.from_rotvec(np.radians(35.0) * UP) * wxyz_to_scipy(q_t[:, body.pelvis])
    )
    shape_t = posture(q_t, root_relative_positions(q_t, parents, offsets), body, UP)
    raw = posture(q_r, root_relative_positions(q_r, parents, offsets), body, UP)
    matched = np.arange(10)
    assert departures(shape_t, raw, matched, matched, body).turn == pytest.approx(np.full(10, 35.0), abs=1e-6)
    facing = facing_as_the_template(raw, shape_t, matched, 3)
    found = departures(shape_t, facing, matched, matched, body)
    assert np.nanmax(found.degrees) < 1e-6


def test_matched_frames_and_moments_equal_the_loops():
    rng = np.random.default_rng(11)
    for _ in range(5):
        a, b = rng.normal(size=(int(rng.integers(8, 30)), 4, 3)), rng.normal(size=(int(rng.integers(8, 30)), 4, 3))
        _, path = pose_dtw(a, b)
        np.testing.assert_array_equal(matched_frames(path, len(a)), naive_matched_frames(path, len(a)))
    for trial in range(20):
        size = np.abs(np.cumsum(rng.normal(size=(int(rng.integers(5, 60)), 6)), axis=0)) * 4
        size[:, trial % 6] = np.nan  # a joint not reported
        kwargs = {"frame_time": 0.01, "limit": 3, "floor": rng.uniform(0, 15), "separation": rng.uniform(0, 0.2)}
        assert pick_moments(size, **kwargs) == naive_pick_moments(size, **kwargs)


def test_the_body_in_words_on_the_suit_and_on_bandai_namcos_skeleton():
    suit = body_of(suit_skeleton())
    said = {j.name: (j.kind, j.words, j.part) for j in suit.joints}
    assert said["LeftLeg"] == ("bend", "left knee", "left knee")
    assert said["RightForearm"] == ("bend", "right elbow", "right elbow")
    assert said["LeftThigh"] == ("direction", "left hip", "left thigh")
    assert said["RightArm"] == ("direction", "right shoulder", "right upper arm")
    assert said["SpineLow"][1:] == ("lower spine", "lower spine") and said["SpineMid"][2] == "upper spine"
    assert said["LeftShoulder"][1] == "left collarbone" and said["Hips"] == ("pelvis", "hips", "hips")
    assert said["LeftFoot"][0] == said["RightHand"][0] == "none"  # a sensor's orientation, no segment
    np.testing.assert_allclose(suit.joints[0].segment, [0, 0, 1])  # the hips turn the spine, not a thigh
    chest = suit.by_name("Chest")
    np.testing.assert_allclose(chest.segment, [0, 0, 1])  # towards the neck, not a shoulder
    bandai = body_of(producer_recording("bandai-namco")[0].skeleton)
    said = {j.name: (j.kind, j.words, j.part) for j in bandai.joints}
    assert said["joint_Root"][0] == "none" and said["Hips"][0] == "pelvis"  # the still root is above the pelvis
    assert said["LowerLeg_R"] == ("bend", "right knee", "right knee") and said["UpperArm_L"][2] == "left upper arm"
    assert said["Spine"][1] == "spine" and said["Shoulder_R"][1] == "right collarbone"
    assert said["Foot_L"] == ("direction", "left ankle", "left foot") and said["Toes_L"][1] == "Toes_L"


@pytest.fixture(scope="module")
def demo_feedback(demo_dataset):
    manifest = manifest_of(demo_dataset)
    out = {}
    for entry in manifest["groups"]:
        if entry["technique_errors"]:
            result = average_group(load_group(demo_dataset / entry["path"], demo_dataset), NA_ROT)
            out[entry["path"]] = (entry, result, group_feedback(result))
    return out


def test_the_worst_moment_of_each_faulty_repetition_names_the_joint_within_the_stretch(demo_feedback):
    checked = 0
    for entry, _result, feedback in demo_feedback.values():
        for error in entry["technique_errors"]:
            for held in error["recordings"]:
                repetition = next(r for r in feedback.repetitions if r.name.endswith("/" + held["file"]))
                worst = repetition.moments[0]
                assert worst.joint == error["joint"], repetition.sentences
                assert held["seconds"][0] <= worst.time <= held["seconds"][1], (worst.time, held)
                if error["kind"] == "bend":
                    assert not worst.timing and error["words"] in worst.direction, worst.sentence
                    assert worst.degrees > 0.5 * abs(error["amount"])
                else:
                    assert worst.timing and worst.direction == "later", worst.sentence
                    assert worst.lag == pytest.approx(error["amount"], rel=0.5)
                assert worst.part in worst.sentence and worst.sentence.startswith(repetition.label + ":")
                checked += 1
    assert checked == 3


def test_repetitions_bent_wrong_rank_below_the_clean_ones(demo_feedback):
    """The aligned score takes timing out by construction (the §13 alignment), so only the bend
    errors must rank last; the late elbow is found as a moment (the test above)."""
    for entry, _result, feedback in demo_feedback.values():
        faulty = {
            f"{entry['path']}/{held['file']}" for error in entry["technique_errors"] for held in error["recordings"]
        }
        clean = [r for r in feedback.repetitions if r.name not in faulty]
        assert len(clean) == len(feedback.repetitions) - len(faulty)
        for error in entry["technique_errors"]:
            for held in error["recordings"]:
                repetition = next(r for r in feedback.repetitions if r.name == f"{entry['path']}/{held['file']}")
                if error["kind"] == "bend":
                    assert repetition.rank > max(r.rank for r in clean)
                assert all(m.degrees < repetition.moments[0].degrees for r in clean for m in r.moments)


def test_scores_ranks_consistency_and_json(demo_feedback):
    for _, result, feedback in demo_feedback.values():
        errors = result.pose_errors["na-rot"].aligned
        scores = [r.score for r in feedback.repetitions]
        np.testing.assert_allclose(scores, errors.mpjpe_per_recording)
        assert sorted(r.rank for r in feedback.repetitions) == list(range(1, len(scores) + 1))
        assert [r.score for r in feedback.ranking] == sorted(scores)
        assert feedback.consistency.mean == pytest.approx(np.mean(scores))
        assert feedback.consistency.sd == pytest.approx(np.std(scores, ddof=1))
        for j, joint in enumerate(feedback.consistency.joints):
            assert joint.mean == pytest.approx(errors.mpjpe_per_joint[:, j].mean())
            assert joint.sd == pytest.approx(errors.mpjpe_per_joint[:, j].std(ddof=1))
        data = json.loads(json.dumps(feedback.to_json(), allow_nan=False))
        assert [r["label"] for r in data["ranking"]] == [r.label for r in feedback.ranking]
        assert all(s for r in data["repetitions"] for s in r["sentences"])


def test_the_template_asked_for_must_have_been_measured(demo_feedback):
    _, result, _ = next(iter(demo_feedback.values()))
    assert feedback_template(result) == "na-rot"
    with pytest.raises(MocapInputError, match="no LA template .*NA-rot.*--methods la"):
        group_feedback(result, "la")


@pytest.mark.parametrize("where", ["shorin_ryu/session1/yoko_geri_left", "bandai_namco_1/bow"])
def test_real_groups_get_sentences_about_their_own_joints(shared_data, where):
    result = average_group(load_group(shared_data / where, shared_data), NA_ROT)
    feedback = group_feedback(result)
    body = body_of(result.skeleton_template.skeleton)
    assert sorted(r.rank for r in feedback.repetitions) == list(range(1, len(result.recording_names) + 1))
    words = {j.part for j in body.joints if j.reported}
    said = [m for r in feedback.repetitions for m in r.moments]
    assert said, "a real group has departures worth saying"
    for moment in said:
        assert moment.joint in result.joint_names and moment.part in words and moment.degrees >= FLOOR_DEGREES
        recording = result.poses.own_quaternions[moment.recording]
        assert 0 <= moment.frame < len(recording) and 0 <= moment.template_frame < result.frames
        assert moment.part in moment.sentence
