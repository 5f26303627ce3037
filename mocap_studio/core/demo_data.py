"""The synthetic demo dataset: karate techniques on the suit's skeleton, with their ground truth.

Every technique group is one canonical motion (key poses joined by monotone cubic interpolation)
performed ten times. A repetition is the canonical motion under a smooth nonlinear monotone time
warp, lasting within ±15 % of the nominal duration, with small per-channel offsets and sensor
noise. ``manifest.json`` keeps the truth: the canonical curve of every rotation channel sampled at
the group's common length, and the channel groups where the paper's angle correction was made to
fail on purpose.

Two things make the files behave like the suit's:

* The angles are written wrapped into [−180, 180), so a channel that moves through ±180 jumps by
  about 360 in the file. The side kick is performed facing the back of the room. In this skeleton
  the vertical axis is Hips.Ry's (Hips.Rx ≈ −90 stands the Z-up body up in the Y-up world), and a
  heading of 180° written with |Hips.Ry| < 90, as the suit's solver does, puts the half turn into
  Hips.Rz = 180 + lateral lean and Hips.Rx ≈ +92: Hips.Rz crosses ±180 in every repetition. The
  punch's pulling arm (LeftArm.Rx, 92 → 205) wraps too. Alg. 2 and 3 (docs/method.md §3) repair both.
* Near gimbal lock (the middle angle of Zrotation·Yrotation·Xrotation close to ±90) an inertial
  suit's solver may switch to the other Euler branch: the same rotation written as
  (z+180, 180−y, x+180). In the side kick and in the roundhouse kick the thigh abducts to about
  87°, and in a minority of the repetitions (3 or 4 of 10, never the reference sample0) the
  solver flips for as long as the thigh stays past 80°. The outer and inner
  angles jump by 180, which Alg. 2 (a jump counts only from beyond +τc to beyond −τc) and Alg. 3
  (only differences beyond τr = 300) leave alone, so LA averages two branches, while the circular
  mean of sin/cos (what LCAC relies on) still recovers the majority branch.

Beside the groups, ``takes/<group>.take.bvh`` is each technique's ten repetitions as one continuous
take, the way a coach records a set: half a second of guard, then every repetition's own frames
(the group's files, frame for frame) with a short rest in guard between two (the last pose held,
then a smooth move into the next first pose: ``takes.joining.join_with_blends``), and half a
second of guard at the end. The manifest's ``takes`` give each repetition's first and last frame
(the group's file) and the frames where it moves: a cutter's boundary between two repetitions
belongs in the rest between one's movement and the next one's. The ``.take.bvh`` suffix keeps a take out of every group
(``dataset.TAKE_SUFFIX``).

A few repetitions also hold a known coaching error (``demo_techniques.TechniqueError``): in
the front kick two repetitions lean the spine 20° further back during the kick, in the punch
one pulls the other hand back with the elbow up to 0.1 s late (which the outlier rule of
flagging rightly flags on that elbow's channels, naming that repetition). The manifest's ``technique_errors`` says
which joint, how much and over which frames of which files: the truth the per-repetition
feedback is tested against. Its ``truth`` stays the technique done right (the canonical
motion), which the templates of those two groups therefore miss by a tenth or a fifth of the
error over its stretch.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.interpolate import PchipInterpolator

from .angles import wrap
from .bvh import format_bvh
from .dataset import TAKE_SUFFIX
from .demo_techniques import GUARD, ROTATION_ORDER, TECHNIQUES, Technique, TechniqueError, suit_skeleton
from .errors import MocapInputError
from .recording import Recording
from .skeleton import Skeleton
from .takes.joining import join_with_blends

DEMO_VERSION = 3  # 2: technique errors in a few repetitions; 3: the late joint is the punch's elbow
GENERATOR = "mocap-studio demo-data"
MANIFEST_NAME = "manifest.json"
FRAME_TIME = 0.01  # the suit records at 100 Hz
REPETITIONS = 10
DURATION_SPREAD = 0.12  # repetitions last within ±12 % of nominal (the brief allows ±15 %)
HIP_HEIGHT = 93.25843  # Hips.Dy of the real recordings: the root stays put, the legs carry the body
# time-warp coefficients a_1, a_2 of w(v) = v + Σ a_j sin(jπv)/(jπ): a repetition runs up to
# about 2.5 % of its duration ahead of or behind the canonical timing
WARP_AMPLITUDE = np.array([0.06, 0.045])
ROUND_DIGITS = 6
TAKE_LEAD_SECONDS = 0.5  # guard before the first and after the last repetition of a take
TAKE_REST_SECONDS = 0.2  # guard held between two repetitions, before the move into the next
TAKE_NOISE_DEGREES = 0.5  # sensor noise on the take's frames that are no repetition's


def other_euler_branch(z, y, x):
    """The same Rz·Ry·Rx rotation in the other Euler branch: (z+180, 180−y, x+180)."""
    return np.asarray(z) + 180.0, 180.0 - np.asarray(y), np.asarray(x) + 180.0


class CanonicalMotion:
    """A technique's canonical motion: every channel of the suit as a smooth function of u ∈ [0, 1]."""

    def __init__(self, technique: Technique, skeleton: Skeleton):
        self.technique = technique
        self.skeleton = skeleton
        names = skeleton.channel_names
        pose = np.zeros(len(names))
        pose[skeleton.channel_index("Hips.Dy")] = HIP_HEIGHT
        for channel, value in GUARD.items():
            pose[skeleton.channel_index(channel)] = value
        key_u, key_poses = [], []
        for u, changes in technique.keys:
            pose = pose.copy()
            for channel, value in changes.items():
                pose[skeleton.channel_index(channel)] = value
            key_u.append(u)
            key_poses.append(pose)
        # PCHIP: smooth, and never overshoots a key pose (no knee bending backwards between keys)
        self._curves = PchipInterpolator(np.array(key_u), np.array(key_poses), axis=0)
        self._hips = [skeleton.channel_index(f"Hips.{axis}") for axis in ROTATION_ORDER]

    def __call__(self, u: np.ndarray) -> np.ndarray:
        """Motion matrix (len(u), channels), rotations unwrapped in degrees."""
        motion = self._curves(np.clip(np.asarray(u, dtype=np.float64), 0.0, 1.0))
        if self.technique.facing_back:
            # heading +180 about the vertical (Hips.Ry in this skeleton), written in the branch the
            # suit uses for it: Hips.Rz = 180 + lean, Hips.Ry = −(hip turn), Hips.Rx = 180 + Rx
            z, y, x = (motion[:, i] for i in self._hips)
            flipped = other_euler_branch(z, y + 180.0, x)
            for i, values in zip(self._hips, flipped):
                motion[:, i] = values
        return motion


