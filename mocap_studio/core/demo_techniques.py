"""The demo dataset's techniques: the suit's skeleton, the fighting guard and the key poses of
every technique, with the Euler-branch flips the suit's solver makes near gimbal lock.

``demo_data`` turns these into recordings and ground truth; keeping the choreography apart keeps
the generator readable and the key poses easy to edit.
"""

from __future__ import annotations

from dataclasses import dataclass

from .skeleton import Joint, Skeleton

ROTATION_ORDER = ("Rz", "Ry", "Rx")  # Zrotation Yrotation Xrotation, as the suit writes them

# The suit's hierarchy as in the real recordings (shorin_ryu): name, parent, offset, End Sites.
# Joint frames are Z-up; Hips.Rx ≈ −90 stands the body up in the world's Y-up frame, facing +Z.
SUIT_HIERARCHY = (
    ("Hips", None, (0.0, 0.0, 0.0), ()),
    ("LeftThigh", "Hips", (8.409438, 0.0, -5.917753), ()),
    ("LeftLeg", "LeftThigh", (0.0, 0.0, -42.358652), ()),
    ("LeftFoot", "LeftLeg", (0.0, 0.0, -39.357303), ()),
    ("RightThigh", "Hips", (-8.409438, 0.0, -5.917753), ()),
    ("RightLeg", "RightThigh", (0.0, 0.0, -42.358652), ()),
    ("RightFoot", "RightLeg", (0.0, 0.0, -39.357303), ()),
    ("SpineLow", "Hips", (0.0, 0.0, 4.719101), ()),
    ("SpineMid", "SpineLow", (0.0, 0.0, 12.899191), ()),
    ("Chest", "SpineMid", (0.0, 0.0, 12.899191), ()),
    ("LeftShoulder", "Chest", (7.550562, 1.41573, 9.438202), ()),
    ("LeftArm", "LeftShoulder", (9.155056, 0.0, 4.247191), ()),
    ("LeftForearm", "LeftArm", (0.0, 0.0, 25.771955), ()),
    ("LeftHand", "LeftForearm", (0.0, 0.0, 25.197169), ()),
    ("RightShoulder", "Chest", (-7.550562, 1.41573, 9.438202), ()),
    ("RightArm", "RightShoulder", (-9.155056, 0.0, 4.247191), ()),
    ("RightForearm", "RightArm", (0.0, 0.0, -25.771955), ()),
    ("RightHand", "RightForearm", (0.0, 0.0, -25.197169), ()),
    ("Neck", "Chest", (0.0, 0.0, 15.101124), ()),
    ("Head", "Neck", (0.0, 0.0, 11.325843), ((0.0, 0.0, 14.157303),)),
)


def suit_skeleton() -> Skeleton:
    names = [name for name, *_ in SUIT_HIERARCHY]
    joints = []
    for name, parent, offset, end_sites in SUIT_HIERARCHY:
        channels = ("Dx", "Dy", "Dz") + ROTATION_ORDER if parent is None else ROTATION_ORDER
        joints.append(
            Joint(
                name=name,
                parent=-1 if parent is None else names.index(parent),
                offset=offset,
                channels=channels,
                end_sites=end_sites,
            )
        )
    return Skeleton(tuple(joints))


# Fighting guard (kamae), the pose every technique starts from. Angles in degrees; a channel not
# listed is 0. Left upper arm: at 0 it points up (its child offsets are +Z), so ~135 about X
# brings it forward and down; the right arm hangs at 0, so −45 does the same.
GUARD = {
    "Hips.Rx": -88.0,
    "LeftThigh.Rz": 8.0,
    "LeftThigh.Ry": -6.0,
    "LeftThigh.Rx": -8.0,
    "LeftLeg.Rx": 12.0,
    "RightThigh.Rz": -8.0,
    "RightThigh.Ry": 6.0,
    "RightThigh.Rx": -4.0,
    "RightLeg.Rx": 10.0,
    "LeftFoot.Rx": -4.0,
    "RightFoot.Rx": -4.0,
    "SpineLow.Rx": 2.0,
    "SpineMid.Rx": 1.5,
    "Chest.Rx": 1.0,
    "LeftShoulder.Rz": -6.0,
    "LeftShoulder.Ry": 4.0,
    "LeftArm.Rz": 10.0,
    "LeftArm.Ry": -20.0,
    "LeftArm.Rx": 140.0,
    "LeftForearm.Rz": 20.0,
    "LeftForearm.Rx": -95.0,
    "LeftHand.Rz": 10.0,
    "RightShoulder.Rz": 6.0,
    "RightShoulder.Ry": -4.0,
    "RightArm.Rz": -10.0,
    "RightArm.Ry": 20.0,
    "RightArm.Rx": -40.0,
    "RightForearm.Rz": -20.0,
    "RightForearm.Rx": -95.0,
    "RightHand.Rz": -10.0,
    "Neck.Rx": -2.0,
    "Head.Rx": -3.0,
}


