"""Command-line options generated from the parameter schema (``core/parameters.py``).

Each field of AveragingParameters is an option named after it (``dba_iterations`` →
``--dba-iterations``), with its description, default and range from the schema; a yes/no field
gets ``--name`` and ``--no-name``. Earlier spellings (``--robust``, ``--window``, ...) are still
accepted but not shown in ``--help``.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterable
from dataclasses import replace

from ..core.errors import MocapInputError
from ..core.methods import method_group_name, parse_methods
from ..core.parameters import AveragingParameters, ParameterField, check_value, parameter_fields


def flag_of(spec: ParameterField) -> str:
    return "--" + spec.name.replace("_", "-")


def _fields(names: Iterable[str] | None) -> list[ParameterField]:
    specs = parameter_fields()
    return list(specs) if names is None else [s for s in specs if s.name in set(names)]


def add_parameter_options(parser, names: Iterable[str] | None = None, defaults: dict | None = None) -> None:
    """Add the options of the named fields (all by default); ``defaults`` overrides the schema's."""
    group = parser.add_argument_group("averaging parameters")
    shown = {}
    for spec in _fields(names):
        default = (defaults or {}).get(spec.name, spec.default)
        _add_option(group, spec, default)
        shown[spec.name] = default if spec.kind is bool else _shown_default(spec, default)
    parser.set_defaults(parameter_defaults=shown)  # what parameters_over compares with


def _add_option(group, spec: ParameterField, default) -> None:
    option, flag = spec.option, flag_of(spec)
    if spec.kind is bool:
        group.add_argument(
            flag,
            dest=spec.name,
            action=argparse.BooleanOptionalAction,
            default=default,
            help=f"{option.description} (default: {'on' if default else 'off'})",
        )
        for old in option.old_flags:
            group.add_argument(
                old, dest=spec.name, action="store_const", const=not spec.default, help=argparse.SUPPRESS
            )
        return
    kwargs = dict(dest=spec.name, default=_shown_default(spec, default), metavar=_metavar(spec))
    if spec.kind is tuple:
        kwargs["help"] = f"{option.description}: {', '.join(spec.choices)} (default: %(default)s)"
    elif spec.choices:
        kwargs.update(choices=spec.choices, help=f"{option.description} (default: %(default)s)")
    else:
        kwargs.update(type=_number_parser(spec), help=f"{option.description} ({_range(spec)}; default: %(default)s)")
    group.add_argument(flag, **kwargs)
    for old in option.old_flags:
        group.add_argument(old, **{**kwargs, "help": argparse.SUPPRESS})


def _shown_default(spec: ParameterField, default):
    if spec.kind is tuple:
        return method_group_name(default)
    return "none" if default is None else spec.to_user(default)


def _metavar(spec: ParameterField) -> str | None:
    if spec.kind is tuple:
        return "LIST"
    if spec.choices:
        return None
    return {"°": "DEG"}.get(spec.option.unit, "N" if spec.kind is int else "X")


def _range(spec: ParameterField) -> str:
    low, high = spec.to_user(spec.option.minimum), spec.to_user(spec.option.maximum)
    text = f"{low:g}–{high:g}{spec.option.unit}"
    if spec.option.odd:
        text += ", odd"
    if spec.optional:
        text += f", or none: {spec.option.none_means}"
    return text


def _number_parser(spec: ParameterField):
    def parse(text: str):
        if spec.optional and text.strip().lower() == "none":
            return None
        try:
            return spec.kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{'a whole number' if spec.kind is int else 'a number'} expected, got {text!r}"
            ) from None

    parse.__name__ = spec.kind.__name__  # argparse names the type in its messages
    return parse


def parameters_from_args(args, names: Iterable[str] | None = None) -> AveragingParameters:
    """The parameters the options give (the schema's defaults for fields without an option);
    a value outside its range is a MocapInputError naming the option."""
    values = {}
    for spec in _fields(names):
        value = getattr(args, spec.name)
        try:
            value = parse_methods(value) if spec.kind is tuple else spec.from_user(value)
            check_value(spec, value, name=flag_of(spec))
        except ValueError as exc:
            raise MocapInputError(str(exc) if str(exc).startswith("--") else f"{flag_of(spec)}: {exc}") from None
        values[spec.name] = value
    return AveragingParameters(**values)


def parameters_over(base: AveragingParameters, args, names: Iterable[str] | None = None) -> AveragingParameters:
    """``base`` (a review session's parameters) with every option given a value other than its
    default on the command line: a session's settings hold unless the user says otherwise."""
    given = parameters_from_args(args, names)
    defaults = getattr(args, "parameter_defaults", {})
    changed = {
        spec.name: getattr(given, spec.name)
        for spec in _fields(names)
        if getattr(args, spec.name) != defaults.get(spec.name)
    }
    return replace(base, **changed)
