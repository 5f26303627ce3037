"""Averaging methods, registered by name (see ``base.py`` for what a method is).

A new method is one new module here that calls :func:`register`, plus its module name in
``_BUILT_IN`` below, which fixes the order templates are listed in: the paper's LA and NA, then
the rotation-space LA-rot and NA-rot (docs/method.md §12, ``rotation.py``).
"""

from __future__ import annotations

import importlib

from ..metrics3d import ROTATION_METHOD_OF  # a paper method -> its rotation-space twin
from .base import AveragingMethod, MethodOutput, Task, per_channel, register, registered

_BUILT_IN = ("la", "na", "la_rot", "na_rot")  # module names
for _module in _BUILT_IN:
    importlib.import_module(f"{__name__}.{_module}")

METHODS: tuple[str, ...] = tuple(registered())
METHOD_LABELS: dict[str, str] = {name: method.label for name, method in registered().items()}
METHOD_GROUPS: dict[str, tuple[str, ...]] = {"both": ("la", "na"), "all": METHODS}
PAPER_METHODS = tuple(ROTATION_METHOD_OF)  # la, na: what LCAC repairs and docs/method.md §7's channel rules judge


# Decimals of template files: with 6, a rotation-space template read back differed from its
# rotations by up to 1.1e-6° (Bandai Namco's walk); docs/method.md §12 asks for 1e-6°.
TEMPLATE_DECIMALS = 7


def template_file_name(method: str, extension: str) -> str:
    """ "template_la.bvh", "template_na_rot.csv": a method's template file."""
    return f"template_{method.replace('-', '_')}.{extension}"


def short_label(method: str) -> str:
    """ "LA", "NA-rot": a method's label without its explanation (a name that is no method, as is)."""
    return METHOD_LABELS[method].split(" (")[0] if method in METHOD_LABELS else method


def get_method(name: str) -> AveragingMethod:
    try:
        return registered()[name]
    except KeyError:
        raise ValueError(f"unknown averaging method {name!r}; choose from {', '.join(METHODS)}") from None


def parse_methods(text: str) -> tuple[str, ...]:
    """ "la,na" or a group name ("both" = la,na; "all") -> the method names, in the order given."""
    if text in METHOD_GROUPS:
        return METHOD_GROUPS[text]
    names = tuple(dict.fromkeys(n.strip() for n in text.split(",") if n.strip()))
    for name in names:
        get_method(name)
    if not names:
        raise ValueError("name at least one averaging method")
    return names


def method_group_name(methods: tuple[str, ...]) -> str:
    """The shortest way to name these methods on the command line: "both", "la", "la,na-rot"."""
    for name, group in METHOD_GROUPS.items():
        if tuple(methods) == group:
            return name
    return ",".join(methods)


__all__ = [
    "METHODS",
    "METHOD_GROUPS",
    "METHOD_LABELS",
    "PAPER_METHODS",
    "ROTATION_METHOD_OF",
    "AveragingMethod",
    "MethodOutput",
    "TEMPLATE_DECIMALS",
    "Task",
    "get_method",
    "method_group_name",
    "parse_methods",
    "per_channel",
    "register",
    "short_label",
    "template_file_name",
]
