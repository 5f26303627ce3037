"""The averaging parameters, with the one schema the CLI options, the GUI pane and validation use.

Every field of :class:`AveragingParameters` carries an :class:`Option` (its metadata): a label,
a one-sentence description, the allowed range or choices. ``mocap-studio average`` builds its
options from it (``cli/parameter_options.py``, the flag is the field name with dashes) and the
window builds its parameters pane from it, so a default or a range is written here only. A
field's name is the one name of its option at every layer, from the command line to the call
of the algorithm.
"""

from __future__ import annotations

import functools
import typing
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, fields

from .angles import CORRECTION_TOLERANCE, RESCALING_TOLERANCE
from .channels import CHANNEL_SETS
from .dtw_memory import DEFAULT_BUDGET_GB
from .methods import method_keys
from .metrics3d import GEODESIC_FLAG_DEGREES


@dataclass(frozen=True)
class Option:
    """What a user needs to know about one parameter."""

    label: str  # a form row: "τc (correction)"
    description: str  # one sentence: the CLI help and the GUI tooltip
    minimum: float | None = None
    maximum: float | None = None
    choices: tuple | Callable[[], tuple] = ()  # allowed values (of each element, for a tuple
    # field); a function when they are known only at run time (the registered methods)
    step: float = 1.0  # a spin box's step
    decimals: int = 0  # digits a float is shown with
    unit: str = ""  # shown after the value: "°"
    prefix: str = ""  # shown before it: "X" of X1
    odd: bool = False
    one_based: bool = False  # an index the user counts from 1 (the first recording is X1)
    none_means: str = ""  # for an optional value: what None means ("no band")
    old_flags: tuple[str, ...] = ()  # earlier CLI spellings, still accepted; for a yes/no option
    # they take no value and turn it away from its default (--robust = --no-shared-variance)
    old_keys: tuple[str, ...] = ()  # earlier names in saved sessions, still read


@dataclass(frozen=True)
class ParameterField:
    """One field of the schema: name, default, value type and its option."""

    name: str
    default: object
    kind: type  # bool, int, float, str, or tuple (a tuple of choices)
    optional: bool  # None is allowed
    option: Option

    @property
    def choices(self) -> tuple:
        choices = self.option.choices
        return tuple(choices() if callable(choices) else choices)

    def to_user(self, value):
        """The value as a user sees and types it (indices counted from 1)."""
        return value + 1 if self.option.one_based and value is not None else value

    def from_user(self, value):
        return value - 1 if self.option.one_based and value is not None else value


def _option(default, **option) -> typing.Any:
    return field(default=default, metadata={"option": Option(**option)})


