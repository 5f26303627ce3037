"""Editing the body roles of a training set's skeleton, Qt-free (the GUI's roles editor shows it).

The editor starts from what a run would use: the built-in naming that fits the skeleton best,
with the user's roles file (if one is given) over it. The user names a role's joint from the
skeleton's joints; what is saved is only what differs from the built-in naming, so the file
stays small and still fits a training set whose producers name the other roles differently.
Every change is checked as a run would check it (:func:`.roles.resolve_roles`: the joints
exist, a knee hangs below its hip), and the problem is said, not raised.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..core.bvh import read_bvh
from ..core.errors import MocapInputError
from ..core.skeleton import Skeleton
from .roles import ROLES, RoleMap, RoleOverrides, read_roles_file, resolve_roles, write_roles_file

FIRST_FILES_TRIED = 20  # unreadable files before the training folder is said to have no skeleton


def training_skeleton(root) -> tuple[Skeleton, Path]:
    """The skeleton of the first readable recording under ``root`` (in name order) and its file."""
    root = Path(root)
    if not root.is_dir():
        raise MocapInputError("no such folder", root)
    files = sorted(root.rglob("*.bvh"))
    for file in files[:FIRST_FILES_TRIED]:
        try:
            return read_bvh(file).skeleton, file
        except MocapInputError:
            continue
    raise MocapInputError(f"no readable BVH recording among the first {FIRST_FILES_TRIED} files", root)


@dataclass
class RoleEditing:
    skeleton: Skeleton
    source: Path  # the recording the skeleton was read from
    chosen: dict[str, str] = field(default_factory=dict)  # role -> joint the user named
    builtin: RoleMap = field(init=False)

    def __post_init__(self):
        self.builtin = resolve_roles(self.skeleton, None, self.source)

    @classmethod
    def of_training_set(cls, root, roles_file: str | None = None) -> RoleEditing:
        """The first skeleton of ``root`` with the roles ``roles_file`` names for it."""
        skeleton, source = training_skeleton(root)
        editing = cls(skeleton, source)
        if roles_file:
            resolved = resolve_roles(skeleton, read_roles_file(roles_file), source)
            editing.chosen = {r: j for r, j in resolved.joints.items() if editing.builtin.joints.get(r) != j}
        return editing

    @property
    def joints(self) -> tuple[str, ...]:
        return tuple(self.skeleton.joint_names)

    def joint(self, role: str) -> str | None:
        return self.chosen.get(role, self.builtin.joints.get(role))

    def is_chosen(self, role: str) -> bool:
        return role in self.chosen

    def assign(self, role: str, joint: str | None) -> None:
        """The user's joint for ``role``; None, or the built-in naming's own joint, undoes a choice."""
        if role not in ROLES:
            raise ValueError(f"unknown role {role!r}")
        if joint is not None and joint not in self.joints:
            raise ValueError(f"no joint {joint!r} in this skeleton")
        if joint is None or joint == self.builtin.joints.get(role):
            self.chosen.pop(role, None)
        else:
            self.chosen[role] = joint

    def reset(self) -> None:
        self.chosen.clear()

    def overrides(self) -> RoleOverrides:
        return RoleOverrides({role: (joint,) for role, joint in self.chosen.items()})

    def resolved(self) -> RoleMap:
        """The roles a run would use (raises MocapInputError when the choices do not fit)."""
        return resolve_roles(self.skeleton, self.overrides(), self.source)

    def problem(self) -> str | None:
        try:
            self.resolved()
        except MocapInputError as exc:
            return exc.message
        return None

    def rows(self) -> list[tuple[str, str | None, str]]:
        """(role, its joint or None, "yours" | "built-in" | "missing"), in the order of ROLES."""
        out = []
        for role in ROLES:
            joint = self.joint(role)
            out.append((role, joint, "yours" if self.is_chosen(role) else "built-in" if joint else "missing"))
        return out

    def save(self, path) -> Path:
        """Write the choices as a roles file (atomically); refused while they do not fit."""
        problem = self.problem()
        if problem:
            raise MocapInputError(f"the roles do not fit the skeleton: {problem}", path)
        write_roles_file(path, self.overrides())
        return Path(path)
