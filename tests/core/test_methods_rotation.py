"""LA-rot and NA-rot as methods of the engine (docs/method.md §12): equal to the algorithms run on the
group's slerp inputs, their Euler channels, the twins the 3D flag runs, files that read back to
the same rotations, and joints that are not Tait–Bryan triples averaged per channel (bad input)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mocap_studio.core.bvh import read_bvh, write_bvh
from mocap_studio.core.engine import average_group
from mocap_studio.core.la_rot import la_rot_average, la_rot_inputs
from mocap_studio.core.metrics import channel_metrics
from mocap_studio.core.na_rot import na_rot_average
from mocap_studio.core.parameters import AveragingParameters
from mocap_studio.core.pose_positions import skeleton_arrays
from mocap_studio.core.quaternions import geodesic_angle
from mocap_studio.core.recording import Recording
from mocap_studio.core.report import group_report
from mocap_studio.core.rotations import other_euler_branch
from mocap_studio.core.skeleton import Joint, Skeleton
from mocap_studio.review.export import export_templates
from support.rotation_support import motion_quaternions
from support.synthetic import synthetic_group

SHARED_DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"
GROUPS = {"shorin_ryu": "shorin_ryu/session1/mae_geri_left", "bandai_namco_1": "bandai_namco_1/dash"}
ROTATIONS = AveragingParameters(methods=("la-rot", "na-rot"), dba_iterations=20)


def real_group(name: str) -> list[Recording]:
    folder = SHARED_DATA / name
    if not folder.is_dir():
        pytest.skip(f"real recordings not found at {folder} (the shared/ folder beside the repo)")
    return [read_bvh(p) for p in sorted(folder.glob("*.bvh"))[:10]]


@pytest.fixture(scope="module", params=sorted(GROUPS))
def group(request):
    return real_group(GROUPS[request.param])


@pytest.fixture(scope="module")
def averaged(group):
    return group, average_group(group, ROTATIONS, group_path="g")


@pytest.mark.slow
def test_the_methods_are_the_algorithms_on_the_groups_slerp_inputs(averaged):
    recordings, result = averaged
    skeleton = recordings[0].skeleton
    quaternions, translations = la_rot_inputs(recordings)
    parents, offsets = skeleton_arrays(skeleton)
    expected = {
        "la-rot": la_rot_average(quaternions, translations),
        "na-rot": na_rot_average(quaternions, translations, parents, offsets, max_iter=20),
    }
    for method, algorithm in expected.items():
        template = result.template(method)
        # scipy's Euler composition of the written channels is the yardstick
        assert np.max(geodesic_angle(motion_quaternions(skeleton, template.motion), algorithm.quaternions)) < 1e-9
        columns = [i for i, name in enumerate(skeleton.channel_names) if name.rsplit(".", 1)[1].startswith("D")]
        np.testing.assert_allclose(template.motion[:, columns], algorithm.translations, atol=1e-12)
    assert result.method_details["na-rot"]["medoid"] == expected["na-rot"].medoid


def test_their_channels_are_the_templates_euler_curves_measured_as_la_and_nas(averaged):
    recordings, result = averaged
    skeleton = recordings[0].skeleton
    start = recordings[0].motion[0]
    for method in ("la-rot", "na-rot"):
        assert list(result.curves[method]) == result.channels
        for channel in result.channels:
            curve = result.curves[method][channel]
            column = skeleton.channel_index(channel)
            np.testing.assert_array_equal(curve, result.rotation_motion[method][:, column])
            direct = channel_metrics(curve, result.stages[channel].rescaled)
            assert (
                result.metrics[method][channel].rmsd == direct.rmsd
                and result.metrics[method][channel].dtwn == direct.dtwn
            )
            # the channel plots compare like with like: the curve starts on the reference's branch and turn
            assert abs(curve[0] - start[column]) < 90.0, (method, channel)
        assert np.all(np.abs(np.diff(result.template_curve(method, result.channels[0]))) < 180.0)


@pytest.mark.slow
def test_written_templates_read_back_to_the_same_rotations(tmp_path):
    """Bandai Namco's walk is where six decimals were not enough (1.1e-6°)."""
    recordings = real_group("bandai_namco_1/walk")
    result = average_group(recordings, AveragingParameters(methods=("la-rot",)), group_path="walk")
    [path] = export_templates(result, tmp_path)
    assert path.name == "template_la_rot.bvh"
    back = read_bvh(path)
    skeleton = recordings[0].skeleton
    averaged = la_rot_average(*la_rot_inputs(recordings)).quaternions
    assert np.max(geodesic_angle(motion_quaternions(skeleton, back.motion), averaged)) < 1e-6


def test_the_3d_flag_runs_the_twins_of_the_paper_methods_chosen():
    recordings = synthetic_group(5)
    default = average_group(recordings, AveragingParameters(methods=("la",)), group_path="g")
    assert default.methods == ("la",) and list(default.rotation_motion) == ["la-rot"]
    assert list(default.pose_errors) == ["la", "la-rot"] and default.medoid_errors is None
    off = average_group(recordings, AveragingParameters(methods=("la",), geodesic_threshold=None), group_path="g")
    assert off.rotation_motion == {} and list(off.pose_errors) == ["la"]
    rotations = average_group(recordings, AveragingParameters(methods=("na-rot",)), group_path="g")
    assert rotations.methods == ("na-rot",) and list(rotations.pose_errors) == ["na-rot"]
    assert rotations.medoid_errors is not None
    # the twin measured for the rule is the method the user could have chosen
    chosen = average_group(recordings, AveragingParameters(methods=("la", "la-rot")), group_path="g")
    np.testing.assert_array_equal(chosen.rotation_motion["la-rot"], default.rotation_motion["la-rot"])


