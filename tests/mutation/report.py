"""The mutation run's report: per module counts, the kill rate over behaviour-changing mutants,
and every survivor with its triage (equivalent / tolerance-level, and why)."""

from __future__ import annotations

import subprocess
from collections import Counter
from pathlib import Path

KILLED = ("killed", "timeout")
# the mutants the first review found the old suite letting through, by id
NAMED = [
    ("LCAC: its DTW alignment loop deleted", ["core/lcac.py:last_chance_correction:delete:428bebea"]),
    (
        "LCAC: its median filter deleted (sine, cosine)",
        ["core/lcac.py:last_chance_correction:delete:a4c89bd9", "core/lcac.py:last_chance_correction:delete:88704aed"],
    ),
    (
        "LCAC: the `k == reference` test deleted (the test, its `continue`)",
        ["core/lcac.py:last_chance_correction:delete:e5998918", "core/lcac.py:last_chance_correction:delete:71db80a8"],
    ),
    ("outlier rule: its loop deleted", ["core/flagging.py:outlier_flags:delete:3820b61b"]),
    ("template-jump rule deleted", ["core/flagging.py:residual_jump_flags:delete:3f49e0a5"]),
    ("`angular_difference` folds at 216° instead of 180°", ["core/angles.py:angular_difference:constant:e65506ec"]),
    ("Table 1's SD with `ddof=2`", ["core/metrics.py:summarize:constant:d7c174ee"]),
    (
        "a one-frame resampling target (`== 2`, `!= 1`, the branch deleted, `or` → `and`)",
        [
            "core/preprocessing.py:resample_indices:constant:36181dea",
            "core/preprocessing.py:resample_indices:compare:ea3d6da2",
            "core/preprocessing.py:resample_indices:delete:9ba47e7b",
            "core/preprocessing.py:resample_indices:boolop:ec0145a9",
        ],
    ),
    ("NA's loop over the wrong axis (`range(arr.shape[1])`)", ["core/na.py:na_average_many:constant:e7844dfa"]),
    (
        "the session's fallback write (the primary branch deleted, its `try` deleted, the fallback call's arguments swapped)",
        [
            "review/session_store.py:SessionStore.save:delete:b23ca00d",
            "review/session_store.py:SessionStore.save:delete:996d3914",
            "review/session_store.py:SessionStore.save:swap_args:b3ae70ad",
        ],
    ),
]


def source_description(repo: Path) -> str:
    """The commit the copy was made from, and whether the checkout had uncommitted changes."""
    try:
        head = subprocess.run(
            ["git", "-C", str(repo), "log", "-1", "--format=%h %s"], capture_output=True, text=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(repo), "status", "--porcelain"], capture_output=True, text=True
        ).stdout.strip()
    except OSError:
        return "?"
    return head + (" (with uncommitted changes)" if dirty else "")


def tally(results, triage) -> Counter:
    counts = Counter()
    for r in results:
        counts["run"] += 1
        counts[r["status"]] += 1
        if r["status"] == "survived":
            counts[triage.get(r["id"], {}).get("class", "untriaged")] += 1
    counts["behaviour_changing"] = counts["run"] - counts["equivalent"]
    return counts


def rate(counts: Counter) -> str:
    killed = counts["killed"] + counts["timeout"]
    return f"{100 * killed / counts['behaviour_changing']:.1f}%" if counts["behaviour_changing"] else "—"


def _module_table(chosen, generated, by_module, triage) -> list[str]:
    lines = [
        "| module | mutants | run | killed | timeout | survived | equivalent | tolerance | untriaged | killed of behaviour-changing |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for module in chosen:
        c = tally(by_module.get(module, []), triage)
        lines.append(
            f"| {module} | {generated[module]} | {c['run']} | {c['killed']} | {c['timeout']} | {c['survived']} | "
            f"{c['equivalent']} | {c['tolerance']} | {c['untriaged']} | {rate(c)} |"
        )
    return lines


def _carried(results) -> list[str]:
    """Results taken over from an earlier run (the same mutant id, so the same change)."""
    carried = Counter(r["carried"] for r in results if r.get("carried"))
    return [
        "",
        *(
            f"{n} of these results come from the earlier run at `{commit}` (the same mutant ids)."
            for commit, n in carried.items()
        ),
    ]


def _killing_test(result: dict) -> str:
    detail = result["detail"].removeprefix("FAILED ").removeprefix("ERROR ")
    return detail.split(" - ")[0] if result["status"] == "killed" else result["status"]


def _named_table(latest: dict) -> list[str]:
    lines = ["| named by the first review | mutant | status | first failing test |", "|---|---|---|---|"]
    for label, ids in NAMED:
        for number, mutant_id in enumerate(ids):
            r = latest.get(mutant_id)
            status, test = (r["status"], _killing_test(r)) if r else ("not run", "")
            lines.append(f"| {label if number == 0 else ''} | `{mutant_id}` | {status} | `{test}` |")
    return lines


def write_report(path: Path, chosen, generated, results, triage, args) -> None:
    source_file = path.parent / "source.txt"
    source = source_file.read_text().strip() if source_file.exists() else "?"
    latest = {r["id"]: r for r in results}  # a rerun's line replaces an older one
    wanted = {m.id for mutants in chosen.values() for m in mutants}
    results = [r for r in latest.values() if r["id"] in wanted]
    by_module: dict[str, list] = {}
    for r in results:
        by_module.setdefault(r["module"], []).append(r)
    total = tally(results, triage)
    least = f" (at least {args.least} each, the rest in proportion to a module's mutants)"
    kernels = (
        f"{args.kernel_sample} per kernel module"
        if args.kernel_total is None
        else f"{args.kernel_total} over the kernel modules"
    )
    core = (
        f"{args.sample} per other core module"
        if args.core_total is None
        else f"{args.core_total} over the other core modules"
    )
    if args.core_total is not None or args.kernel_total is not None:
        kernels += least
    lines = [
        "# Mutation run",
        "",
        f"Code: `{source}`; seed {args.seed}; every mutant of the SPEC algorithm "
        f"modules, a sample of {core} and {kernels}.",
        "",
        f"**{total['run']} run of {sum(len(m) for m in chosen.values())} chosen ({sum(generated.values())} generated); "
        f"killed {total['killed']} + {total['timeout']} by timeout; survived {total['survived']} "
        f"({total['equivalent']} equivalent, {total['tolerance']} tolerance-level, {total['untriaged']} untriaged, "
        f"{total['survived'] - total['equivalent'] - total['tolerance'] - total['untriaged']} known gaps); "
        f"behaviour-changing {total['behaviour_changing']}, of which killed {rate(total)}.**",
        *_carried(results),
        "",
        *_module_table(chosen, generated, by_module, triage),
        "",
        "## The mutants the first review named",
        "",
        *_named_table(latest),
        "",
        "## Survivors",
        "",
    ]
    for r in sorted((r for r in results if r["status"] == "survived"), key=lambda r: r["mutant"]):
        verdict = triage.get(r["id"], {"class": "untriaged", "why": ""})
        lines.append(f"- `{r['mutant']}` — **{verdict['class']}**: {verdict['why']} (`{r['id']}`)")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
