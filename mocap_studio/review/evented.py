"""Models with one event per field, as napari's components have: widgets subscribe and never write.

A field is read as an attribute (``view.group``) and changed only by the model's commands, which
call ``_set``; assigning it from outside raises, so a widget cannot bypass what a command does
besides storing the value (validation, persistence). Subscribers get the new value:
``view.events.group.connect(callback)``; ``events.connect_any(callback)`` gets ``(name, value)``
for every field.
"""

from __future__ import annotations

from collections.abc import Callable


class Event:
    """One field's event: callbacks called with the new value, in the order they connected."""

    def __init__(self, name: str):
        self.name = name
        self._callbacks: list[Callable] = []

    def connect(self, callback: Callable) -> Callable[[], None]:
        """Subscribe; returns the function that unsubscribes."""
        self._callbacks.append(callback)
        return lambda: self.disconnect(callback)

    def disconnect(self, callback: Callable) -> None:
        if callback in self._callbacks:
            self._callbacks.remove(callback)

    def emit(self, value) -> None:
        for callback in list(self._callbacks):
            callback(value)


class Events:
    """The events of a model, one attribute per field."""

    def __init__(self, names: tuple[str, ...]):
        self._names = names
        self._any: list[Callable] = []
        for name in names:
            setattr(self, name, Event(name))

    def connect_any(self, callback: Callable[[str, object], None]) -> Callable[[], None]:
        self._any.append(callback)
        return lambda: self._any.remove(callback) if callback in self._any else None

    def emit(self, name: str, value) -> None:
        getattr(self, name).emit(value)
        for callback in list(self._any):
            callback(name, value)


class EventedModel:
    """Base of the Qt-free view models: ``FIELDS`` with their defaults, read-only from outside."""

    FIELDS: dict[str, object] = {}

    def __init__(self):
        object.__setattr__(self, "_values", dict(self.FIELDS))
        object.__setattr__(self, "events", Events(tuple(self.FIELDS)))

    def __getattr__(self, name: str):
        values = self.__dict__.get("_values", {})
        if name in values:
            return values[name]
        raise AttributeError(f"{type(self).__name__} has no attribute {name!r}")

    def __setattr__(self, name: str, value) -> None:
        if name in self.FIELDS:
            raise AttributeError(
                f"{type(self).__name__}.{name} changes through the model's commands, not by assignment"
            )
        object.__setattr__(self, name, value)

    def _set(self, name: str, value) -> bool:
        """Store ``value`` and emit the field's event; False (and no event) when nothing changed."""
        if self._values[name] == value:
            return False
        self._values[name] = value
        self.events.emit(name, value)
        return True
