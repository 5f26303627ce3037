"""The one event system of the models: psygnal's evented dataclasses, as napari's components are.

A model is a dataclass deriving from :class:`EventedModel`. Every field has a typed event,
``model.events.<field>``, emitted with ``(new, old)`` after a change (a callback that takes one
argument gets the new value); ``model.events.all`` relays every field's change as psygnal's
``EmissionInfo``. A field is read as an attribute and changed only by the model's commands
(through ``_set``): assigning it from outside raises, so a widget cannot skip what a command does
besides storing the value (validation, persistence). Events that are not a field's change (a
dataset opened, a log line) are psygnal ``Signal``s of the model's own ``SignalGroup``. Every
choice a command takes is an enum, read with :func:`choose`.
"""

from __future__ import annotations

import operator
from enum import Enum
from typing import TypeVar

from psygnal import EmitLoopError, SignalGroupDescriptor

Choice = TypeVar("Choice", bound=Enum)


class EventedModel:
    """Base of the Qt-free models (subclasses are dataclasses): one event per field, read-only from outside.

    A field holding a computed object (a result, a scene) is named in ``BY_IDENTITY``: a new
    object is a change even when it compares equal, and no comparison looks into its arrays.
    """

    events = SignalGroupDescriptor()
    BY_IDENTITY: tuple[str, ...] = ()

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if "BY_IDENTITY" in cls.__dict__:
            cls.events = SignalGroupDescriptor(equality_operators=dict.fromkeys(cls.BY_IDENTITY, operator.is_))
            cls.events.__set_name__(cls, "events")

    def __setattr__(self, name: str, value) -> None:
        if (
            name in self.__dict__
            and name in getattr(self, "__dataclass_fields__", ())
            and not self.__dict__.get("_commanding")
        ):
            raise AttributeError(
                f"{type(self).__name__}.{name} changes through the model's commands, not by assignment"
            )
        object.__setattr__(self, name, value)

    def _set(self, name: str, value) -> bool:
        """Store ``value`` and emit the field's event; False (and no event) when nothing changed."""
        if self._same(name, getattr(self, name), value):
            return False
        depth = self.__dict__.get("_commanding", 0)
        object.__setattr__(self, "_commanding", depth + 1)  # a callback may run another command
        try:
            setattr(self, name, value)
        finally:
            object.__setattr__(self, "_commanding", depth)
        return True

    @classmethod
    def _same(cls, name: str, old, new) -> bool:
        if old is new or name in cls.BY_IDENTITY:
            return old is new
        try:
            return bool(old == new)
        except Exception:  # noqa: BLE001 - e.g. arrays inside: a new object is a change
            return False


def choose(kind: type[Choice], value, what: str) -> Choice:
    """``value`` as a member of the enum ``kind``; a ValueError naming the choices otherwise."""
    try:
        return kind(value)
    except ValueError:
        choices = ", ".join(str(member.value) for member in kind)
        raise ValueError(f"{what} must be one of {choices}, got {value!r}") from None


def cause_of(exc: BaseException) -> BaseException:
    """The error a callback raised, out of psygnal's ``EmitLoopError`` wrappers around it."""
    while isinstance(exc, EmitLoopError) and exc.__cause__ is not None:
        exc = exc.__cause__
    return exc
