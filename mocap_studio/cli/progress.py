"""A one-line progress bar on stderr, shown only when stderr is a terminal."""

from __future__ import annotations

import sys
import time


class ProgressBar:
    width = 28  # characters of the bar

    def __init__(self, label: str):
        self.stream = sys.stderr
        self.enabled = hasattr(self.stream, "isatty") and self.stream.isatty()  # None under pythonw
        self.label = label
        self.started = time.perf_counter()

    def update(self, done: float, total: float, message: str = "") -> None:
        if not self.enabled:
            return
        fraction = min(max(done / max(total, 1), 0.0), 1.0)
        filled = int(round(fraction * self.width))
        elapsed = time.perf_counter() - self.started
        bar = "#" * filled + "·" * (self.width - filled)
        self.stream.write(f"\r{self.label} [{bar}] {fraction * 100:5.1f}% {elapsed:5.1f}s {message[:40]:<40}")
        self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self.stream.write("\r" + " " * (self.width + 100) + "\r")
            self.stream.flush()
