"""Naive references for per-repetition feedback: one pair of frames and one joint at a time.

Departures from positions, as the words define them: the template's pose with the repetition's
rotation of that one joint put in (scipy's rotations, forward kinematics joint by joint), the
segment from the joint's point to its child's point (or End Site), the heading frame from the
template's hip points; moments and matched frames as plain Python loops.
"""

from __future__ import annotations

import numpy as np

from support.rotation_support import wxyz_to_scipy


def pose(q: np.ndarray, parents, offsets) -> tuple[np.ndarray, list]:
    """(J, 3) root-relative positions and the J world rotations (scipy) of one frame's (J, 4)."""
    world, positions = [], np.zeros((len(parents), 3))
    for j, p in enumerate(parents):
        local = wxyz_to_scipy(q[j])[0]
        if p < 0:
            world.append(local)
            continue
        positions[j] = positions[p] + world[p].apply(offsets[j])
        world.append(world[p] * local)
    return positions, world


def _unit(v):
    return np.asarray(v, dtype=float) / np.linalg.norm(v)


def _degrees(a, b) -> float:
    return float(np.degrees(np.arccos(np.clip(np.dot(_unit(a), _unit(b)), -1.0, 1.0))))


def segment_end(joint, positions, world, child, end_site) -> np.ndarray:
    return positions[child] if child is not None else positions[joint] + world[joint].apply(end_site)


def heading(positions, roles, up) -> np.ndarray:
    """Rows right, forward, up of one pose's heading frame."""
    right = positions[roles["right_hip"]] - positions[roles["left_hip"]]
    right = _unit(right - np.dot(right, up) * up)
    return np.stack([right, np.cross(up, right), up])


def naive_departure(q_template, q_repetition, joint, kind, *, parents, offsets, child, end_site, roles, up):
    """(degrees, signed flexion or None, towards (3,) or None, turn or None) of ``joint`` between
    one template frame and one repetition frame, each (J, 4)."""
    t_pos, t_world = pose(q_template, parents, offsets)
    frame = heading(t_pos, roles, up)
    if kind == "pelvis":
        r_pos, r_world = pose(q_repetition, parents, offsets)
        own = heading(r_pos, roles, up)
        t_seg, r_seg = (
            h @ _unit(segment_end(joint, p, w, child, end_site) - p[joint])
            for h, p, w in ((frame, t_pos, t_world), (own, r_pos, r_world))
        )
        tilt = _degrees(t_seg, r_seg)  # each in its own heading frame
        turn = float(np.degrees(np.arctan2(np.dot(np.cross(frame[0], own[0]), up), np.dot(frame[0], own[0]))))
        return max(tilt, abs(turn)), None, r_seg - t_seg, turn
    mixed = q_template.copy()
    mixed[joint] = q_repetition[joint]
    m_pos, m_world = pose(mixed, parents, offsets)
    t_seg = segment_end(joint, t_pos, t_world, child, end_site) - t_pos[joint]
    m_seg = segment_end(joint, m_pos, m_world, child, end_site) - m_pos[joint]
    if kind == "bend":
        above = t_pos[parents[joint]] - t_pos[joint]  # the same in both poses
        flexion = (180.0 - _degrees(above, m_seg)) - (180.0 - _degrees(above, t_seg))
        return abs(flexion), flexion, None, None
    return _degrees(t_seg, m_seg), None, frame @ (_unit(m_seg) - _unit(t_seg)), None


def naive_matched_frames(path, frames: int) -> np.ndarray:
    pairs: dict[int, list[int]] = {}
    for i, j in path:
        pairs.setdefault(int(i), []).append(int(j))
    return np.array([int(np.rint(sum(pairs[i]) / len(pairs[i]))) for i in range(frames)])


def naive_pick_moments(size, *, frame_time, limit, floor, separation):
    """The greedy picking of ``coaching.moments.pick_moments`` with loops: (i, j, start, stop)."""
    frames, joints = size.shape
    taken = [[np.isnan(size[i][j]) for j in range(joints)] for i in range(frames)]
    gap = max(1, round(separation / frame_time))
    out = []
    while len(out) < limit:
        best = None
        for i in range(frames):
            for j in range(joints):
                if not taken[i][j] and (best is None or size[i][j] > size[best[0]][best[1]]):
                    best = (i, j)
        if best is None or not size[best[0]][best[1]] >= floor:
            break
        i, j = best
        half = 0.5 * size[i][j]
        start = i
        while start > 0 and size[start - 1][j] >= half:
            start -= 1
        stop = i + 1
        while stop < frames and size[stop][j] >= half:
            stop += 1
        out.append((i, j, start, stop))
        for f in range(max(0, i - gap), min(frames, i + gap + 1)):
            taken[f] = [True] * joints
        for f in range(start, stop):
            taken[f][j] = True
    return out
