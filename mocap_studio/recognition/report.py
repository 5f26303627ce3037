"""Text layout of a confusion matrix as in the paper's Table 2 (rows true, columns assigned)."""

from __future__ import annotations

import numpy as np


def class_caption(label: str) -> tuple[str, str]:
    """Two header lines: 'mae_geri_left' -> ('mae geri', 'left'), as the paper wraps its columns."""
    words = label.replace("_", " ").split()
    if len(words) <= 1:
        return (label, "")
    return (" ".join(words[:-1]), words[-1])


def confusion_table(classes: list[str], confusion: np.ndarray) -> str:
    """Zero cells are left blank, as in the paper."""
    row_names = [label.replace("_", " ") for label in classes]
    first = max(len(n) for n in row_names) + 2
    captions = [class_caption(label) for label in classes]
    width = max(6, *(len(part) for caption in captions for part in caption)) + 2
    header1 = " " * first + "".join(c[0].rjust(width) for c in captions)
    header2 = " " * first + "".join(c[1].rjust(width) for c in captions)
    lines = [header1.rstrip(), header2.rstrip()]
    for name, row in zip(row_names, confusion):
        cells = "".join((str(int(v)) if v else "").rjust(width) for v in row)
        lines.append((name.ljust(first) + cells).rstrip())
    return "\n".join(lines)
