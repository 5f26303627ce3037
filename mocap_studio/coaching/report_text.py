"""The feedback of a group as plain text (what `evaluate` prints), from its JSON (``GroupFeedback.to_json``),
so that a report written earlier reads the same as a group averaged now."""

from __future__ import annotations

from ..core.methods import short_label

JOINTS_SHOWN = 5  # the least consistent joints named in the text; the JSON has them all


def format_feedback(path: str, feedback: dict | None) -> str:
    """The ranking, every repetition's sentences (best first) and the consistency of one group."""
    if not feedback:
        return f"{path}: no feedback in this report"
    if "error" in feedback:
        return f"{path}: no feedback: {feedback['error']}"
    ranking = feedback["ranking"]
    name_width = max(len(r["recording"]) for r in ranking)
    lines = [f"{path}: feedback against the {short_label(feedback['template'])} template (score: aligned MPJPE)"]
    lines += [f"  {r['rank']:>3}  {r['label']:<4} {r['recording']:<{name_width}}  {r['score']:.2f}" for r in ranking]
    lines += [f"  {sentence}" for sentence in sentences(feedback)]
    lines.append(f"  {consistency_line(feedback['consistency'])}")
    return "\n".join(lines)


def sentences(feedback: dict) -> list[str]:
    """Every moment's sentence, the repetitions best first; those with nothing to say on one line."""
    by_label = {r["label"]: r for r in feedback["repetitions"]}
    ranked = [by_label[r["label"]] for r in feedback["ranking"]]
    out = [m["sentence"] for r in ranked for m in r["moments"]]
    quiet = [r["label"] for r in ranked if not r["moments"]]
    if quiet:
        out.append(f"{', '.join(quiet)}: within {feedback['floor_degrees']:g}° of the template throughout")
    return out


def consistency_line(consistency: dict) -> str:
    joints = sorted(consistency["joints"], key=lambda j: -j["mean"])[:JOINTS_SHOWN]
    named = ", ".join(f"{j['words']} {j['mean']:.2f} ± {j['sd']:.2f}" for j in joints)
    return (
        f"consistency: the repetitions lie {consistency['mean']:.2f} ± {consistency['sd']:.2f} from the template; "
        f"least consistent joints: {named}"
    )