@dataclass(frozen=True)
class GimbalFlip:
    """The suit's solver switches Euler branch while |joint.Ry| stays beyond ``threshold``."""

    joint: str
    threshold: float
    recordings: tuple[int, int] = (3, 4)  # how many of the ten repetitions flip (reference never)


@dataclass(frozen=True)
class TechniqueError:
    """A coaching error made on purpose in a few repetitions: the truth per-repetition feedback
    must find. Both kinds act over the stretch u ∈ ``stretch`` of the canonical motion with a
    sin² profile (0 at its ends, ``amount`` at its middle, smooth):

    - ``bend``: ``amount`` degrees added to ``channel`` (one joint's) — the joint bent further;
    - ``late``: every rotation channel of ``joint`` follows the repetition's own motion up to
      ``amount`` seconds late (on the repetition's time axis), the rest of the body on time.

    ``words``: what a coach would say of it (the direction of a bend, in the body's frame)."""

    kind: str  # "bend" | "late"
    joint: str
    amount: float  # degrees (bend) or seconds (late), at the middle of the stretch
    stretch: tuple[float, float]
    recordings: tuple[int, ...]  # never 0, the reference
    words: str
    channel: str | None = None  # the bent channel


@dataclass(frozen=True)
class Technique:
    path: str
    name: str
    nominal_frames: int
    keys: tuple[tuple[float, dict], ...]  # (u in [0, 1], channels that change at this key)
    facing_back: bool = False
    flip: GimbalFlip | None = None
    errors: tuple[TechniqueError, ...] = ()


