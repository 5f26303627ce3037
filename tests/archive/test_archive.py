"""Whole archives: `average --jobs N` and `--resume` against `--jobs 1`, a run killed
with SIGKILL and resumed, bad files on a worker, the record check, the streamed report."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from mocap_studio.archive.fingerprint import group_fingerprint
from mocap_studio.archive.group_task import GroupOutcome
from mocap_studio.archive.record import RECORD_NAME, kept_part, output_settings, write_group
from mocap_studio.archive.report_parts import ReportParts
from mocap_studio.archive.runner import OrderedLines
from mocap_studio.core.bvh import read_bvh, write_bvh
from mocap_studio.core.parameters import AveragingParameters
from mocap_studio.core.report import FIGURES_3D, summary, summary_3d
from support.archive_support import (
    ALL,
    assert_same_outputs,
    average,
    average_command,
    averaged_groups,
    copy_dataset,
    kept_groups,
    read_report,
    run_env,
    threads_here,
    write_broken_dataset,
)
from support.processes import alive, children_of, is_pool_worker
from support.synthetic import synthetic_group


def test_jobs_2_gives_the_templates_and_report_of_jobs_1_with_lines_in_group_order(demo_average, tmp_path):
    dataset, reference, _ = demo_average
    out = tmp_path / "out"
    proc = average(dataset, out, "--jobs", "2")
    assert_same_outputs(out, reference)
    assert "2 worker processes" in proc.stdout
    assert averaged_groups(proc.stdout) == [g["path"] for g in read_report(reference)["groups"]]


def records(out: Path) -> list[str]:
    return sorted(p.parent.relative_to(out).as_posix() for p in out.rglob(RECORD_NAME))


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads the worker processes from /proc")
def test_a_run_killed_with_sigkill_and_resumed_gives_the_uninterrupted_result(demo_average, tmp_path):
    dataset, reference, _ = demo_average
    out = tmp_path / "out"
    proc = subprocess.Popen(
        average_command(dataset, out, "--jobs", "2"),
        env=run_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    workers: set[int] = set()
    while proc.poll() is None and len(records(out)) < 2:
        workers.update(children_of(proc.pid))
        time.sleep(0.005)
    if proc.poll() is not None:
        pytest.skip("the run finished before two groups were done: nothing to kill")
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    deadline = time.monotonic() + 30
    while any(alive(w) for w in workers) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert workers and not any(alive(w) for w in workers), "worker processes outlived their killed parent"
    done = records(out)
    resumed = average(dataset, out, "--jobs", "2", "--resume")
    groups = [g["path"] for g in read_report(reference)["groups"]]
    assert kept_groups(resumed.stdout) == [g for g in groups if g in done]
    assert averaged_groups(resumed.stdout) == [g for g in groups if g not in done]
    assert_same_outputs(out, reference)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads the worker processes from /proc")
def test_a_worker_killed_under_the_run_ends_it_with_one_line_and_resume_finishes(demo_average, tmp_path):
    dataset, reference, _ = demo_average
    out = tmp_path / "out"
    proc = subprocess.Popen(
        average_command(dataset, out, "--jobs", "2"),
        env=run_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    while proc.poll() is None and not (workers := [c for c in children_of(proc.pid) if is_pool_worker(c)]):
        time.sleep(0.005)
    if workers:
        time.sleep(0.5)
        os.kill(workers[-1], signal.SIGKILL)  # as the out-of-memory killer would
    _, stderr = proc.communicate()
    if proc.returncode == 0:
        pytest.skip("the run finished before a worker could be killed")
    assert proc.returncode == 2 and "Traceback" not in stderr
    assert len(stderr.strip().splitlines()) == 1 and "worker process ended abruptly" in stderr
    average(dataset, out, "--jobs", "2", "--resume")
    assert_same_outputs(out, reference)


def test_a_changed_recording_is_redone_and_an_unchanged_one_is_not(demo_average, tmp_path):
    dataset, reference, _ = demo_average
    data = copy_dataset(dataset, tmp_path / "data")
    out = tmp_path / "out"
    shutil.copytree(reference, out)  # records name files relative to the root: a copied archive resumes
    changed = data / "kicks" / "yoko_geri_left" / "sample3.bvh"
    recording = read_bvh(changed)
    recording.motion[10, 5] += 1.0
    write_bvh(recording, changed)
    touched = data / "punches" / "tsuki_right" / "sample0.bvh"
    os.utime(touched, ns=(time.time_ns(), time.time_ns()))  # a new time, the same content
    proc = average(data, out, "--jobs", "1", "--resume")
    groups = [g["path"] for g in read_report(reference)["groups"]]
    assert averaged_groups(proc.stdout) == ["kicks/yoko_geri_left"]
    assert kept_groups(proc.stdout) == [g for g in groups if g != "kicks/yoko_geri_left"]
    alone = tmp_path / "alone"
    average(data / "kicks" / "yoko_geri_left", alone, "--jobs", "1")
    for name in ("template_la.bvh", "template_na.bvh", "template_la.csv", "template_na.csv"):
        assert (out / "kicks" / "yoko_geri_left" / name).read_bytes() == (alone / name).read_bytes()
        assert (out / "kicks" / "yoko_geri_left" / name).read_bytes() != (
            reference / "kicks" / "yoko_geri_left" / name
        ).read_bytes()
    before, after = (
        next(g for g in read_report(o)["groups"] if g["path"] == "kicks/yoko_geri_left") for o in (reference, out)
    )
    assert before["channels"] != after["channels"]


@pytest.fixture()
def broken_dataset(tmp_path) -> Path:
    return write_broken_dataset(tmp_path / "data")


def test_a_group_with_a_bad_file_fails_on_a_worker_and_the_others_finish(broken_dataset, tmp_path):
    serial = average(broken_dataset, tmp_path / "serial", "--jobs", "1", *ALL, expect=1)
    pooled = average(broken_dataset, tmp_path / "pooled", "--jobs", "2", *ALL, expect=1)
    assert "2 worker processes" in pooled.stdout
    report = read_report(tmp_path / "pooled")
    assert report == read_report(tmp_path / "serial")
    groups = {g["path"]: g for g in report["groups"]}
    assert groups["kicks/broken"]["errors"][0]["file"] == "kicks/broken/sample2.bvh"
    assert "at least 2" in groups["stances/alone"]["errors"][0]["message"]
    assert groups["kicks/clean"]["channels"] and groups["kicks/clean"]["errors"] == []
    assert sorted(pooled.stderr.splitlines()) == sorted(serial.stderr.splitlines())
    assert not (tmp_path / "pooled" / "kicks" / "broken").exists()
    assert (tmp_path / "pooled" / "kicks" / "clean" / RECORD_NAME).exists()


def one_group_record(tmp_path) -> tuple[Path, Path, dict, list[dict]]:
    root = tmp_path / "data"
    for i, rec in enumerate(synthetic_group(3)):
        write_bvh(rec, root / "g" / f"sample{i}.bvh")
    inputs = group_fingerprint(root / "g", root)
    settings = output_settings(AveragingParameters(), csv=False, skip_bad_files=False)
    part = {"path": "g", "channels": [{"name": "Arm.Rz", "rmsd_la": 1.5}], "errors": []}
    out = tmp_path / "out"
    write_group(out, GroupOutcome(0, "g", part, inputs, {"template_la.bvh": b"a template"}), settings)
    return root, out, settings, inputs


def test_a_record_is_kept_only_while_inputs_settings_and_outputs_are_unchanged(tmp_path):
    root, out, settings, inputs = one_group_record(tmp_path)
    assert kept_part(out, "g", group_fingerprint(root / "g", root), settings)["channels"][0]["rmsd_la"] == 1.5
    other = output_settings(AveragingParameters(dba_iterations=49), csv=False, skip_bad_files=False)
    assert kept_part(out, "g", inputs, other) is None
    assert kept_part(out, "g", inputs, {**settings, "csv": True}) is None
    assert kept_part(out, "h", inputs, settings) is None
    (root / "g" / "sample3.bvh").write_bytes((root / "g" / "sample0.bvh").read_bytes())  # a new recording
    assert kept_part(out, "g", group_fingerprint(root / "g", root), settings) is None
    (root / "g" / "sample3.bvh").unlink()
    (out / "g" / "template_la.bvh").write_bytes(b"edited by hand")
    assert kept_part(out, "g", inputs, settings) is None
    (out / "g" / "template_la.bvh").unlink()
    assert kept_part(out, "g", inputs, settings) is None
    (out / "g" / RECORD_NAME).write_text("{not json")
    assert kept_part(out, "g", inputs, settings) is None


def test_the_streamed_report_is_the_json_of_the_whole_report(demo_average, tmp_path):
    _, reference, _ = demo_average
    report = json.loads((reference / "report.json").read_text(encoding="utf-8"))
    parts = ReportParts()
    for index in reversed(range(len(report["groups"]))):  # in any order: written in group order
        parts.add(index, report["groups"][index])
    assert parts.summary() == summary(report["groups"])
    assert report["summary_3d"] and parts.joint_cells.summary() == summary_3d(report["groups"])
    frame = {k: None if k in ("groups", "summary", "summary_3d") else v for k, v in report.items()}  # as report_frame
    parts.write_report(tmp_path / "report.json", frame)
    parts.close()
    expected = json.dumps(report, indent=2, allow_nan=False) + "\n"
    assert (tmp_path / "report.json").read_text(encoding="utf-8") == expected


def joints_part(path: str, joints: list[str], templates: dict[str, float | None], failed=False) -> dict:
    """A group's report part with what the 3D summary reads: its templates and per-joint figures."""
    if failed:
        return {"path": path, "channels": [], "errors": [{"message": "bad"}]}
    rng = np.random.default_rng(len(path) * 7 + len(joints))
    entries = [
        {
            "name": j,
            **{
                t: {f: (None if v is None else float(rng.uniform(0, 10))) for f in FIGURES_3D}
                for t, v in templates.items()
            },
        }
        for j in joints
    ]
    return {
        "path": path,
        "channels": [{"name": "c", "rmsd_la": 1.0}],
        "errors": [],
        "errors_3d": {t: {} for t in templates},
        "joints": entries,
    }


