"""Averaging methods, registered by name (see ``base.py`` for what a method is).

A new method is one new module here that calls :func:`register`, plus its name in
``_BUILT_IN`` below, which fixes the order templates are listed in (LA before NA).
"""

from __future__ import annotations

import importlib

from .base import AveragingMethod, MethodOutput, Task, per_channel, register, registered

_BUILT_IN = ("la", "na")
for _name in _BUILT_IN:
    importlib.import_module(f"{__name__}.{_name}")

METHODS: tuple[str, ...] = tuple(registered())
METHOD_LABELS: dict[str, str] = {name: method.label for name, method in registered().items()}
METHOD_GROUPS: dict[str, tuple[str, ...]] = {"both": ("la", "na"), "all": METHODS}


def get_method(name: str) -> AveragingMethod:
    try:
        return registered()[name]
    except KeyError:
        raise ValueError(f"unknown averaging method {name!r}; choose from {', '.join(METHODS)}") from None


def parse_methods(text: str) -> tuple[str, ...]:
    """"la,na" or a group name ("both" = la,na; "all") -> the method names, in the order given."""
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
    "METHODS", "METHOD_GROUPS", "METHOD_LABELS", "AveragingMethod", "MethodOutput", "Task",
    "get_method", "method_group_name", "parse_methods", "per_channel", "register",
]  # fmt: skip
