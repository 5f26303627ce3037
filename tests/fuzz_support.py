"""How many cases the fuzz and kill suites try: few in CI, more on demand.

``MOCAP_FUZZ_EXAMPLES=5000 python -m pytest tests/test_fuzz_*.py`` runs every property with
5000 examples (the kill harness with a tenth as many kills).
"""

from __future__ import annotations

import os


def fuzz_examples(default: int) -> int:
    value = os.environ.get("MOCAP_FUZZ_EXAMPLES")
    return max(1, int(value)) if value else default
