"""Body roles: which joint of a skeleton is the left knee, whatever the producer called it.

A role is a *point* of the body: the position forward kinematics gives a joint (docs/method.md §9). A BVH
joint sits where the bone it moves begins, so the point where the thigh starts is the suit's
``LeftThigh``, Bandai Namco's ``UpperLeg_L``, Mixamo's ``LeftUpLeg`` and an Xsens-like skeleton's
``LeftHip``: all four are the role ``left_hip``, and the paper's ThighL = LeftThigh − LeftLeg
is ``left_hip − left_knee`` in every one of them. Names that describe a bone and names that
describe a joint disagree exactly here (``LeftShoulder`` is the collar bone's joint in the suit
and Mixamo, the shoulder itself in a joint-named skeleton), which is why a skeleton is read with
one whole naming (a profile), not name by name.

The built-in profiles live in ``mocap_studio/resources/roles.json``; the one that resolves most
roles of a skeleton is used. A user's roles file (``--roles FILE``) names single roles and wins::

    {"roles": {"left_knee": "L_Knee", "chest": ["Spine3", "Spine2"]}}

Names match without case and without a namespace prefix (``mixamorig:``, ``Character1|``).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path

from ..core.atomic import atomic_write_text
from ..core.errors import MocapInputError
from ..core.skeleton import Skeleton

SIDES = ("left", "right")
LIMB_POINTS = ("hip", "knee", "ankle", "shoulder", "elbow", "wrist")
ROLES = ("hips", "chest", "neck", "head") + tuple(f"{s}_{p}" for s in SIDES for p in LIMB_POINTS)
# (upper, lower): the lower point must lie below the upper one in the hierarchy
CHAINS = (("hips", "chest"), ("chest", "neck"), ("neck", "head")) + tuple(
    pair
    for s in SIDES
    for pair in (
        ("hips", f"{s}_hip"),
        (f"{s}_hip", f"{s}_knee"),
        (f"{s}_knee", f"{s}_ankle"),
        ("chest", f"{s}_shoulder"),
        (f"{s}_shoulder", f"{s}_elbow"),
        (f"{s}_elbow", f"{s}_wrist"),
    )
)
FILE_FORMAT = "mocap-studio roles 1"


def normalised(name: str) -> str:
    """'mixamorig:LeftUpLeg' -> 'leftupleg': the part after any namespace, without case."""
    return re.split(r"[:|]", name)[-1].strip().lower()


@dataclass(frozen=True)
class Profile:
    """One producer's naming: each role to a joint name or a list of alternatives."""

    name: str
    producer: str
    roles: dict[str, tuple[str, ...]]

    def resolve(self, skeleton: Skeleton) -> dict[str, str]:
        """Role -> the skeleton's joint, for every role whose first present alternative exists."""
        joints = _joints_by_normalised_name(skeleton)
        out = {}
        for role, alternatives in self.roles.items():
            for alternative in alternatives:
                if normalised(alternative) in joints:
                    out[role] = joints[normalised(alternative)]
                    break
        return out


def _joints_by_normalised_name(skeleton: Skeleton) -> dict[str, str]:
    out: dict[str, str] = {}
    for name in skeleton.joint_names:
        out.setdefault(normalised(name), name)  # an exact duplicate after normalising: the first
    return out


def _alternatives(value, where: str, file=None, line=None) -> tuple[str, ...]:
    values = [value] if isinstance(value, str) else value
    if not isinstance(values, list) or not values or not all(isinstance(v, str) and v.strip() for v in values):
        raise MocapInputError(f"{where}: a role's value must be a joint name or a list of joint names", file, line)
    return tuple(v.strip() for v in values)


def _check_role_names(names, file=None, text: str | None = None) -> None:
    for role in names:
        if role not in ROLES:
            raise MocapInputError(
                f"unknown role {role!r}; the roles are {', '.join(ROLES)}", file, _line_of(text, role)
            )


def _line_of(text: str | None, key: str) -> int | None:
    """The line where ``"key"`` first appears in a JSON text (for error messages)."""
    if text is None:
        return None
    for number, line in enumerate(text.splitlines(), 1):
        if f'"{key}"' in line:
            return number
    return None


@lru_cache(maxsize=1)
def builtin_profiles() -> tuple[Profile, ...]:
    text = resources.files("mocap_studio").joinpath("resources/roles.json").read_text(encoding="utf-8")
    data = json.loads(text)
    profiles = []
    for entry in data["profiles"]:
        _check_role_names(entry["roles"], "roles.json", text)
        roles = {role: _alternatives(value, f"profile {entry['name']}") for role, value in entry["roles"].items()}
        profiles.append(Profile(entry["name"], entry.get("producer", ""), roles))
    return tuple(profiles)


@dataclass(frozen=True)
class RoleOverrides:
    """A user's roles file: single roles named by hand, read and written as JSON."""

    roles: dict[str, tuple[str, ...]] = field(default_factory=dict)
    source: str | None = None  # the file it came from
    lines: dict[str, int] = field(default_factory=dict)  # role -> line in that file

    def to_json(self) -> dict:
        return {
            "format": FILE_FORMAT,
            "roles": {r: (v[0] if len(v) == 1 else list(v)) for r, v in self.roles.items()},
        }