def test_the_3d_summary_from_parts_is_core_reports_over_mixed_skeletons():
    groups = [  # two producers' joints in other orders, a template missing in one, a value missing, a failure
        joints_part("suit/a", ["Hips", "Spine", "Head"], {"la": 1, "na": 1, "medoid": 1}),
        joints_part("bandai/b", ["Head", "Hips", "Toe"], {"la": 1, "la-rot": 1, "medoid": None}),
        joints_part("bad/c", [], {}, failed=True),
        joints_part("suit/d", ["Spine", "Hips", "Head", "Neck"], {"na": 1, "na-rot": 1}),
    ]
    parts = ReportParts()
    for index in (3, 1, 0, 2):
        parts.add(index, groups[index])
    measured = parts.joint_cells.summary()
    parts.close()
    assert list(measured) == ["la", "na", "la-rot", "na-rot", "medoid"]
    assert measured == summary_3d(groups)


def test_lines_of_groups_finishing_in_any_order_come_out_in_group_order():
    seen = []
    lines = OrderedLines(seen.append, lambda group, text: seen.append(f"{group}: {text}"))
    for index in (2, 0, 3, 1, 5, 4):
        lines.add(index, f"group {index}", [(f"g{index}", "duplicate")] if index == 3 else [])
    assert seen == [*(f"group {i}" for i in range(3)), "g3: duplicate", *(f"group {i}" for i in range(3, 6))]


