"""Averaged results kept on disk beside the session, so a reopened dataset shows every group's
state, flags, edits, plots and metrics at once, without averaging again.

One file per group, parameter set and pre-averaging edits (a recording left out): a NumPy
``.npz`` whose ``meta`` member is the JSON description (format version, group, parameters, the
edits that change the input, each recording's content hash with its size and time, the
flags, names, channels, ...) and whose other members are the arrays of the result as averaged
(the corrected and rescaled stages, the templates, the LA variance, the metrics, the base motion
of the templates). The raw stage and the resampled sources are not stored: they are the
recordings themselves, resampled as the engine does. The expert's edits are not stored either:
they are the session's, and are replayed on the loaded result as on a fresh one.

An entry is used only when everything it was computed from is still what it was: the format
version and the program version, the parameters, the edits that change the input, the names of
the recordings and of the files left out, and the content of every recording: the SHA-256 of
the bytes the reader parsed (hashed once, as the file is read), so a file whose time changed but
whose content is the same still matches, and a file changed under the same size and time (a
copy tool that keeps times, a restored backup) never gets the old result. Anything
else, a damaged or foreign file included, is ignored (and replaced at the next averaging);
the cache is never needed and never fatal. Files are written atomically (``core/atomic.py``);
a group keeps its most recent few entries.
"""

from __future__ import annotations

import hashlib
import io
import json
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import __version__
from ..core.atomic import atomic_write_bytes
from ..core.content_hash import recording_sha256
from ..core.edits import edit_from_json
from ..core.engine import measure_3d
from ..core.group_input import GroupInput
from ..core.parameters import AveragingParameters
from ..core.pose_inputs import pose_inputs
from ..core.preprocessing import ChannelStages, resample_motion
from ..core.recording import Recording
from ..core.results import ChannelMetrics, Flag, GroupResult
from .session_places import config_session_path, dataset_session_path, folder_is_writable

# 2: the rotation-space templates and their details (3D measures computed on loading);
# 3: the recordings known by the SHA-256 of the bytes averaged (size and time no longer decide)
CACHE_VERSION = 3
ENTRIES_PER_GROUP = 4  # parameter sets / exclusions remembered per group
_META = "meta"


def cache_folder_for(session_path: Path) -> Path:
    """``<session name>-results`` beside the session file (hidden beside a dataset, as the session is)."""
    return session_path.with_name(session_path.stem + "-results")


def session_cache_folder(session) -> Path:
    """Beside the session's file: where it was read from or saved, else where it will be saved
    (beside the dataset, or in the config folder when the dataset's folder is read-only)."""
    if session.path is not None:
        return cache_folder_for(Path(session.path))
    root = Path(session.dataset)
    return cache_folder_for(dataset_session_path(root) if folder_is_writable(root) else config_session_path(root))