@pytest.mark.slow
def test_a_stretch_on_the_other_euler_branch_leaves_both_templates_unchanged(group):
    recordings = list(group)
    skeleton = recordings[0].skeleton
    joint = next(j for j in skeleton.joints if j.rotation_order and len(j.rotation_order) == 3 and j.parent >= 0)
    columns = [skeleton.channel_index(f"{joint.name}.{c}") for c in joint.channels if c[0] == "R"]
    motion = recordings[3].motion.copy()
    stretch = slice(len(motion) // 4, len(motion) // 2)
    motion[stretch][:, columns] = other_euler_branch(motion[stretch][:, columns])
    moved = recordings[:3] + [recordings[3].with_motion(motion)] + recordings[4:]
    first, second = (average_group(r, ROTATIONS, group_path="g") for r in (recordings, moved))
    for method in ("la-rot", "na-rot"):
        a, b = (motion_quaternions(skeleton, r.rotation_motion[method]) for r in (first, second))
        assert np.max(geodesic_angle(a, b)) < 1e-9, method


# ---- bad input: joints that are not full Tait–Bryan triples ----------------------------------


def odd_skeleton(proper: bool = True) -> Skeleton:
    """Joints of one and two rotation channels and (through the API only: the BVH reader refuses a
    channel listed twice) a proper Euler order."""
    return Skeleton(
        (
            Joint("Hips", -1, (0, 0, 0), ("Dx", "Dy", "Dz", "Rz", "Ry", "Rx")),
            Joint("Two", 0, (10, 0, 0), ("Rz", "Rx")),
            Joint("One", 1, (0, 10, 0), ("Ry",)),
            Joint("Proper", 0, (0, 0, 10), ("Rz", "Ry", "Rz") if proper else ("Rz", "Ry", "Rx")),
            Joint("Good", 3, (10, 0, 5), ("Rx", "Ry", "Rz"), end_sites=((0, 5, 0),)),
        )
    )


ODD = odd_skeleton()


def odd_group(k=5, seed=0, flip=(), skeleton=ODD):
    rng = np.random.default_rng(seed)
    out = []
    for i in range(k):
        n = int(rng.integers(60, 80))
        u = np.linspace(0, 1, n) ** rng.uniform(0.9, 1.1)
        shape = rng.uniform([10, 0], [60, 1], (skeleton.channel_count, 2))
        motion = np.stack([a * np.sin(np.pi * (u + p)) for a, p in shape], 1) + rng.normal(0, 0.5, (n, len(shape)))
        if i in flip:  # the one-channel joint takes a half turn it does not come back from
            motion[n // 3 :, skeleton.channel_index("One.Ry")] += 180.0
        out.append(Recording(skeleton, 0.01, (motion + 180.0) % 360.0 - 180.0, warnings=[]))
    return out


def test_odd_joints_are_averaged_per_channel_and_said_so():
    result = average_group(odd_group(), AveragingParameters(methods=("la", "na", "la-rot", "na-rot")), group_path="odd")
    odd = {j.name: j.reason for j in result.per_channel_joints}
    assert list(odd) == ["Two", "One", "Proper"]
    assert (
        "2 rotation channels" in odd["Two"] and "1 rotation channel" in odd["One"] and "proper Euler" in odd["Proper"]
    )
    for name in odd:
        assert any(w.startswith(f"{name}: ") and "per channel" in w for w in result.warnings), name
    for paper, rotation in (("la", "la-rot"), ("na", "na-rot")):
        for channel in result.channels:
            if channel.split(".")[0] in odd:  # the paper method's own curve, not a copy of the other's
                np.testing.assert_array_equal(result.curves[rotation][channel], result.curves[paper][channel])
    good = [ODD.channel_index(f"Good.{c}") for c in ("Rx", "Ry", "Rz")]
    assert not np.allclose(result.rotation_motion["la-rot"][:, good], result.rotation_motion["na-rot"][:, good])
    entry = group_report(result)
    assert [j["joint"] for j in entry["joints_averaged_per_channel"]] == ["Two", "One", "Proper"]
    assert entry["joints_averaged_per_channel"][0]["reason"] == odd["Two"]


def test_without_rotation_methods_nothing_is_said_of_odd_joints():
    result = average_group(odd_group(), AveragingParameters(methods=("la",), geodesic_threshold=None), group_path="odd")
    assert result.per_channel_joints == [] and not any("per channel" in w for w in result.warnings)


@pytest.mark.parametrize("lcac", ["flagged", "auto"])
def test_a_flagged_channel_without_a_companion_is_named_not_fatal(lcac):
    result = average_group(odd_group(6, flip=(2, 4)), AveragingParameters(lcac=lcac), group_path="odd")
    assert "One.Ry" in result.flagged_channels()
    assert any(
        w.startswith("One.Ry: its joint has no other rotation channel") and "LCAC not applied" in w
        for w in result.warnings
    )
    assert not any("One.Ry" in e.channels for e in result.edits)


def test_written_odd_templates_read_back(tmp_path):
    recordings = odd_group(skeleton=odd_skeleton(proper=False))
    result = average_group(recordings, AveragingParameters(methods=("la-rot", "na-rot")), group_path="odd")
    assert [j.name for j in result.per_channel_joints] == ["Two", "One"]
    for path in export_templates(result, tmp_path):
        back = read_bvh(path)
        method = path.stem.removeprefix("template_").replace("_", "-")
        np.testing.assert_allclose(back.motion, result.template(method).motion, atol=1e-6)
        write_bvh(back, tmp_path / "again.bvh")
