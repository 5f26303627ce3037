"""The mutation run's report: per module counts, the kill rate over behaviour-changing mutants,
and every survivor with its triage (equivalent / tolerance-level, and why)."""

from __future__ import annotations

import subprocess
from collections import Counter
from pathlib import Path

KILLED = ("killed", "timeout")


def source_description(repo: Path) -> str:
    """The commit the copy was made from, and whether the checkout had uncommitted changes."""
    try:
        head = subprocess.run(["git", "-C", str(repo), "log", "-1", "--format=%h %s"], capture_output=True, text=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(repo), "status", "--porcelain"], capture_output=True, text=True).stdout.strip()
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
    lines = ["| module | mutants | run | killed | timeout | survived | equivalent | tolerance | untriaged | killed of behaviour-changing |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for module in chosen:
        c = tally(by_module.get(module, []), triage)
        lines.append(f"| {module} | {generated[module]} | {c['run']} | {c['killed']} | {c['timeout']} | {c['survived']} | "
                     f"{c['equivalent']} | {c['tolerance']} | {c['untriaged']} | {rate(c)} |")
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
    kernels = f"{args.kernel_sample} per kernel module" if args.kernel_total is None else f"{args.kernel_total} over the kernel modules"
    lines = [
        "# Mutation run",
        "",
        f"Code: `{source}`; seed {args.seed}; every mutant of the SPEC algorithm "
        f"modules, a sample of {args.sample} per other core module and {kernels}.",
        "",
        f"**{total['run']} run of {sum(len(m) for m in chosen.values())} chosen ({sum(generated.values())} generated); "
        f"killed {total['killed']} + {total['timeout']} by timeout; survived {total['survived']} "
        f"({total['equivalent']} equivalent, {total['tolerance']} tolerance-level, {total['untriaged']} untriaged); "
        f"behaviour-changing {total['behaviour_changing']}, of which killed {rate(total)}.**",
        "",
        *_module_table(chosen, generated, by_module, triage),
        "",
        "## Survivors",
        "",
    ]
    for r in sorted((r for r in results if r["status"] == "survived"), key=lambda r: r["mutant"]):
        verdict = triage.get(r["id"], {"class": "untriaged", "why": ""})
        lines.append(f"- `{r['mutant']}` — **{verdict['class']}**: {verdict['why']} (`{r['id']}`)")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