@dataclass(frozen=True)
class Repetition:
    file: str
    motion: np.ndarray  # (frames, channels) as written, rotations wrapped
    warp: tuple[float, float]
    noise: float
    flipped_frames: tuple[int, int] | None  # [start, stop) written in the other Euler branch
    error_frames: tuple[tuple[int, int] | None, ...] = ()  # per technique error: the frames [start, stop) it spans


def time_warp(frames: int, warp: tuple[float, float]) -> np.ndarray:
    """u = w(v) at v = frame / (frames − 1): w(0) = 0, w(1) = 1, w' = 1 + Σ a_j cos(jπv) > 0."""
    return warp_at(np.linspace(0.0, 1.0, frames), warp)


def warp_at(v: np.ndarray, warp: tuple[float, float]) -> np.ndarray:
    a1, a2 = warp
    return v + a1 * np.sin(np.pi * v) / np.pi + a2 * np.sin(2.0 * np.pi * v) / (2.0 * np.pi)


def error_profile(u: np.ndarray, stretch: tuple[float, float]) -> np.ndarray:
    """sin² over the stretch of the canonical motion, 0 outside: smooth, 1 at its middle."""
    start, end = stretch
    u = np.asarray(u, dtype=np.float64)
    return np.where((u > start) & (u < end), np.sin(np.pi * (u - start) / (end - start)) ** 2, 0.0)


