"""The HIERARCHY section of a BVH file: parsed line by line, each error naming its line.

The parser is a small state machine over lines (a stack of open blocks, no recursion), so a
hierarchy of any depth is read.
"""

from __future__ import annotations

import math

from .errors import BvhError
from .recording import VALUE_LIMIT
from .skeleton import BVH_TO_SHORT, Joint, Skeleton


class _OpenBlock:
    __slots__ = ("kind", "name", "line", "offset", "channels", "has_channels", "joint_index", "parent", "end_sites")

    def __init__(self, kind, name, line, parent):
        self.kind, self.name, self.line, self.parent = kind, name, line, parent
        self.offset = None
        self.channels = ()
        self.has_channels = False
        self.joint_index = None
        self.end_sites = []


def parse_hierarchy(lines: list[str], motion_line: int | None, where: str) -> Skeleton:
    """The skeleton of lines[:motion_line] (every line when there is no MOTION)."""
    end = motion_line if motion_line is not None else len(lines)
    parser = _HierarchyParser(where)
    for i in range(end):
        tokens = lines[i].split()
        if tokens:
            parser.feed(tokens, i)
    return parser.finish(end)


class _HierarchyParser:
    def __init__(self, where: str):
        self.where = where
        self.blocks: list[_OpenBlock] = []  # joints in the file's pre-order = motion column order
        self.stack: list[_OpenBlock] = []
        self.pending: _OpenBlock | None = None  # a ROOT, JOINT or End Site waiting for its '{'
        self.seen_header = False
        self.root_done = False
        self.line_of_name: dict[str, int] = {}

    def fail(self, message: str, i: int):
        raise BvhError(message, self.where, i + 1)

    def feed(self, tokens: list[str], i: int) -> None:
        if not self.seen_header:
            if tokens[0].upper() != "HIERARCHY":
                self.fail(f"expected HIERARCHY, found {tokens[0]!r} (no HIERARCHY section)", i)
            self.seen_header = True
            return
        opens = tokens[-1] == "{" and tokens[0] != "{"
        if opens:
            tokens = tokens[:-1]
        keyword = tokens[0].upper()
        if self.pending is not None and keyword != "{":
            self.fail(f"expected '{{' after {self.pending.kind} {self.pending.name!r}", i)
        handler = {
            "ROOT": self._joint,
            "JOINT": self._joint,
            "END": self._end_site,
            "{": self._brace,
            "OFFSET": self._offset,
            "CHANNELS": self._channels,
            "}": self._close,
        }.get(keyword)
        if handler is None:
            self.fail(f"unexpected {tokens[0]!r} in HIERARCHY", i)
        if handler(tokens, i) or opens:
            self._open(i)

    def _joint(self, tokens, i) -> bool:
        kind = tokens[0].upper()
        if len(tokens) < 2:
            self.fail(f"{tokens[0]} without a name", i)
        if kind == "ROOT" and (self.stack or self.root_done):
            self.fail("more than one ROOT, or ROOT inside a joint", i)
        if kind == "JOINT" and (not self.stack or self.stack[-1].kind == "End Site"):
            self.fail("JOINT outside a ROOT or inside an End Site (unbalanced braces?)", i)
        name = " ".join(tokens[1:])
        if name in self.line_of_name:
            self.fail(f"joint name {name!r} is used twice (first on line {self.line_of_name[name]})", i)
        self.line_of_name[name] = i + 1
        self.pending = _OpenBlock(kind, name, i, self.stack[-1] if self.stack else None)
        return False

    def _end_site(self, tokens, i) -> bool:
        if len(tokens) < 2 or tokens[1].upper() != "SITE":
            self.fail(f"expected 'End Site', found {' '.join(tokens)!r}", i)
        if not self.stack or self.stack[-1].kind == "End Site":
            self.fail("End Site outside a joint (unbalanced braces?)", i)
        self.pending = _OpenBlock("End Site", "End Site", i, self.stack[-1])
        return False

    def _brace(self, tokens, i) -> bool:
        if self.pending is None:
            self.fail("'{' without ROOT, JOINT or End Site before it", i)
        if len(tokens) > 1:
            self.fail(f"unexpected {' '.join(tokens[1:])!r} after '{{'", i)
        return True

    def _offset(self, tokens, i) -> bool:
        if not self.stack:
            self.fail("OFFSET outside a joint", i)
        block = self.stack[-1]
        if block.offset is not None:
            self.fail(f"second OFFSET in {block.name!r}", i)
        if len(tokens) != 4:
            self.fail(f"OFFSET needs 3 numbers, found {len(tokens) - 1}", i)
        block.offset = tuple(self._length(t, i) for t in tokens[1:])
        return False

    def _length(self, token: str, i: int) -> float:
        try:
            value = float(token)
        except ValueError:
            self.fail(f"OFFSET value {token!r} is not a number", i)
        if not math.isfinite(value):
            self.fail(f"OFFSET value {token!r} is not finite", i)
        if abs(value) > VALUE_LIMIT:
            self.fail(f"OFFSET value {token!r} is beyond ±{VALUE_LIMIT:g}, the sane range of a length", i)
        return value

    def _channels(self, tokens, i) -> bool:
        if not self.stack or self.stack[-1].kind == "End Site":
            self.fail("CHANNELS outside a joint", i)
        block = self.stack[-1]
        if block.has_channels:
            self.fail(f"second CHANNELS in {block.name!r}", i)
        if len(tokens) < 2:
            self.fail("CHANNELS without a count", i)
        try:
            count = int(tokens[1])
        except ValueError:
            self.fail(f"CHANNELS count {tokens[1]!r} is not a whole number", i)
        names = tokens[2:]
        if count != len(names):
            self.fail(f"CHANNELS says {count} but lists {len(names)} names", i)
        for name in names:
            if name not in BVH_TO_SHORT:
                self.fail(f"unknown channel name {name!r}", i)
        short = tuple(BVH_TO_SHORT[name] for name in names)
        if len(set(short)) != len(short):
            self.fail("a channel is listed twice", i)
        block.channels = short
        block.has_channels = True
        return False

    def _close(self, tokens, i) -> bool:
        if not self.stack:
            self.fail("unbalanced braces: '}' closes nothing", i)
        if len(tokens) > 1:
            self.fail(f"unexpected {' '.join(tokens[1:])!r} after '}}'", i)
        block = self.stack.pop()
        if block.offset is None:
            self.fail(f"{block.kind} {block.name!r} has no OFFSET", block.line)
        if block.kind == "End Site":
            block.parent.end_sites.append(block.offset)
        if block.kind == "ROOT":
            self.root_done = True
        return False

    def _open(self, i: int) -> None:
        if self.pending is None:
            self.fail("'{' without ROOT, JOINT or End Site before it", i)
        block, self.pending = self.pending, None
        if block.kind != "End Site":
            # numbered when opened: the file's pre-order, which is the order of the motion columns
            block.joint_index = len(self.blocks)
            self.blocks.append(block)
        self.stack.append(block)

    def finish(self, end: int) -> Skeleton:
        if not self.seen_header:
            raise BvhError("no HIERARCHY section", self.where, 1)
        if self.pending is not None:
            self.fail(f"expected '{{' after {self.pending.kind} {self.pending.name!r}", self.pending.line)
        if self.stack:
            block = self.stack[-1]
            self.fail(f"unbalanced braces: '{{' of {block.kind} {block.name!r} is never closed", block.line)
        if not self.blocks:
            raise BvhError("no ROOT in HIERARCHY", self.where, end)
        return _build_skeleton(self.blocks, self.where)


def _build_skeleton(blocks: list[_OpenBlock], where) -> Skeleton:
    joints = [
        Joint(
            name=block.name,
            parent=block.parent.joint_index if block.parent is not None else -1,
            offset=block.offset,
            channels=block.channels,
            end_sites=tuple(block.end_sites),
        )
        for block in blocks
    ]
    try:
        return Skeleton(tuple(joints))
    except ValueError as exc:
        raise BvhError(str(exc), where) from None
