"""Fuzz the command line on mutated real files: `info`, `average` and `compare`, run
in-process, end with exit 0, 1 or 2 and clear one-line messages, never a traceback; what `average`
writes is complete and readable."""

from __future__ import annotations

import io
import json
import tempfile
import warnings
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mocap_studio.cli.main import main
from mocap_studio.core.bvh import read_bvh
from mocap_studio.core.csvio import read_csv
from mocap_studio.core.dataset import OUTPUT_MARKER
from support.fuzz_support import (  # noqa: F401
    SHARED_DATA,
    apply_mutations,
    count,
    fuzz_counts,
    fuzz_examples,
    mutation_lists,
    trimmed,
)

pytestmark = pytest.mark.usefixtures("fuzz_counts")
SUITE = "cli: mutated real files"
GROUPS = ("shorin_ryu/session1/mae_geri_left", "bandai_namco_1/kick")


def real_group_texts(frames: int = 30) -> list[list[str]]:
    """Three recordings of a real group of each dataset, trimmed, as text."""
    groups = []
    for group in GROUPS:
        files = sorted((SHARED_DATA / group).glob("*.bvh"))[:3]
        if len(files) < 2:
            continue
        groups.append([trimmed(f.read_text(encoding="utf-8"), frames) for f in files])
    if not groups:
        pytest.skip(f"real recordings not found at {SHARED_DATA}")
    return groups


def run_cli(args: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err), warnings.catch_warnings():
        warnings.simplefilter("error")  # a numerical warning reaching the user is a leak too
        try:
            code = main(args)
        except SystemExit as exc:  # argparse
            code = exc.code
    return code, out.getvalue(), err.getvalue()


def check_outcome(command: str, code: int, stdout: str, stderr: str, out: Path) -> None:
    assert code in (0, 1, 2), (code, stderr)
    lines = stderr.strip().splitlines()
    if code == 2:
        assert len(lines) == 1 and lines[0].startswith("mocap-studio"), stderr
    elif code == 1:
        assert command == "average" and lines and all(line.startswith("mocap-studio average: ") for line in lines), (
            stderr
        )
    if command == "info-json" and code == 0:
        json.loads(stdout)
    if command == "average":
        check_average_outputs(out)
    count(SUITE, f"exit {code}")


def check_average_outputs(out: Path) -> None:
    """Every file `average` left is complete: templates read back, the report is JSON."""
    for path in out.rglob("*"):
        if path.name in ("report.json", OUTPUT_MARKER):  # the marker: these are templates (not a dataset)
            json.loads(path.read_text(encoding="utf-8"))
        elif path.suffix == ".bvh":
            template = read_bvh(path)
            if path.with_suffix(".csv").exists():
                read_csv(path.with_suffix(".csv"), template.skeleton)
        elif path.name == "group_record.json":  # beside the templates of a group that worked
            assert json.loads(path.read_text(encoding="utf-8"))["outputs"]
        elif path.is_file():
            assert path.suffix == ".csv", f"unexpected output {path}"
    assert not list(out.rglob("*.part"))


FUZZ = settings(
    max_examples=fuzz_examples(60),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


@FUZZ
@given(
    st.sampled_from(["info", "info-json", "average", "compare"]),
    st.integers(0, 1),
    st.integers(0, 2),
    mutation_lists(),
    st.sampled_from(["la", "na", "both"]),
)
def test_cli_on_mutated_real_files(command, which_group, which_file, mutations, method):
    groups = real_group_texts()
    texts = list(groups[which_group % len(groups)])
    which_file %= len(texts)
    count(SUITE, "cases")
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        group = folder / "data" / "group"
        group.mkdir(parents=True)
        for i, text in enumerate(texts):
            data = text.encode()
            if i == which_file:
                data = apply_mutations(data, mutations)
            (group / f"sample{i}.bvh").write_bytes(data)
        mutated = group / f"sample{which_file}.bvh"
        out = folder / "out"
        args = {
            "info": ["info", str(mutated)],
            "info-json": ["info", str(folder / "data"), "--json"],
            "average": [
                "average",
                str(folder / "data"),
                "--method",
                method,
                "--out",
                str(out),
                "--report",
                str(out / "report.json"),
                "--csv",
                "--quiet",
            ],
            "compare": ["compare", str(group / f"sample{(which_file + 1) % len(texts)}.bvh"), str(mutated)],
        }[command]
        check_outcome(command, *run_cli(args), out)
