"""The averaging methods: one object each (``base.AveragingMethod``), listed below.

A new method is one module here that defines its ``METHOD`` and one line in ``_METHODS``, whose
order is the order templates are listed in: the paper's LA and NA, then the rotation-space
LA-rot and NA-rot (docs/method.md §12, ``rotation.py``). Every layer reads a method's facts
(labels, colour, twin, natural 3D measure) from its object; :func:`register` adds a method from
outside the package.
"""

from __future__ import annotations

from . import la, la_rot, na, na_rot
from .base import AveragingMethod, MethodOutput, Task, per_channel

_METHODS: list[AveragingMethod] = [la.METHOD, na.METHOD, la_rot.METHOD, na_rot.METHOD]

# Decimals of template files: with 6, a rotation-space template read back differed from its
# rotations by up to 1.1e-6° (Bandai Namco's walk); docs/method.md §12 asks for 1e-6°.
TEMPLATE_DECIMALS = 7


def register(method: AveragingMethod) -> AveragingMethod:
    """Add a method after the built-in ones (its twin, if any, must be known)."""
    if method.key in method_keys():
        raise ValueError(f"an averaging method {method.key!r} is registered already")
    if method.twin is not None and method.twin not in method_keys():
        raise ValueError(f"{method.key}: its twin {method.twin!r} is no registered method")
    _METHODS.append(method)
    return method


def methods() -> tuple[AveragingMethod, ...]:
    return tuple(_METHODS)


def method_keys() -> tuple[str, ...]:
    return tuple(m.key for m in _METHODS)


def paper_methods() -> tuple[str, ...]:
    """la, na: what LCAC repairs and docs/method.md §7's channel rules judge."""
    return tuple(m.key for m in _METHODS if m.paper)


def get_method(key: str) -> AveragingMethod:
    for method in _METHODS:
        if method.key == key:
            return method
    raise ValueError(f"unknown averaging method {key!r}; choose from {', '.join(method_keys())}")


def is_method(key: str) -> bool:
    return key in method_keys()


def short_label(name: str) -> str:
    """ "LA", "NA-rot": a method's short label (a template that is no method, the medoid: its name)."""
    return get_method(name).short_label if is_method(name) else name


def label(name: str) -> str:
    """ "LA (Kalman)": a method's label (a template that is no method: its name)."""
    return get_method(name).label if is_method(name) else name


def method_groups() -> dict[str, tuple[str, ...]]:
    return {"both": paper_methods(), "all": method_keys()}


def template_file_name(method: str, extension: str) -> str:
    """ "template_la.bvh", "template_na_rot.csv": a method's template file."""
    return f"template_{method.replace('-', '_')}.{extension}"


def parse_methods(text: str) -> tuple[str, ...]:
    """ "la,na" or a group name ("both" = la,na; "all") -> the method keys, in the order given."""
    groups = method_groups()
    if text in groups:
        return groups[text]
    names = tuple(dict.fromkeys(n.strip() for n in text.split(",") if n.strip()))
    for name in names:
        get_method(name)
    if not names:
        raise ValueError("name at least one averaging method")
    return names


def method_group_name(keys: tuple[str, ...]) -> str:
    """The shortest way to name these methods on the command line: "both", "la", "la,na-rot"."""
    for name, group in method_groups().items():
        if tuple(keys) == group:
            return name
    return ",".join(keys)


__all__ = [
    "TEMPLATE_DECIMALS",
    "AveragingMethod",
    "MethodOutput",
    "Task",
    "get_method",
    "is_method",
    "label",
    "method_group_name",
    "method_groups",
    "method_keys",
    "methods",
    "paper_methods",
    "parse_methods",
    "per_channel",
    "register",
    "short_label",
    "template_file_name",
]