TECHNIQUES = (
    Technique(
        path="kicks/mae_geri_right",
        name="mae geri (front snap kick), right leg",
        nominal_frames=150,
        keys=(
            (0.0, {}),
            (0.12, {}),
            (
                0.30,
                {
                    "RightThigh.Rx": -95.0,
                    "RightThigh.Ry": 2.0,
                    "RightLeg.Rx": 118.0,
                    "RightFoot.Rx": 25.0,
                    "Hips.Rx": -84.0,
                    "LeftLeg.Rx": 18.0,
                    "Chest.Rx": -3.0,
                },
            ),
            (0.38, {"RightThigh.Rx": -98.0, "RightLeg.Rx": 8.0, "RightFoot.Rx": 35.0}),
            (0.46, {"RightThigh.Rx": -96.0, "RightLeg.Rx": 10.0}),
            (0.56, {"RightThigh.Rx": -92.0, "RightLeg.Rx": 115.0, "RightFoot.Rx": 20.0}),
            (
                0.80,
                {
                    "RightThigh.Rx": -4.0,
                    "RightThigh.Ry": 6.0,
                    "RightLeg.Rx": 10.0,
                    "RightFoot.Rx": -4.0,
                    "Hips.Rx": -88.0,
                    "LeftLeg.Rx": 12.0,
                    "Chest.Rx": 1.0,
                },
            ),
            (1.0, {}),
        ),
        # the classic front-kick fault: the upper body leans back as the leg goes up (SpineLow.Rx < 0
        # tips the spine backwards, −Z, in this skeleton); from the lower spine, so that it moves
        # most of the body and the repetition's 3D score shows it
        errors=(TechniqueError("bend", "SpineLow", -20.0, (0.2, 0.7), (3, 7), "further back", channel="SpineLow.Rx"),),
    ),
    Technique(
        path="punches/tsuki_right",
        name="choku tsuki (straight punch), right fist",
        nominal_frames=110,
        keys=(
            (
                0.0,
                {
                    "RightArm.Rx": 25.0,
                    "RightArm.Ry": 12.0,
                    "RightArm.Rz": 0.0,
                    "RightForearm.Rx": -100.0,
                    "RightForearm.Rz": 60.0,
                    "LeftArm.Rx": 92.0,
                    "LeftArm.Ry": 8.0,
                    "LeftArm.Rz": -12.0,
                    "LeftForearm.Rx": -5.0,
                    "LeftForearm.Rz": -40.0,
                },
            ),
            (0.18, {}),
            (
                0.40,
                {
                    "RightArm.Rx": -88.0,
                    "RightArm.Ry": -2.0,
                    "RightArm.Rz": 12.0,
                    "RightForearm.Rx": -4.0,
                    "RightForearm.Rz": -40.0,
                    "LeftArm.Rx": 205.0,
                    "LeftArm.Ry": -12.0,
                    "LeftArm.Rz": 0.0,
                    "LeftForearm.Rx": -100.0,
                    "LeftForearm.Rz": 60.0,
                    "Chest.Rz": 8.0,
                    "SpineMid.Rz": 5.0,
                    "Hips.Ry": 6.0,
                },
            ),
            (0.55, {}),
            (
                0.82,
                {
                    "RightArm.Rx": 25.0,
                    "RightArm.Ry": 12.0,
                    "RightArm.Rz": 0.0,
                    "RightForearm.Rx": -100.0,
                    "RightForearm.Rz": 60.0,
                    "LeftArm.Rx": 92.0,
                    "LeftArm.Ry": 8.0,
                    "LeftArm.Rz": -12.0,
                    "LeftForearm.Rx": -5.0,
                    "LeftForearm.Rz": -40.0,
                    "Chest.Rz": 0.0,
                    "SpineMid.Rz": 0.0,
                    "Hips.Ry": 0.0,
                },
            ),
            (1.0, {}),
        ),
        # the pulling hand (hikite) comes back late: the left elbow bends up to 0.1 s after the punch
        # has started, the rest of the body on time (a joint whose own motion the whole-body
        # alignment does not follow, so the lateness stays the elbow's)
        errors=(TechniqueError("late", "LeftForearm", 0.1, (0.1, 0.5), (6,), "later"),),
    ),
    Technique(
        path="blocks/gedan_barai_left",
        name="gedan barai (downward sweep), left arm",
        nominal_frames=120,
        keys=(
            (0.0, {}),
            (0.10, {}),
            (
                0.35,
                {
                    "LeftArm.Rx": 95.0,
                    "LeftArm.Ry": 0.0,
                    "LeftArm.Rz": -45.0,
                    "LeftForearm.Rx": -130.0,
                    "LeftForearm.Rz": 0.0,
                    "RightArm.Rx": -60.0,
                    "RightForearm.Rx": -10.0,
                    "Chest.Rz": -10.0,
                },
            ),
            (
                0.50,
                {
                    "LeftArm.Rx": 165.0,
                    "LeftArm.Ry": -30.0,
                    "LeftArm.Rz": 10.0,
                    "LeftForearm.Rx": -8.0,
                    "LeftForearm.Rz": -10.0,
                    "RightArm.Rx": 25.0,
                    "RightArm.Ry": 12.0,
                    "RightForearm.Rx": -100.0,
                    "Chest.Rz": 12.0,
                    "SpineMid.Rz": 6.0,
                },
            ),
            (0.70, {}),
            (
                0.92,
                {
                    "LeftArm.Rz": 10.0,
                    "LeftArm.Ry": -20.0,
                    "LeftArm.Rx": 140.0,
                    "LeftForearm.Rz": 20.0,
                    "LeftForearm.Rx": -95.0,
                    "RightArm.Rz": -10.0,
                    "RightArm.Ry": 20.0,
                    "RightArm.Rx": -40.0,
                    "RightForearm.Rx": -95.0,
                    "Chest.Rz": 0.0,
                    "SpineMid.Rz": 0.0,
                },
            ),
            (1.0, {}),
        ),
    ),
    Technique(
        path="stances/kiba_dachi",
        name="kiba dachi (horse stance), stepping down from a natural stance",
        nominal_frames=180,
        keys=(
            (0.0, {}),
            (0.15, {}),
            # the hips drop by as much as the bent, spread legs shorten: the feet stay on the floor
            (
                0.60,
                {
                    "Hips.Dy": 70.8,
                    "LeftThigh.Ry": -30.0,
                    "LeftThigh.Rx": -50.0,
                    "LeftThigh.Rz": 20.0,
                    "LeftLeg.Rx": 50.0,
                    "RightThigh.Ry": 30.0,
                    "RightThigh.Rx": -50.0,
                    "RightThigh.Rz": -20.0,
                    "RightLeg.Rx": 50.0,
                    "LeftFoot.Rx": -20.0,
                    "RightFoot.Rx": -20.0,
                },
            ),
            (1.0, {}),
        ),
    ),
    Technique(
        path="kicks/yoko_geri_left",
        name="yoko geri (side kick), left leg, performed facing the back of the room",
        nominal_frames=160,
        facing_back=True,
        flip=GimbalFlip(joint="LeftThigh", threshold=80.0),
        keys=(
            (0.0, {}),
            (0.10, {}),
            (
                0.26,
                {
                    "LeftThigh.Rx": -85.0,
                    "LeftThigh.Ry": -20.0,
                    "LeftThigh.Rz": 20.0,
                    "LeftLeg.Rx": 115.0,
                    "Hips.Rz": 3.0,
                    "Hips.Ry": -10.0,
                },
            ),
            # the thigh turns out first, then abducts into gimbal lock while the knee snaps straight
            (
                0.32,
                {
                    "LeftThigh.Rx": -32.0,
                    "LeftThigh.Ry": -62.0,
                    "LeftThigh.Rz": 34.0,
                    "LeftLeg.Rx": 60.0,
                    "Hips.Rz": -8.0,
                    "Hips.Ry": -30.0,
                },
            ),
            (
                0.37,
                {"LeftThigh.Ry": -86.0, "LeftLeg.Rx": 6.0, "Hips.Rz": -14.0, "Hips.Ry": -45.0, "RightThigh.Ry": 12.0},
            ),
            (
                0.68,
                {
                    "LeftThigh.Rx": -28.0,
                    "LeftThigh.Ry": -88.0,
                    "LeftThigh.Rz": 36.0,
                    "LeftLeg.Rx": 8.0,
                    "Hips.Rz": -12.0,
                    "Hips.Ry": -42.0,
                },
            ),
            (
                0.78,
                {
                    "LeftThigh.Rx": -80.0,
                    "LeftThigh.Ry": -25.0,
                    "LeftThigh.Rz": 20.0,
                    "LeftLeg.Rx": 110.0,
                    "Hips.Rz": 2.0,
                    "Hips.Ry": -10.0,
                    "RightThigh.Ry": 6.0,
                },
            ),
            (
                0.92,
                {
                    "LeftThigh.Rx": -8.0,
                    "LeftThigh.Ry": -6.0,
                    "LeftThigh.Rz": 8.0,
                    "LeftLeg.Rx": 12.0,
                    "Hips.Rz": 0.0,
                    "Hips.Ry": 0.0,
                },
            ),
            (1.0, {}),
        ),
    ),
    Technique(
        path="kicks/mawashi_geri_right",
        name="mawashi geri (roundhouse kick), right leg",
        nominal_frames=140,
        flip=GimbalFlip(joint="RightThigh", threshold=80.0),
        keys=(
            (0.0, {}),
            (0.12, {}),
            # the knee comes up sideways, the thigh turned in first; then the abduction reaches
            # gimbal lock (RightThigh.Ry ≈ 87) and stays there through the snap and the re-chamber
            (
                0.28,
                {
                    "RightThigh.Rz": -35.0,
                    "RightThigh.Ry": 60.0,
                    "RightThigh.Rx": -40.0,
                    "RightLeg.Rx": 120.0,
                    "RightFoot.Rx": 20.0,
                    "Hips.Ry": -30.0,
                    "Hips.Rz": -5.0,
                    "LeftThigh.Rz": 20.0,
                    "LeftLeg.Rx": 18.0,
                },
            ),
            (0.34, {"RightThigh.Ry": 86.0}),
            (
                0.42,
                {
                    "RightThigh.Ry": 87.0,
                    "RightLeg.Rx": 8.0,
                    "RightFoot.Rx": 35.0,
                    "Hips.Ry": -60.0,
                    "Hips.Rz": -12.0,
                    "LeftThigh.Rz": 35.0,
                    "Chest.Rz": 10.0,
                },
            ),
            (0.52, {"RightLeg.Rx": 12.0}),
            (
                0.60,
                {
                    "RightThigh.Ry": 86.0,
                    "RightLeg.Rx": 115.0,
                    "RightFoot.Rx": 20.0,
                    "Hips.Ry": -35.0,
                    "Hips.Rz": -5.0,
                    "LeftThigh.Rz": 20.0,
                    "Chest.Rz": 0.0,
                },
            ),
            (0.68, {"RightThigh.Ry": 55.0}),
            (
                0.86,
                {
                    "RightThigh.Rz": -8.0,
                    "RightThigh.Ry": 6.0,
                    "RightThigh.Rx": -4.0,
                    "RightLeg.Rx": 10.0,
                    "RightFoot.Rx": -4.0,
                    "Hips.Ry": 0.0,
                    "Hips.Rz": 0.0,
                    "LeftThigh.Rz": 8.0,
                    "LeftLeg.Rx": 12.0,
                },
            ),
            (1.0, {}),
        ),
    ),
)
