"""Edits of a group's templates, flags and input (recordings left out, a take's cuts): one type per
kind, one list per group (``base.py``)."""

from __future__ import annotations

from .base import EDIT_KINDS, Edit, EditHistory, EditRecord, apply_edit, apply_edits, edit_from_json, edit_kind
from .exclude import ExcludeRecordingEdit, excluded_recordings
from .flag import FlagEdit, flag_choice_in
from .lcac import LcacEdit, companion_candidates, default_companion
from .resolved import ResolveFlagEdit, resolution_of
from .rotation_joint import RotationJointEdit
from .take_cuts import (
    DropRepetitionEdit,
    MergeRepetitionsEdit,
    MoveCutEdit,
    SplitRepetitionEdit,
    TakeCutEdit,
    cuts_after,
)

__all__ = [
    "EDIT_KINDS",
    "DropRepetitionEdit",
    "Edit",
    "EditHistory",
    "EditRecord",
    "ExcludeRecordingEdit",
    "FlagEdit",
    "LcacEdit",
    "MergeRepetitionsEdit",
    "MoveCutEdit",
    "ResolveFlagEdit",
    "RotationJointEdit",
    "SplitRepetitionEdit",
    "TakeCutEdit",
    "apply_edit",
    "apply_edits",
    "companion_candidates",
    "cuts_after",
    "default_companion",
    "edit_from_json",
    "edit_kind",
    "excluded_recordings",
    "flag_choice_in",
    "resolution_of",
]
