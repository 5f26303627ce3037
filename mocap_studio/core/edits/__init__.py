"""Edits of a group's templates and flags: one type per kind, one list per group (``base.py``)."""

from __future__ import annotations

from .base import EDIT_KINDS, Edit, EditHistory, EditRecord, apply_edit, apply_edits, edit_from_json, edit_kind
from .exclude import ExcludeRecordingEdit, excluded_recordings
from .flag import FlagEdit, flag_choice_in
from .lcac import LcacEdit, companion_candidates, default_companion
from .resolved import ResolveFlagEdit, resolution_of
from .rotation_joint import RotationJointEdit

__all__ = [
    "EDIT_KINDS",
    "Edit",
    "EditHistory",
    "EditRecord",
    "ExcludeRecordingEdit",
    "FlagEdit",
    "LcacEdit",
    "ResolveFlagEdit",
    "RotationJointEdit",
    "apply_edit",
    "apply_edits",
    "companion_candidates",
    "default_companion",
    "edit_from_json",
    "edit_kind",
    "excluded_recordings",
    "flag_choice_in",
    "resolution_of",
]
