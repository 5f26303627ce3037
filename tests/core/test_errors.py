"""core/errors.py: how a bad input's place is written in a message."""

from __future__ import annotations

import os

from mocap_studio.core.errors import MocapInputError, printable


def test_printable_keeps_valid_names_and_escapes_undecodable_bytes():
    assert printable("kicks/mae_geri.bvh") == "kicks/mae_geri.bvh"
    assert printable(b"caf\xe9.bvh") == "caf\\xe9.bvh"
    assert printable(os.fsdecode(b"caf\xe9.bvh")) == "caf\\xe9.bvh"  # as the file system hands it over


def test_a_message_names_its_file_and_line():
    assert str(MocapInputError("bad number", "x/a.bvh", 12)) == "x/a.bvh:12: bad number"
    assert str(MocapInputError("empty", "x/a.bvh")) == "x/a.bvh: empty"
    assert str(MocapInputError("no folder")) == "no folder"
