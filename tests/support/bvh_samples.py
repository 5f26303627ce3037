"""Small BVH texts for tests: a valid one and the malformed variants a reader must reject."""

VALID = """HIERARCHY
ROOT Hips
{
\tOFFSET 0 0 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
\tJOINT Chest
\t{
\t\tOFFSET 0 0 10
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 0 5
\t\t}
\t}
\tJOINT Leg
\t{
\t\tOFFSET 3 0 -2
\t\tCHANNELS 3 Xrotation Yrotation Zrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 0 -8
\t\t}
\t}
}
MOTION
Frames: 3
Frame Time: 0.02
1 2 3 10 20 30 1 2 3 4 5 6
1.5 2 3 11 21 31 1 2 3 4 5 6
2 2 3 12 22 32 1 2 3 4 5 -6e-1
"""


def replace(old: str, new: str, count: int = 1) -> str:
    assert old in VALID, old
    return VALID.replace(old, new, count)


MALFORMED = {
    "empty file": "",
    "blank lines only": "\n  \n\t\n",
    "no MOTION": VALID.split("MOTION")[0],
    "no HIERARCHY": VALID.replace("HIERARCHY\n", "", 1),
    "unbalanced braces (missing close)": replace("\t\t}\n\t}\n\tJOINT Leg", "\t\t}\n\tJOINT Leg"),
    "unbalanced braces (extra close)": replace("}\nMOTION", "}\n}\nMOTION"),
    "unknown channel name": replace("Zrotation Xrotation Yrotation", "Zrotation Xrotation Wrotation"),
    "CHANNELS count mismatch": replace(
        "CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 4 Zrotation Xrotation Yrotation"
    ),
    "non-numeric value": replace("1.5 2 3", "1.5 two 3"),
    "wrong value count": replace("1.5 2 3 11", "1.5 2 3"),
    "Frames disagrees": replace("Frames: 3", "Frames: 4"),
    "NaN value": replace("1.5 2 3", "1.5 nan 3"),
    "inf value": replace("1.5 2 3", "1.5 inf 3"),
    "binary garbage": "\x00\x01\x02binary\xff\xfe",
    "truncated file": VALID[: VALID.index("2 2 3 12") + 9],
    "truncated hierarchy": VALID[: VALID.index("JOINT Leg")],
    "non-numeric OFFSET": replace("OFFSET 3 0 -2", "OFFSET 3 zero -2"),
    "missing Frames line": replace("Frames: 3\n", ""),
}


def nested_chain(depth: int, frames: int = 2) -> str:
    """A valid BVH whose joints form one chain ``depth`` joints deep (J0 the root)."""
    lines = ["HIERARCHY", "ROOT J0", "{", "OFFSET 0 0 0", "CHANNELS 3 Zrotation Xrotation Yrotation"]
    for i in range(1, depth):
        lines += [f"JOINT J{i}", "{", "OFFSET 0 0 1", "CHANNELS 3 Zrotation Xrotation Yrotation"]
    lines += ["End Site", "{", "OFFSET 0 0 1", "}"] + ["}"] * depth
    lines += ["MOTION", f"Frames: {frames}", "Frame Time: 0.01"]
    lines += [" ".join(f"{(f + c) % 90}" for c in range(3 * depth)) for f in range(frames)]
    return "\n".join(lines) + "\n"