def late_phase(u: np.ndarray, error: TechniqueError, warp: tuple[float, float]) -> np.ndarray:
    """The canonical phase a joint ``error.amount`` seconds late (at most) holds at each frame of
    a repetition of phases u: its own time minus the delay; delay' < 1, so it keeps moving on."""
    duration = (len(u) - 1) * FRAME_TIME
    return warp_at(np.linspace(0.0, 1.0, len(u)) - error.amount * error_profile(u, error.stretch) / duration, warp)


def with_technique_error(
    clean: np.ndarray, error: TechniqueError, canonical: CanonicalMotion, u: np.ndarray, warp: tuple[float, float]
) -> tuple[np.ndarray, tuple[int, int]]:
    """The repetition's canonical motion with the error made, and the frames [start, stop) it spans."""
    skeleton = canonical.skeleton
    out = clean.copy()
    if error.kind == "bend":
        out[:, skeleton.channel_index(error.channel)] += error.amount * error_profile(u, error.stretch)
    elif error.kind == "late":
        columns = [skeleton.channel_index(f"{error.joint}.{axis}") for axis in ROTATION_ORDER]
        out[:, columns] = canonical(late_phase(u, error, warp))[:, columns]
    else:
        raise ValueError(f"unknown technique error kind {error.kind!r}")
    inside = np.flatnonzero(error_profile(u, error.stretch) > 0)
    return out, (int(inside[0]), int(inside[-1]) + 1)


def _repetitions(technique: Technique, canonical: CanonicalMotion, rng: np.random.Generator) -> list[Repetition]:
    skeleton = canonical.skeleton
    rotation = np.array([name.rsplit(".", 1)[1].startswith("R") for name in skeleton.channel_names])
    flipping: set[int] = set()
    if technique.flip is not None:
        low, high = technique.flip.recordings
        count = int(rng.integers(low, high + 1))
        # never the reference (sample0): the failure is the paper's, not a badly chosen reference
        flipping = {int(k) for k in rng.choice(np.arange(1, REPETITIONS), size=count, replace=False)}
    # Warp coefficients are spread evenly over [−1, 1] (shuffled, jittered) and centred: the
    # canonical timing (the truth) is the repetitions' average timing, as a template's should be,
    # and no repetition is an accidental timing outlier against a lucky cluster of the others.
    spread = np.linspace(-1.0, 1.0, REPETITIONS)
    warps = np.stack([rng.permutation(spread) for _ in WARP_AMPLITUDE], axis=1)
    warps += rng.uniform(-0.1, 0.1, warps.shape)
    warps = (warps - warps.mean(axis=0)) * WARP_AMPLITUDE
    out = []
    for k in range(REPETITIONS):
        frames = int(round(technique.nominal_frames * (1.0 + rng.uniform(-DURATION_SPREAD, DURATION_SPREAD))))
        warp = (float(warps[k, 0]), float(warps[k, 1]))
        noise = float(rng.uniform(0.3, 0.8))
        offsets = np.where(rotation, np.clip(rng.normal(0.0, 0.8, rotation.size), -2.0, 2.0), 0.0)
        u = time_warp(frames, warp)
        clean = canonical(u)
        error_frames = [None] * len(technique.errors)
        for e, error in enumerate(technique.errors):
            if k in error.recordings:
                clean, error_frames[e] = with_technique_error(clean, error, canonical, u, warp)
        clean = clean + offsets
        motion = clean + np.where(rotation, rng.normal(0.0, noise, clean.shape), 0.0)
        flipped_frames = None
        if k in flipping:
            joint = technique.flip.joint
            columns = [skeleton.channel_index(f"{joint}.{axis}") for axis in ROTATION_ORDER]
            near_lock = np.flatnonzero(np.abs(clean[:, columns[1]]) > technique.flip.threshold)
            if near_lock.size:
                start, stop = int(near_lock[0]), int(near_lock[-1]) + 1
                segment = motion[start:stop]
                z, y, x = other_euler_branch(*(segment[:, c] for c in columns))
                for c, values in zip(columns, (z, y, x)):
                    segment[:, c] = values
                flipped_frames = (start, stop)
        motion[:, rotation] = wrap(motion[:, rotation])
        out.append(Repetition(f"sample{k}.bvh", motion, warp, noise, flipped_frames, tuple(error_frames)))
    return out


