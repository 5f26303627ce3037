"""Body roles on six producers' skeletons (one posed body each), roles files and their errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mocap_studio.core.errors import MocapInputError
from mocap_studio.core.kinematics import forward_kinematics
from mocap_studio.recognition.features import kick_features, role_points
from mocap_studio.recognition.roles import (
    ROLES,
    RoleOverrides,
    builtin_profiles,
    normalised,
    read_roles_file,
    resolve_roles,
    write_roles_file,
)
from support.producer_skeletons import EXPECTED_NAMING, POINTS, PRODUCERS, producer_recording


@pytest.mark.parametrize("producer", sorted(PRODUCERS))
def test_every_producer_resolves_every_role_to_the_joint_at_that_point(producer):
    recording, expected = producer_recording(producer)
    roles = resolve_roles(recording.skeleton)
    assert roles.joints == expected
    assert set(roles.joints) == set(ROLES)
    assert EXPECTED_NAMING.get(producer, producer) in roles.naming
    # the joint a role names sits at that body point in forward kinematics
    for role, position in role_points(recording, roles).items():
        np.testing.assert_allclose(position[0], POINTS[role], atol=1e-9, err_msg=role)


def naive_paper_angles(p: dict) -> np.ndarray:
    """docs/method.md §10 written out with arccos, straight from the body points."""
    x = np.subtract(p["right_hip"], p["left_hip"])
    y = np.subtract(p["hips"], p["chest"])
    z = np.cross(x, y)
    limbs = [
        np.subtract(p[a], p[b])
        for a, b in (
            ("left_hip", "left_knee"),
            ("right_hip", "right_knee"),
            ("left_ankle", "left_knee"),
            ("right_ankle", "right_knee"),
        )
    ]
    return np.array(
        [np.degrees(np.arccos(l @ a / np.linalg.norm(l) / np.linalg.norm(a))) for l in limbs for a in (x, y, z)]
    )


@pytest.mark.parametrize("producer", sorted(PRODUCERS))
def test_the_paper_angles_are_the_same_on_every_producer(producer):
    recording, _ = producer_recording(producer)
    np.testing.assert_allclose(kick_features(recording)[0], naive_paper_angles(POINTS), atol=1e-7)


def test_names_match_without_case_or_namespace():
    assert normalised("mixamorig:LeftUpLeg") == "leftupleg"
    assert normalised("Character1|Hips") == "hips"
    assert {p.name for p in builtin_profiles()} >= {"shadow", "bandai-namco", "mixamo-cmu", "xsens-mvn", "joint-named"}


def test_a_skeleton_without_a_role_is_told_which_roles_it_lacks_and_which_joints_it_has():
    recording, _ = producer_recording("shadow")
    from mocap_studio.recognition.reduction import reduce_recording

    upper_body = reduce_recording(recording, ["Head", "LeftHand", "RightHand"], rigid_invariant=False)
    with pytest.raises(MocapInputError) as error:
        kick_features(upper_body)
    message = error.value.message
    assert "lacks left_hip, left_knee, left_ankle, right_hip, right_knee, right_ankle" in message
    assert "its joints are Hips, SpineLow, SpineMid, Chest" in message and "--roles FILE" in message


def test_a_roles_file_names_the_joints_of_an_unknown_producer(tmp_path):
    recording, expected = producer_recording("shadow")
    renamed = {"LeftLeg": "L_Knee_jnt", "RightLeg": "R_Knee_jnt"}
    skeleton = recording.skeleton
    from dataclasses import replace

    joints = tuple(replace(j, name=renamed.get(j.name, j.name)) for j in skeleton.joints)
    other = recording.with_motion(recording.motion, skeleton=type(skeleton)(joints))
    assert "left_knee" not in resolve_roles(other.skeleton).joints
    path = tmp_path / "roles.json"
    path.write_text(json.dumps({"roles": {"left_knee": "l_knee_JNT", "right_knee": ["RKnee", "R_Knee_jnt"]}}))
    overrides = read_roles_file(path)
    roles = resolve_roles(other.skeleton, overrides)
    assert roles.joints["left_knee"] == "L_Knee_jnt" and roles.joints["right_knee"] == "R_Knee_jnt"
    assert str(path) in roles.naming
    np.testing.assert_allclose(kick_features(other, overrides), kick_features(recording), atol=1e-12)


def test_roles_files_round_trip_and_their_errors_name_file_and_line(tmp_path):
    path = tmp_path / "roles.json"
    write_roles_file(path, {"left_knee": "LKnee", "chest": ["Spine3", "Spine2"]})
    back = read_roles_file(path)
    assert back.roles == {"left_knee": ("LKnee",), "chest": ("Spine3", "Spine2")}
    assert json.loads(path.read_text())["format"] == "mocap-studio roles 1"

    def error_of(text):
        path.write_text(text)
        with pytest.raises(MocapInputError) as error:
            read_roles_file(path)
        return error.value

    bad = error_of('{\n  "roles": {\n    "left_knee": "A",\n  }\n}')
    assert bad.file == str(path) and bad.line == 4 and "not valid JSON" in bad.message
    bad = error_of('{\n  "roles": {\n    "left_kneee": "A"\n  }\n}')
    assert bad.line == 3 and "unknown role 'left_kneee'" in bad.message and "left_knee" in bad.message
    bad = error_of('{"roles": {"left_knee": 3}}')
    assert "joint name or a list of joint names" in bad.message
    assert "holds" in error_of('["left_knee"]').message
    with pytest.raises(MocapInputError, match="cannot read the roles file"):
        read_roles_file(tmp_path / "missing.json")


def test_a_role_named_for_a_joint_the_skeleton_lacks_is_an_error_with_the_line(tmp_path):
    recording, _ = producer_recording("bandai-namco")
    path = tmp_path / "roles.json"
    path.write_text('{\n  "roles": {\n    "left_knee": "LeftKnee"\n  }\n}')
    with pytest.raises(MocapInputError) as error:
        resolve_roles(recording.skeleton, read_roles_file(path))
    assert error.value.line == 3 and "no joint LeftKnee" in error.value.message
    assert "UpperLeg_L" in error.value.message  # the joints it has


def test_a_role_above_the_one_it_should_hang_from_is_refused():
    recording, _ = producer_recording("shadow")
    swapped = RoleOverrides({"left_hip": ("LeftLeg",), "left_knee": ("LeftThigh",)})
    with pytest.raises(MocapInputError, match=r"role left_knee \(LeftThigh\) must lie below role left_hip \(LeftLeg\)"):
        resolve_roles(recording.skeleton, swapped)


def test_the_built_in_namings_are_all_complete():
    for profile in builtin_profiles():
        assert set(profile.roles) == set(ROLES), profile.name


def test_real_bandai_namco_skeleton_reads_as_its_naming(shared_data):
    from mocap_studio.core.bvh import read_bvh

    recording = read_bvh(shared_data / "bandai_namco_1" / "bow" / "dataset-1_bow_normal_001.bvh")
    roles = resolve_roles(recording.skeleton)
    assert "'bandai-namco' naming" in roles.naming and set(roles.joints) == set(ROLES)
    assert roles.joints["left_knee"] == "LowerLeg_L" and roles.joints["left_shoulder"] == "UpperArm_L"
    # the paper's angles from the named joints' FK positions, by hand
    pose = forward_kinematics(recording.skeleton, recording.motion)
    at = {name: pose.positions[:, i] for i, name in enumerate(pose.names)}
    names = {
        "hips": "Hips",
        "chest": "Chest",
        "left_hip": "UpperLeg_L",
        "left_knee": "LowerLeg_L",
        "left_ankle": "Foot_L",
        "right_hip": "UpperLeg_R",
        "right_knee": "LowerLeg_R",
        "right_ankle": "Foot_R",
    }
    frame = recording.frames // 2
    expected = naive_paper_angles({role: at[joint][frame] for role, joint in names.items()})
    np.testing.assert_allclose(kick_features(recording)[frame], expected, atol=1e-7)