@dataclass(frozen=True)
class AveragingParameters:
    methods: tuple[str, ...] = _option(
        ("la", "na"),
        label="Methods",
        choices=method_keys,
        old_flags=("--method",),
        description="the templates to compute: a comma-separated list of methods (la, na: the paper's; la-rot, "
        "na-rot: in rotation space), both (la,na) or all",
    )
    channel_set: str = _option(
        "all",
        label="Channels",
        choices=CHANNEL_SETS,
        old_flags=("--channels",),
        description="the channels averaged: every rotation channel (all) or the paper's 16 joints × 3 (paper16)",
    )
    correction_tolerance: float = _option(
        CORRECTION_TOLERANCE,
        label="τc (correction)",
        minimum=1.0,
        maximum=359.0,
        step=5.0,
        decimals=1,
        unit="°",
        description="τc of Alg. 2: a jump from beyond +τc to beyond −τc counts as a wrap-around",
    )
    rescaling_tolerance: float = _option(
        RESCALING_TOLERANCE,
        label="τr (rescaling)",
        minimum=1.0,
        maximum=720.0,
        step=10.0,
        decimals=1,
        unit="°",
        description="τr of Alg. 3: a recording further than τr from the reference is moved by 360°",
    )
    reference: int = _option(
        0,
        label="Reference",
        minimum=0,
        maximum=9998,
        one_based=True,
        prefix="X",
        description="the recording the others are rescaled toward, and LCAC's reference (1 = the first)",
    )
    shared_variance: bool = _option(
        True,
        label="LA: one shared variance",
        old_flags=("--robust",),
        description="LA fits one observation variance for all recordings (off: one per recording, the robust variant)",
    )
    dba_iterations: int = _option(
        50,
        label="DBA iterations",
        minimum=1,
        maximum=1000,
        old_keys=("dba_max_iter",),
        description="NA: at most this many DBA updates per channel",
    )
    dba_tolerance: float = _option(
        1e-5,
        label="DBA tolerance",
        minimum=0.0,
        maximum=1.0,
        step=1e-5,
        decimals=7,
        old_keys=("dba_tol",),
        description="NA: stop when the total DTW cost falls by less than this fraction",
    )
    dtw_window: int | None = _option(
        None,
        label="DTW window",
        minimum=0,
        maximum=100000,
        none_means="no band",
        unit=" frames",
        old_flags=("--window",),
        description="NA: the Sakoe–Chiba half-width of DBA's DTW in frames",
    )
    dtw_memory_budget: float = _option(
        DEFAULT_BUDGET_GB,
        label="DTW memory budget",
        minimum=0.001,
        maximum=4096.0,
        step=0.5,
        decimals=3,
        unit=" GB",
        description="NA: a group whose DTW would need more memory than this is refused at once, with a clear message",
    )
    median_window: int = _option(
        5,
        label="Median window",
        minimum=1,
        maximum=99,
        step=2,
        odd=True,
        description="LCAC: the width of its median filter, an odd number of frames",
    )
    outlier_factor: float = _option(
        3.0,
        label="Outlier factor",
        minimum=1.0,
        maximum=20.0,
        step=0.5,
        decimals=1,
        unit="×",
        description="flag a recording whose RMSD exceeds this many times the group's median",
    )
    outlier_floor: float = _option(
        10.0,
        label="Outlier floor",
        minimum=0.0,
        maximum=180.0,
        step=1.0,
        decimals=1,
        unit="°",
        description="…and whose RMSD is also more than this many degrees (tiny deviations are no outliers)",
    )
    geodesic_threshold: float | None = _option(
        GEODESIC_FLAG_DEGREES,
        label="3D flag",
        minimum=0.0,
        maximum=180.0,
        step=1.0,
        decimals=1,
        unit="°",
        none_means="no 3D flag",
        description="flag a joint whose LA or NA template lies more than this many degrees (geodesic) further from "
        "the recordings than the same method's rotation-space template, which is computed for it (none: no such flag)",
    )
    lcac: str = _option(
        "off",
        label="LCAC",
        choices=("off", "flagged", "auto"),
        description="apply the last-chance correction to every flagged channel when averaging (off: on request; "
        "auto: keep it only where it lowers its joint's 3D error)",
    )

    def __post_init__(self):
        for spec in parameter_fields():
            value = getattr(self, spec.name)
            if spec.kind is tuple and isinstance(value, list):
                object.__setattr__(self, spec.name, value := tuple(value))
            elif spec.kind is int and isinstance(value, float) and value.is_integer():
                object.__setattr__(self, spec.name, value := int(value))  # 30.0 read from JSON
            check_value(spec, value)

    def to_json(self) -> dict:
        data = asdict(self)
        data["methods"] = list(self.methods)
        return data

    @classmethod
    def from_json(cls, data: dict) -> AveragingParameters:
        """From a saved session; earlier key names are read too, unknown keys ignored."""
        values = {}
        for spec in parameter_fields():
            for key in (spec.name, *spec.option.old_keys):
                if key in data:
                    values[spec.name] = tuple(data[key]) if spec.kind is tuple else data[key]
                    break
        return cls(**values)

    def key(self) -> tuple:
        """Hashable identity for caching results per group and parameter set."""
        return tuple((name, getattr(self, name)) for name in sorted(f.name for f in fields(self)))


@functools.cache
def parameter_fields() -> tuple[ParameterField, ...]:
    """The schema, in the order the fields are declared."""
    hints = typing.get_type_hints(AveragingParameters)
    specs = []
    for f in fields(AveragingParameters):
        kind, optional = _value_type(hints[f.name])
        specs.append(ParameterField(f.name, f.default, kind, optional, f.metadata["option"]))
    return tuple(specs)


def parameter_field(name: str) -> ParameterField:
    return next(spec for spec in parameter_fields() if spec.name == name)


def _value_type(hint) -> tuple[type, bool]:
    args = [a for a in typing.get_args(hint) if a is not type(None)]
    optional = type(None) in typing.get_args(hint)
    origin = typing.get_origin(hint)
    if origin is tuple:
        return tuple, False
    return (args[0] if optional else hint), optional


def check_value(spec: ParameterField, value, name: str | None = None) -> None:
    """Raise ValueError, in the user's terms (``name``: the field's, or a CLI flag), when a value
    is outside its option's range."""
    option, name = spec.option, name or spec.name
    if value is None:
        if not spec.optional:
            raise ValueError(f"{name} needs a value")
        return
    if spec.kind is tuple:
        if not value or any(v not in spec.choices for v in value):
            raise ValueError(
                f"{name} must be among {', '.join(spec.choices)}, got {', '.join(map(str, value)) or 'none'}"
            )
        return
    if spec.kind is bool or spec.choices:
        allowed = (True, False) if spec.kind is bool else spec.choices
        if value not in allowed or (spec.kind is bool) != isinstance(value, bool):
            raise ValueError(f"{name} must be one of {', '.join(map(str, allowed))}, got {value!r}")
        return
    if isinstance(value, bool) or not isinstance(value, (int, float)) or (spec.kind is int and value != int(value)):
        raise ValueError(f"{name} must be {'a whole number' if spec.kind is int else 'a number'}, got {value!r}")
    low, high = spec.to_user(option.minimum), spec.to_user(option.maximum)
    shown = spec.to_user(value)
    if not low <= shown <= high:
        raise ValueError(f"{name} must be between {low:g} and {high:g}, got {shown:g}")
    if option.odd and value % 2 == 0:
        raise ValueError(f"{name} must be an odd number, got {value:g}")