def _crosses_180(curve: np.ndarray) -> bool:
    return bool(np.any(np.diff(np.floor((curve + 180.0) / 360.0)) != 0))


def _rounded(values) -> list[float]:
    return [round(float(v), ROUND_DIGITS) + 0.0 for v in values]  # + 0.0: no "-0.0" in the manifest


def _group_files(technique: Technique, seed: int, index: int) -> tuple[dict[str, bytes], dict, list[dict]]:
    """The group's BVH files, its manifest entry and its correction-failure entries."""
    skeleton = suit_skeleton()
    canonical = CanonicalMotion(technique, skeleton)
    rng = np.random.default_rng([seed, index])
    repetitions = _repetitions(technique, canonical, rng)
    files = {rep.file: format_bvh(Recording(skeleton, FRAME_TIME, rep.motion)).encode("ascii") for rep in repetitions}
    length = max(rep.motion.shape[0] for rep in repetitions)
    truth_motion = canonical(np.linspace(0.0, 1.0, length))
    truth = {name: _rounded(truth_motion[:, skeleton.channel_index(name)]) for name in skeleton.rotation_channel_names}
    entry = {
        "path": technique.path,
        "technique": technique.name,
        "nominal_frames": technique.nominal_frames,
        "frames": length,
        "frame_time": FRAME_TIME,
        "facing_back": technique.facing_back,
        "channels_crossing_180": [
            name for name in truth if _crosses_180(truth_motion[:, skeleton.channel_index(name)])
        ],
        "recordings": [
            {
                "file": rep.file,
                "frames": int(rep.motion.shape[0]),
                "time_warp": _rounded(rep.warp),
                "noise_deg": round(rep.noise, ROUND_DIGITS),
                "flipped_frames": list(rep.flipped_frames) if rep.flipped_frames else None,
            }
            for rep in repetitions
        ],
        "root_translation": {
            name: _rounded(truth_motion[:, skeleton.channel_index(name)]) for name in ("Hips.Dx", "Hips.Dy", "Hips.Dz")
        },
        "truth": truth,
        "technique_errors": _technique_errors(technique, repetitions),
    }
    failures = []
    flipped = [rep.file for rep in repetitions if rep.flipped_frames]
    if technique.flip is not None and flipped:
        joint, threshold = technique.flip.joint, technique.flip.threshold
        # Ry is not listed: 180 − y stays within a few degrees of y near ±90, so it still averages
        failures = [
            {
                "group": technique.path,
                "channel": f"{joint}.{axis}",
                "mechanism": (
                    f"gimbal flip: while |{joint}.Ry| > {threshold:g} (near gimbal lock during the fast "
                    f"extension) the rotation is written as (z+180, 180-y, x+180), the same pose; the "
                    f"~180 jumps are below Alg. 2's wrap test and Alg. 3's tolerance"
                ),
                "recordings": flipped,
            }
            for axis in ("Rz", "Rx")
        ]
    return files, entry, failures


def _moving_span(canonical: CanonicalMotion) -> tuple[float, float]:
    """The part u0..u1 of the canonical motion where the body moves (before and after it, the guard)."""
    u = np.linspace(0.0, 1.0, 2001)
    speed = np.linalg.norm(np.diff(canonical(u), axis=0), axis=1)
    moving = np.flatnonzero(speed > 0.01 * speed.max())
    return float(u[moving[0]]), float(u[moving[-1] + 1])


