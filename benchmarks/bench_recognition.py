"""Recognition on real recordings: accuracy under honest protocols, and speed beside a peer.

    python benchmarks/bench_recognition.py [--part shorin|bandai|demo|methods|chosen|speed|all] [--method la]

- shorin: Shorin-Ryu kicks (``--classes geri``): leave-one-out in each session for every named
  feature set and template mode; across sessions (1 → 2, 2 → 1) three ways, kept apart:
  (a) settings chosen on the training session alone (``choose_options``: leave-one-out there,
  highest accuracy, then the largest own-class separation), (b) the settings fixed beforehand on
  the development data (the demo and Bandai Namco), (c) every other setting, for reference only
  (it was looked at on the test session).
- bandai: Bandai Namco's ten actions in 15 styles (folders with 1–2 takes reported apart),
  leave-one-style-out, with the confusion matrix. These recordings chose the travel weight and
  the template mode of ``body``: figures on data used to choose settings.
- demo: leave-one-out on the generated demo dataset (six techniques, three with the arms).
- methods: every template method (every registered method: LA, NA and the rotation-space LA-rot,
  NA-rot) with every feature set: across sessions both ways, and Bandai Namco leave-one-style-out
  with one template per class and style (``set``: most styles hold one take, so mostly the take
  itself) and per class (``class``: the other 14 styles averaged). For reference: read on the
  test data, not a way to choose.
- chosen: the honest figures with every method among the candidates: across sessions with the
  settings chosen on the training session alone, and Bandai Namco leave-one-style-out with the
  settings chosen for each held-out style on the other 14 (``nested_leave_one_set_out``).
- speed: one recording against 12 templates (warm, the recording's features included) and
  leave-one-out over a 120-recording session, wall and CPU time (the machine is shared); the DTW
  part beside dtw-python on the same feature sequences.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

from mocap_studio.core.bvh import read_bvh
from mocap_studio.core.methods import method_keys
from mocap_studio.recognition.classifier import (
    Recogniser,
    TemplateCache,
    cross_set,
    feature_set,
    leave_one_out,
    leave_one_set_out,
    load_labelled_set,
)
from mocap_studio.recognition.options import FEATURE_SETS
from mocap_studio.recognition.report import confusion_table
from mocap_studio.recognition.selection import choose_options, default_candidates, nested_leave_one_set_out

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"
SHORIN = DATA / "shorin_ryu"
BANDAI = DATA / "bandai_namco_1"
TEN_ACTIONS = "^(bow|bye|byebye|dash|guide|run|walk|walk-back|walk-left|walk-right)$"
BANDAI_STYLE = r"_([a-z-]+)_\d+\.bvh$"
DEVELOPMENT_CHOICE = ("body", "knn")  # fixed on the demo and Bandai Namco before the sessions were crossed


def pct(value: float) -> str:
    return "—" if value != value else f"{100 * value:.1f}"  # NaN: not run


def shorin(method: str) -> None:
    sessions = _sessions()
    cache = TemplateCache()
    candidates = default_candidates(method)
    print("\n### Shorin-Ryu kicks: leave-one-out in each session (all settings)\n")
    print("| settings | session 1 | session 2 |\n|---|---|---|")
    for name, options in candidates.items():
        row = [pct(leave_one_out(s, options, cache=cache).accuracy) for s in sessions]
        print(f"| {name} | {' | '.join(row)} |")
    print("\n### Shorin-Ryu kicks across sessions\n")
    print("| train → test | settings | how chosen | accuracy % | median margin |\n|---|---|---|---|---|")
    fixed = feature_set(DEVELOPMENT_CHOICE[0], method=method, templates=DEVELOPMENT_CHOICE[1])
    selections = []
    for a, b in ((0, 1), (1, 0)):
        train, test = sessions[a], sessions[b]
        selection = choose_options(train, candidates, cache=cache)
        for label, how, options in (
            (selection.chosen, f"on session {a + 1} alone (leave-one-out)", selection.options),
            ("/".join(DEVELOPMENT_CHOICE), "on the demo and Bandai Namco", fixed),
        ):
            e = cross_set(train, test, options, cache=cache)
            print(
                f"| {a + 1} → {b + 1} | {label} | {how} | {pct(e.accuracy)} | {e.margin_summary()['median_correct']:.2f} |"
            )
        selections.append(f"session {a + 1}: {selection.describe()}")
    print("\n```\n" + "\n".join(selections) + "\n```")
    print("\nFor reference only (every setting on the test sessions; not a way to choose one):\n")
    print("| settings | 1 → 2 | 2 → 1 |\n|---|---|---|")
    for name, options in candidates.items():
        row = [pct(cross_set(sessions[a], sessions[b], options, cache=cache).accuracy) for a, b in ((0, 1), (1, 0))]
        print(f"| {name} | {' | '.join(row)} |")


def bandai(method: str) -> None:
    data = load_labelled_set(BANDAI, TEN_ACTIONS, sets=BANDAI_STYLE)
    cache = TemplateCache()
    print(f"\n### Bandai Namco, ten actions × 15 styles ({len(data.items)} recordings), leave-one-style-out\n")
    print("| settings | accuracy % | median margin | seconds |\n|---|---|---|---|")
    best = None
    for name in ("paper", "improved", "legs", "body"):
        for mode in ("set", "knn"):
            t0 = time.perf_counter()
            e = leave_one_set_out(data, feature_set(name, method=method, templates=mode), cache=cache)
            seconds = time.perf_counter() - t0
            print(
                f"| {name}/{mode} | {pct(e.accuracy)} | {e.margin_summary()['median_correct']:.2f} | {seconds:.0f} |",
                flush=True,
            )
            if (name, mode) == DEVELOPMENT_CHOICE:
                best = e
    print(
        f"\nConfusion of {'/'.join(DEVELOPMENT_CHOICE)} (rows true, columns assigned):\n\n```\n"
        f"{confusion_table(best.classes, best.confusion)}\n```"
    )
    everything = load_labelled_set(BANDAI, sets=BANDAI_STYLE)
    e = leave_one_set_out(
        everything, feature_set(*DEVELOPMENT_CHOICE[:1], templates=DEVELOPMENT_CHOICE[1]), cache=cache
    )
    small = sorted({i.true for i in e.absent} | {i.true for i in e.items if i.true not in data.classes})
    print(
        f"\nAll 16 folders ({len(everything.items)} recordings), same settings: {pct(e.accuracy)}% of the "
        f"{len(e.items)} counted; {len(e.absent)} recordings of classes absent from their fold's training "
        f"(the one- and two-take folders {', '.join(small)}) reported apart."
    )


def demo(method: str) -> None:
    from mocap_studio.core.demo_data import write_demo_dataset

    with tempfile.TemporaryDirectory() as folder:
        data = load_labelled_set(write_demo_dataset(Path(folder) / "demo"))
        print(f"\n### Demo dataset ({', '.join(data.classes)}), leave-one-out\n")
        print("| settings | accuracy % |\n|---|---|")
        for name, options in default_candidates(method).items():
            print(f"| {name} | {pct(leave_one_out(data, options).accuracy)} |")


def _sessions():
    return [load_labelled_set(SHORIN / f"session{i}", "geri") for i in (1, 2)]


def methods(method: str, which: tuple[str, ...] | None = None, with_bandai: bool = True) -> None:
    sessions, styles = _sessions(), load_labelled_set(BANDAI, TEN_ACTIONS, sets=BANDAI_STYLE)
    cache = TemplateCache()
    print("\n### Every template method with every feature set (reference only: read on the test data)\n")
    print("| method | features | 1 → 2 % | 2 → 1 % | Bandai, per class and style % | Bandai, per class % | seconds |")
    print("|---|---|---|---|---|---|---|")
    for m in which or method_keys():
        for name in FEATURE_SETS:
            t0 = time.perf_counter()
            across = [
                cross_set(sessions[a], sessions[1 - a], feature_set(name, method=m), cache=cache).accuracy
                for a in (0, 1)
            ]
            bandai_figures = [
                leave_one_set_out(styles, feature_set(name, method=m, templates=mode), cache=cache).accuracy
                for mode in ("set", "class")
                if with_bandai
            ]
            bandai_figures += [float("nan")] * (2 - len(bandai_figures))  # not run (--sessions-only)
            cells = " | ".join(pct(v) for v in across + bandai_figures)
            print(f"| {m} | {name} | {cells} | {time.perf_counter() - t0:.0f} |", flush=True)


def chosen(method: str) -> None:
    """Settings chosen without the test data, every method among the candidates."""
    candidates = default_candidates(methods=method_keys())
    cache = TemplateCache(share_distances=True)
    sessions = _sessions()
    print(f"\n### Settings chosen without the test data ({len(candidates)} candidates: {', '.join(candidates)})\n")
    print("| train → test | chosen | how | accuracy % | median margin | seconds |\n|---|---|---|---|---|---|")
    described = []
    for a in (0, 1):
        t0 = time.perf_counter()
        selection = choose_options(sessions[a], candidates, cache=cache)
        e = cross_set(sessions[a], sessions[1 - a], selection.options, cache=cache)
        print(
            f"| {a + 1} → {2 - a} | {selection.chosen} | {selection.protocol} on session {a + 1} | {pct(e.accuracy)} | "
            f"{e.margin_summary()['median_correct']:.2f} | {time.perf_counter() - t0:.0f} |",
            flush=True,
        )
        described.append(f"session {a + 1}: {selection.describe()}")
    print("\n```\n" + "\n".join(described) + "\n```")
    t0 = time.perf_counter()
    styles = load_labelled_set(BANDAI, TEN_ACTIONS, sets=BANDAI_STYLE)
    nested = nested_leave_one_set_out(styles, candidates, cache=cache)
    print(
        f"\nBandai Namco, each style held out and classified with the settings chosen by leave-one-style-out on "
        f"the other 14: **{pct(nested.accuracy)}%** ({sum(i.correct for i in nested.items)} of {len(nested.items)}), "
        f"median margin {nested.margin_summary()['median_correct']:.2f}, {time.perf_counter() - t0:.0f} s"
    )
    choices = Counter(f["chosen"] for f in nested.folds)
    print("chosen per held-out style: " + ", ".join(f"{name} ×{n}" for name, n in choices.most_common()))
    print(
        "per style: " + ", ".join(f"{f['set']} {f['correct']}/{f['recordings']} ({f['chosen']})" for f in nested.folds)
    )
    print(f"\n```\n{confusion_table(nested.classes, nested.confusion)}\n```")


def _best_of(repeats: int, run) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run()
        times.append(time.perf_counter() - t0)
    return min(times)


def speed(method: str) -> None:
    from dtw import dtw

    from mocap_studio.recognition.evaluation import decide
    from mocap_studio.recognition.labelled import Measured

    train = load_labelled_set(SHORIN / "session1")  # 12 classes × 10
    probe_path = SHORIN / "session2" / "yoko_geri_left" / "sample3.bvh"
    print("\n### Speed (warm, best of 5; this 2-core machine is shared)\n")
    print(
        "| what | ours, all of it | ours, the DTWs | dtw-python, the same DTWs | ratio (DTW) |\n|---|---|---|---|---|"
    )
    for name in ("paper", "body"):
        options = feature_set(name, method=method)
        recogniser = Recogniser(train, options)
        recogniser.classify(read_bvh(probe_path))  # warm the kernels
        recordings = [read_bvh(probe_path) for _ in range(5)]  # fresh: features are measured again
        total = _best_of(5, lambda: recogniser.classify(recordings.pop()))
        sequence = Measured(read_bvh(probe_path), recogniser.templates[0].roles).features(options)
        ours = _best_of(5, lambda: decide(sequence, recogniser.templates, options))
        theirs = _best_of(
            3,
            lambda: [
                dtw(sequence, t.features(options), step_pattern="symmetric2", distance_only=True)
                for t in recogniser.templates
            ],
        )
        print(
            f"| one recording vs {len(recogniser.templates)} templates, {name} | {1000 * total:.1f} ms | "
            f"{1000 * ours:.2f} ms | {1000 * theirs:.2f} ms | {theirs / ours:.1f}× |"
        )
    for name, mode in (("paper", "set"), ("body", "set"), ("body", "knn")):
        t0, c0 = time.perf_counter(), time.process_time()
        e = leave_one_out(train, feature_set(name, method=method, templates=mode))
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        print(
            f"| leave-one-out, {len(e.items)} recordings, {name}/{mode}, templates made afresh | "
            f"{wall:.1f} s wall, {cpu:.1f} s CPU ({pct(e.accuracy)}%) | | | |"
        )
    print(f"\nload average during the run: {', '.join(f'{v:.1f}' for v in os.getloadavg())} (2 cores)")


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument(
        "--part", default="all", choices=("shorin", "bandai", "demo", "methods", "chosen", "speed", "all")
    )
    parser.add_argument("--method", default="la", help="the averaging method of the templates")
    parser.add_argument(
        "--methods", default=",".join(method_keys()), help="methods part: the template methods, comma-separated"
    )
    parser.add_argument(
        "--sessions-only", action="store_true", help="methods part: across sessions only, no Bandai Namco"
    )
    args = parser.parse_args()
    if not SHORIN.is_dir() or not BANDAI.is_dir():
        print(f"skipped: {DATA} not found (the shared/ data folder is absent)")
        return 0
    which = tuple(m.strip() for m in args.methods.split(",") if m.strip())
    parts = {
        "shorin": shorin,
        "bandai": bandai,
        "demo": demo,
        "methods": lambda m: methods(m, which, not args.sessions_only),
        "chosen": chosen,
        "speed": speed,
    }
    for name, run in parts.items():
        if args.part in (name, "all"):
            run(args.method)
            sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