def test_a_pool_worker_gets_its_share_of_the_cores_and_one_blas_thread():
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from mocap_studio.archive.worker_setup import worker_pool

    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(1, mp_context=context) as pool:  # without the initializer: BLAS as it comes
        untouched = pool.submit(threads_here).result()
    with worker_pool(1, 1) as pool:
        assert pool.submit(threads_here).result() == (1, [1], [1])
    if (os.cpu_count() or 1) > 1:  # one core: BLAS has one thread anyway, and the check could not fail
        assert untouched[1] != [1]


def test_scheduler_without_dask_says_how_to_install_it(monkeypatch, capsys, broken_dataset, tmp_path):
    from mocap_studio.cli.main import main

    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    assert main(["average", str(broken_dataset), "--out", str(tmp_path / "o"), "--scheduler", "local"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'pip install "mocap-studio[cluster]"' in err[0]


@pytest.mark.parametrize(
    "args", [("--jobs", "0"), ("--jobs", "two"), ("--jobs", "2", "--scheduler", "tcp://127.0.0.1:1")]
)
def test_bad_archive_options_exit_2_with_one_line(broken_dataset, tmp_path, args):
    proc = subprocess.run(
        [sys.executable, "-m", "mocap_studio", "average", str(broken_dataset), "--out", str(tmp_path / "o"), *args],
        env=run_env(),
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr


def _average_and_count_compiles(group: str) -> tuple[int, int]:
    from mocap_studio.archive.engine_adapter import average_one
    from mocap_studio.archive.worker_setup import kernel_compiles
    from mocap_studio.core.dataset import load_group

    assert not average_one(load_group(group), AveragingParameters(), skip_bad_files=False).failed
    return kernel_compiles()


def test_a_fresh_worker_loads_every_kernel_from_numbas_cache(tmp_path):
    from mocap_studio.archive.worker_setup import worker_pool

    group = tmp_path / "g"
    for i, rec in enumerate(synthetic_group(4)):
        write_bvh(rec, group / f"sample{i}.bvh")
    for _ in range(2):  # the first may compile (a cold cache) and write the cache; the second must not
        with worker_pool(1, 1) as pool:
            compiled, loaded = pool.submit(_average_and_count_compiles, str(group)).result()
    assert compiled == 0 and loaded > 0


def test_every_method_and_lcac_auto_on_workers_give_the_engines_own_templates_and_report(demo_dataset, tmp_path):
    """The yardstick is the engine called here, not the archive: each group's report part and
    template files as `core.engine` and `core.report` make them in this process."""
    from mocap_studio.coaching.feedback import feedback_report
    from mocap_studio.core.dataset import load_group
    from mocap_studio.core.engine import average_group
    from mocap_studio.core.group_input import GroupInput
    from mocap_studio.core.methods import TEMPLATE_DECIMALS, template_file_name
    from mocap_studio.core.report import group_report

    data = tmp_path / "data"
    for group in ("kicks/yoko_geri_left", "punches/tsuki_right", "stances/kiba_dachi"):
        shutil.copytree(demo_dataset / group, data / group)
    out = tmp_path / "out"
    options = ("--methods", "all", "--lcac", "auto", "--jobs", "2")
    average(data, out, *options)
    parameters = AveragingParameters(methods=("la", "na", "la-rot", "na-rot"), lcac="auto", channel_set="paper16")
    report = read_report(out)
    assert report["method"] == "all" and report["summary_3d"]
    for part in report["groups"]:
        result = average_group(GroupInput.from_group(load_group(data / part["path"], data)), parameters)
        expected = {k: v for k, v in group_report(result).items() if k != "timing"}
        expected["feedback"] = feedback_report(result)  # against NA-rot, the default
        assert part == json.loads(json.dumps(expected)), part["path"]
        for method in result.methods:
            written = out / part["path"] / template_file_name(method, "bvh")
            write_bvh(result.template(method), tmp_path / "expected.bvh", precision=TEMPLATE_DECIMALS)
            assert written.read_bytes() == (tmp_path / "expected.bvh").read_bytes(), written
    assert {p.name for p in (out / "kicks" / "yoko_geri_left").iterdir()} >= {
        "template_la.bvh",
        "template_na.bvh",
        "template_la_rot.bvh",
        "template_na_rot.bvh",
        "template_la.csv",
    }
