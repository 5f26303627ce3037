"""Widgets observe the Qt-free models: a subscription that ends with the widget, and a Qt signal
that writes back through a model command (napari's ``connect_setattr``)."""

from __future__ import annotations

from collections.abc import Callable

from PySide6.QtWidgets import QWidget


def observe(widget: QWidget, event, callback: Callable) -> Callable[[], None]:
    """``callback(...)`` on every ``event`` (a model's psygnal signal; a field's passes the new
    value) while ``widget`` exists; returns the function that stops it sooner."""
    event.connect(callback)

    def stop(*_) -> None:
        event.disconnect(callback)

    widget.destroyed.connect(stop)
    return stop


def observe_now(widget: QWidget, event, callback: Callable, value) -> None:
    """``observe``, and show the field's current ``value`` at once."""
    observe(widget, event, callback)
    callback(value)


def quietly(widget, action: Callable[[], None]) -> None:
    """Run ``action`` on ``widget`` without its signals firing (a view catching up with the
    model must not send the value back as a new command)."""
    blocked = widget.blockSignals(True)
    try:
        action()
    finally:
        widget.blockSignals(blocked)