def _digest(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8", "surrogateescape")).hexdigest()[:24]


@dataclass(frozen=True)
class RecordingStamp:
    """A recording as an entry was averaged from: the content hash decides; size and time are
    kept beside it for a reader of the file."""

    name: str
    size: int
    mtime_ns: int
    sha256: str

    @classmethod
    def of(cls, name: str, recording: Recording) -> RecordingStamp:
        status = Path(recording.source).stat()
        return cls(name, status.st_size, status.st_mtime_ns, recording_sha256(recording))

    def matches(self, recording: Recording) -> bool:
        try:
            return recording_sha256(recording) == self.sha256
        except OSError:
            return False


def identity(group_input: GroupInput, parameters: AveragingParameters, edits) -> dict:
    """What an entry is looked up by (its file name is a hash of it)."""
    return {
        "version": CACHE_VERSION,
        "program": __version__,
        "group": group_input.path,
        "parameters": parameters.to_json(),
        "input_edits": [e.to_json() for e in edits if e.acts_before_averaging],
        "recordings": list(group_input.names),
        "left_out": [[left.name, left.reason] for left in group_input.left_out],
    }


class ResultCache:
    """The cache of one session; ``folder`` is asked for on every use, because the session's
    place can change (saved elsewhere, or moved to the config folder when the dataset turns read-only)."""

    def __init__(self, folder):
        self._folder = folder if callable(folder) else (lambda: Path(folder))

    @property
    def folder(self) -> Path:
        return self._folder()

    def _path(self, ident: dict) -> Path:
        group = _digest(ident["group"])
        return self.folder / f"{group}-{_digest(json.dumps(ident, sort_keys=True))}.npz"

    # ----------------------------------------------------------------- write
    def store(self, group_input: GroupInput, parameters: AveragingParameters, edits, result: GroupResult) -> Path:
        """Write the result as averaged (OSError when the folder cannot be written)."""
        ident = identity(group_input, parameters, edits)
        stamps = [
            RecordingStamp.of(n, r) for n, r in zip(group_input.names, group_input.recordings) if r.source is not None
        ]
        arrays = _result_arrays(result)
        meta = {**ident, "stamps": [vars(s) for s in stamps], **_result_meta(result)}
        arrays[_META] = np.frombuffer(json.dumps(meta, default=_plain).encode("utf-8"), dtype=np.uint8)
        buffer = io.BytesIO()
        np.savez_compressed(buffer, **arrays)
        path = self._path(ident)
        atomic_write_bytes(path, buffer.getvalue())
        self._prune(path)
        return path

    def _prune(self, kept: Path) -> None:
        prefix = kept.name.split("-", 1)[0] + "-"
        entries = sorted(self.folder.glob(prefix + "*.npz"), key=lambda p: p.stat().st_mtime_ns, reverse=True)
        for old in entries[ENTRIES_PER_GROUP:]:
            if old != kept:
                old.unlink(missing_ok=True)

    # ----------------------------------------------------------------- read
    def load(self, group_input: GroupInput, parameters: AveragingParameters, edits) -> GroupResult | None:
        """The result as averaged for exactly this input, parameters and input edits, or None."""
        ident = identity(group_input, parameters, edits)
        path = self._path(ident)
        if not path.is_file():
            return None
        try:
            with np.load(path, allow_pickle=False) as stored:
                meta = json.loads(bytes(stored[_META]).decode("utf-8"))
                if any(meta.get(k) != v for k, v in ident.items()) or not _recordings_unchanged(meta, group_input):
                    return None
                arrays = {name: stored[name] for name in stored.files if name != _META}  # each member read once
                return _rebuild(meta, arrays, group_input, parameters, edits)
        except (OSError, ValueError, KeyError, TypeError, IndexError, zipfile.BadZipFile, EOFError):
            return None  # damaged, truncated or foreign: averaged again when asked


def _plain(value):
    """numpy's scalars as Python numbers in the JSON; anything else is refused (TypeError)."""
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not kept in the result cache")


def _recordings_unchanged(meta: dict, group_input: GroupInput) -> bool:
    stamps = {s["name"]: RecordingStamp(**s) for s in meta["stamps"]}
    for name, recording in zip(group_input.names, group_input.recordings):
        stamp = stamps.get(name)
        if recording.source is None or stamp is None or not stamp.matches(recording):
            return False
    return True


# ---------------------------------------------------------------------- result <-> arrays and JSON
def _result_arrays(result: GroupResult) -> dict[str, np.ndarray]:
    channels = result.channels
    arrays = {
        "corrected": np.stack([result.stages[c].corrected for c in channels]),
        "rescaled": np.stack([result.stages[c].rescaled for c in channels]),
        "base_motion": np.asarray(result.base_motion),
    }
    for method in result.unedited_curves:
        metrics = [result.unedited_metrics[method][c] for c in channels]
        arrays[f"curve.{method}"] = np.stack([result.unedited_curves[method][c] for c in channels])
        arrays[f"rmsd.{method}"] = np.array([m.rmsd for m in metrics])
        arrays[f"dtwn.{method}"] = np.array([m.dtwn for m in metrics])
        arrays[f"rmsd_per.{method}"] = np.stack([m.rmsd_per_recording for m in metrics])
        arrays[f"dtwn_per.{method}"] = np.stack([m.dtwn_per_recording for m in metrics])
    for method, by_channel in result.variances.items():
        arrays[f"variance.{method}"] = np.stack([by_channel[c] for c in channels if c in by_channel])
    for method, motion in result.rotation_motion.items():
        arrays[f"rotation_motion.{method}"] = np.asarray(motion)
    return arrays


def _result_meta(result: GroupResult) -> dict:
    return {
        "recording_names": list(result.recording_names),
        "frame_time": result.frame_time,
        "frames": result.frames,
        "channels": list(result.channels),
        "methods": list(result.unedited_curves),
        "rotation_methods": list(result.rotation_motion),
        "variance_channels": {m: [c for c in result.channels if c in v] for m, v in result.variances.items()},
        "flags": [
            {
                "channel": f.channel,
                "kind": f.kind,
                "reason": f.reason,
                "recordings": list(f.recordings),
                "method": f.method,
            }
            for f in result.flags
        ],
        "automatic_edits": [e.to_json() for e in result.automatic_edits],
        "method_details": result.method_details,  # plain numbers and flags (json.dumps refuses anything else)
        "timings": dict(result.timings),
    }


def _rebuild(meta: dict, stored, group_input: GroupInput, parameters: AveragingParameters, edits) -> GroupResult:
    for edit in edits:  # the recordings left out by the expert, as the engine leaves them out
        if edit.acts_before_averaging:
            group_input = edit.apply_to_input(group_input)
    if list(group_input.names) != meta["recording_names"]:
        raise ValueError("the recordings differ from the cached result's")
    frames, channels = int(meta["frames"]), list(meta["channels"])
    sources = [r.with_motion(resample_motion(r.motion, frames)) for r in group_input.recordings]
    skeleton = group_input.recordings[0].skeleton
    corrected, rescaled = stored["corrected"], stored["rescaled"]
    stages = {}
    for i, channel in enumerate(channels):
        raw = np.stack([s.motion[:, skeleton.channel_index(channel)] for s in sources])
        stages[channel] = ChannelStages(raw, corrected[i], rescaled[i])
    curves, metrics = {}, {}
    for method in meta["methods"]:
        curves[method] = {c: stored[f"curve.{method}"][i] for i, c in enumerate(channels)}
        metrics[method] = {
            c: ChannelMetrics(
                float(stored[f"rmsd.{method}"][i]),
                float(stored[f"dtwn.{method}"][i]),
                stored[f"rmsd_per.{method}"][i],
                stored[f"dtwn_per.{method}"][i],
            )
            for i, c in enumerate(channels)
        }
    variances = {m: dict(zip(names, stored[f"variance.{m}"])) for m, names in meta["variance_channels"].items()}
    flags = [Flag(f["channel"], f["kind"], f["reason"], tuple(f["recordings"]), f["method"]) for f in meta["flags"]]
    result = GroupResult(
        group_path=group_input.path,
        parameters=parameters,
        recording_names=list(group_input.names),
        frame_time=float(meta["frame_time"]),
        frames=frames,
        channels=channels,
        stages=stages,
        sources=sources,
        unedited_curves=curves,
        unedited_metrics=metrics,
        variances=variances,
        flags=flags,
        automatic_edits=tuple(edit_from_json(e) for e in meta["automatic_edits"]),
        warnings=group_input.warnings(),
        timings=dict(meta["timings"]),
        skeleton_template=group_input.recordings[0],
        base_motion=np.asarray(stored["base_motion"]),
        poses=pose_inputs(group_input.recordings, frames, parameters.reference),
        rotation_motion={m: stored[f"rotation_motion.{m}"] for m in meta["rotation_methods"]},
        method_details=meta["method_details"],
    )
    # the 3D measures are computed again from what is stored (tens of ms), as the engine computes them
    result.unedited_pose_errors, result.medoid_errors = measure_3d(result)
    result.reset_to_unedited()
    return result