def read_roles_file(path: str | Path) -> RoleOverrides:
    """A roles file: ``{"roles": {role: joint or [joints]}}``; errors name the file and line."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise MocapInputError(f"cannot read the roles file: {exc.strerror or exc}", path) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise MocapInputError(f"not valid JSON: {exc.msg} (column {exc.colno})", path, exc.lineno) from None
    if not isinstance(data, dict) or not isinstance(data.get("roles"), dict):
        raise MocapInputError('a roles file holds {"roles": {"left_knee": "JointName", ...}}', path, 1)
    _check_role_names(data["roles"], path, text)
    roles, lines = {}, {}
    for role, value in data["roles"].items():
        lines[role] = _line_of(text, role)
        roles[role] = _alternatives(value, f"role {role}", path, lines[role])
    return RoleOverrides(roles, str(path), lines)


def write_roles_file(path: str | Path, overrides: RoleOverrides | dict) -> None:
    """Save a role mapping (the GUI's editor writes through this), atomically."""
    if isinstance(overrides, dict):
        _check_role_names(overrides)
        overrides = RoleOverrides({r: _alternatives(v, f"role {r}") for r, v in overrides.items()})
    atomic_write_text(path, json.dumps(overrides.to_json(), indent=2) + "\n")


@dataclass(frozen=True)
class RoleMap:
    """The roles of one skeleton: role -> joint name, and how they were found."""

    joints: dict[str, str]
    naming: str  # the profile used, plus the roles file when one named roles
    joint_names: tuple[str, ...]  # the skeleton's joints, for error messages

    def missing(self, roles) -> list[str]:
        return [r for r in roles if r not in self.joints]

    def require(self, roles, purpose: str, source=None) -> None:
        """Raise one error naming the roles that ``purpose`` needs and this skeleton lacks."""
        missing = self.missing(roles)
        if missing:
            raise MocapInputError(
                f"{purpose} need the roles {', '.join(roles)}; this skeleton (read as {self.naming}) lacks "
                f"{', '.join(missing)}; its joints are {', '.join(self.joint_names)}; name the missing roles "
                f"in a roles file (--roles FILE)",
                source,
            )

    def key(self, roles) -> tuple[str, ...]:
        """The joints that play ``roles``: two skeletons with equal keys give comparable features."""
        return tuple(self.joints[r] for r in roles)

    def restricted_to(self, skeleton: Skeleton) -> RoleMap:
        """The same roles on a reduced copy of the skeleton (the joints it kept)."""
        names = set(skeleton.joint_names)
        return RoleMap({r: j for r, j in self.joints.items() if j in names}, self.naming, tuple(skeleton.joint_names))

    def to_json(self) -> dict:
        return {"naming": self.naming, "roles": dict(self.joints)}


def detect_profile(skeleton: Skeleton) -> tuple[Profile, dict[str, str]]:
    """The built-in naming that resolves most roles (the first one listed on a tie)."""
    best, best_roles = None, {}
    for profile in builtin_profiles():
        found = profile.resolve(skeleton)
        if best is None or len(found) > len(best_roles):
            best, best_roles = profile, found
    return best, best_roles


def resolve_roles(skeleton: Skeleton, overrides: RoleOverrides | None = None, source=None) -> RoleMap:
    """Roles of ``skeleton``: the best built-in naming, then the user's roles file over it.

    A role the file names must exist in the skeleton (else an error naming file, line and the
    skeleton's joints); every resolved pair of :data:`CHAINS` must sit one below the other.
    """
    profile, joints = detect_profile(skeleton)
    naming = f"{profile.name!r} naming"
    if overrides is not None and overrides.roles:
        by_name = _joints_by_normalised_name(skeleton)
        for role, alternatives in overrides.roles.items():
            found = next((by_name[normalised(a)] for a in alternatives if normalised(a) in by_name), None)
            if found is None:
                raise MocapInputError(
                    f"role {role}: no joint {' or '.join(alternatives)} in {source or 'this skeleton'}; "
                    f"its joints are {', '.join(skeleton.joint_names)}",
                    overrides.source,
                    overrides.lines.get(role),
                )
            joints[role] = found
        naming += f" and {overrides.source or 'the given roles'}"
    role_map = RoleMap(joints, naming, tuple(skeleton.joint_names))
    _check_chains(skeleton, role_map, source)
    return role_map


def _check_chains(skeleton: Skeleton, role_map: RoleMap, source) -> None:
    for upper, lower in CHAINS:
        if upper not in role_map.joints or lower not in role_map.joints:
            continue
        a, b = role_map.joints[upper], role_map.joints[lower]
        if a == b or not is_ancestor(skeleton, a, b):
            raise MocapInputError(
                f"role {lower} ({b}) must lie below role {upper} ({a}) in the skeleton (read as {role_map.naming}); "
                f"name them in a roles file (--roles FILE)",
                source,
            )


def is_ancestor(skeleton: Skeleton, ancestor: str, joint: str) -> bool:
    target = skeleton.joint_index(ancestor)
    i = skeleton.joints[skeleton.joint_index(joint)].parent
    while i >= 0:
        if i == target:
            return True
        i = skeleton.joints[i].parent
    return False