def _take_file(technique: Technique, seed: int, index: int) -> tuple[str, bytes, dict]:
    """The technique's continuous take (module docstring): its path, its bytes, its manifest entry.
    Each repetition's entry also gives the frames where the body moves: a cut between two
    repetitions belongs in the rest from one's ``moving_last`` to the next one's ``moving_first``."""
    skeleton = suit_skeleton()
    canonical = CanonicalMotion(technique, skeleton)
    repetitions = _repetitions(technique, canonical, np.random.default_rng([seed, index]))
    joined = join_with_blends(
        [Recording(skeleton, FRAME_TIME, rep.motion) for rep in repetitions],
        hold_seconds=TAKE_REST_SECONDS,
        lead_seconds=TAKE_LEAD_SECONDS,
        noise=(np.random.default_rng([seed, index, 1]), TAKE_NOISE_DEGREES),
    )
    u0, u1 = _moving_span(canonical)
    entries = []
    for rep, (first, last) in zip(repetitions, joined.cuts):
        u = time_warp(rep.motion.shape[0], rep.warp)
        moving = np.flatnonzero((u >= u0) & (u <= u1))
        entries.append(
            {
                "file": rep.file,
                "first_frame": first,
                "last_frame": last,
                "moving_first": first + int(moving[0]),
                "moving_last": first + int(moving[-1]),
                "start_s": round(first * FRAME_TIME, ROUND_DIGITS),
                "end_s": round(last * FRAME_TIME, ROUND_DIGITS),
            }
        )
    path = f"takes/{technique.path}{TAKE_SUFFIX}"
    entry = {
        "file": path,
        "group": technique.path,
        "frames": joined.recording.frames,
        "frame_time": FRAME_TIME,
        "repetitions": entries,
    }
    return path, format_bvh(joined.recording).encode("ascii"), entry


def _technique_errors(technique: Technique, repetitions: list[Repetition]) -> list[dict]:
    out = []
    for e, error in enumerate(technique.errors):
        spans = [(rep.file, rep.error_frames[e]) for rep in repetitions if rep.error_frames[e] is not None]
        out.append(
            {
                "kind": error.kind,
                "joint": error.joint,
                "channel": error.channel,
                "amount": error.amount,
                "unit": "degrees" if error.kind == "bend" else "seconds",
                "stretch_u": list(error.stretch),
                "words": error.words,
                "recordings": [
                    {
                        "file": file,
                        "frames": list(span),
                        "seconds": _rounded([span[0] * FRAME_TIME, (span[1] - 1) * FRAME_TIME]),
                    }
                    for file, span in spans
                ],
            }
        )
    return out


def _json(value, indent: int = 0) -> str:
    """JSON with one line per key but every list of numbers on one line (a readable manifest)."""
    pad, inner = "  " * indent, "  " * (indent + 1)
    if isinstance(value, dict):
        if not value:
            return "{}"
        items = [f"{inner}{json.dumps(k)}: {_json(v, indent + 1)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(value, list) and value and not all(isinstance(v, (int, float)) for v in value):
        return "[\n" + ",\n".join(inner + _json(v, indent + 1) for v in value) + "\n" + pad + "]"
    return json.dumps(value, separators=(", ", ": "))


def demo_files(seed: int = 0) -> dict[str, bytes]:
    """Every file of the demo dataset, relative path → bytes (manifest.json included)."""
    files: dict[str, bytes] = {}
    groups, failures, takes = [], [], []
    for index, technique in enumerate(TECHNIQUES):
        group_files, entry, group_failures = _group_files(technique, seed, index)
        files.update({f"{technique.path}/{name}": data for name, data in group_files.items()})
        groups.append(entry)
        failures.extend(group_failures)
        take_path, take_data, take_entry = _take_file(technique, seed, index)
        files[take_path] = take_data
        takes.append(take_entry)
    manifest = {
        "generator": GENERATOR,
        "version": DEMO_VERSION,
        "seed": seed,
        "frame_time": FRAME_TIME,
        "groups": groups,
        "correction_failures": failures,
        "takes": takes,
    }
    files[MANIFEST_NAME] = (_json(manifest) + "\n").encode("utf-8")
    return files


def read_manifest(root: str | Path) -> dict | None:
    """The manifest of a demo dataset folder, or None when the folder holds none."""
    try:
        manifest = json.loads((Path(root) / MANIFEST_NAME).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(manifest, dict) or manifest.get("generator") != GENERATOR:
        return None
    return manifest


def _check_seed(seed) -> None:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise MocapInputError(f"the demo seed must be a whole number, 0 or more; got {seed!r}")


def _check_target(out: Path) -> None:
    if out.exists() and not out.is_dir():
        raise MocapInputError("exists and is not a folder; the demo dataset needs a folder", out)
    if out.is_dir() and any(out.iterdir()) and read_manifest(out) is None:
        raise MocapInputError(
            f"folder is not empty and is not a demo dataset (no {MANIFEST_NAME} from {GENERATOR}); "
            "choose a new or empty folder",
            out,
        )


def _write_file(path: Path, data: bytes) -> None:
    # plain writes: the staging folder is invisible until it is renamed into place as a whole
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)


def write_demo_dataset(out: str | Path, seed: int = 0) -> Path:
    """Write the demo dataset into ``out`` (new, empty, or a previous demo dataset, which is replaced).

    Everything is written into a hidden sibling folder first and renamed into place, so an
    interrupted run leaves either the old folder or the complete new one.
    """
    out = Path(out)
    _check_seed(seed)
    try:
        _check_target(out)
        _install(demo_files(seed), out)
    except OSError as exc:  # unwritable folder, full disk: a message, not a traceback
        raise MocapInputError(f"cannot write the demo dataset: {exc.strerror or exc}", exc.filename or out) from exc
    return out


def _install(files: dict[str, bytes], out: Path) -> None:
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".part", dir=out.parent))
    try:
        for relative, data in files.items():
            _write_file(staging / relative, data)
        for directory in [staging, *(p for p in staging.rglob("*") if p.is_dir())]:
            os.chmod(directory, 0o755)  # mkdtemp makes the folder private; a dataset is not
        if out.exists():
            retired = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".old", dir=out.parent))
            os.replace(out, retired / out.name)
            try:
                os.replace(staging, out)
            except BaseException:
                os.replace(retired / out.name, out)  # put the previous dataset back
                raise
            finally:
                shutil.rmtree(retired, ignore_errors=True)
        else:
            os.replace(staging, out)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise


def demo_cache_folder(seed: int = 0) -> Path:
    base = os.environ.get("XDG_CACHE_HOME", "")
    # the XDG spec: a relative XDG_CACHE_HOME is invalid and must be ignored
    root = Path(base) if base and Path(base).is_absolute() else Path.home() / ".cache"
    return root / "mocap-studio" / f"demo-v{DEMO_VERSION}-seed{seed}"


def ensure_demo_dataset(seed: int = 0) -> Path:
    """The demo dataset in the user's cache folder, generated when missing or incomplete."""
    _check_seed(seed)
    folder = demo_cache_folder(seed)
    manifest = read_manifest(folder)
    complete = (
        manifest is not None
        and manifest.get("version") == DEMO_VERSION
        and manifest.get("seed") == seed
        and all(
            (folder / group["path"] / recording["file"]).is_file()
            for group in manifest.get("groups", [])
            for recording in group.get("recordings", [])
        )
        and bool(manifest.get("takes"))
        and all((folder / take["file"]).is_file() for take in manifest["takes"])
    )
    return folder if complete else write_demo_dataset(folder, seed)
