"""Report sections for Fig. 9/10 in the paper's own mode: attempts, the shift's sign, the radii.

The figures come from :mod:`sim.reports.paper_figures`; every sentence is built from numbers
measured in this run (:class:`sim.studies.paper_obstacles.ObstacleStudy`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from bezier_ik.chain import link_lengths
from bezier_ik.scenes import PAPER_LINK_RADIUS, PAPER_OBSTACLE_RADIUS

from ..studies.paper_obstacles import (
    PAPER_REJECTED,
    READINGS,
    Attempt,
    ObstacleStudy,
    reading_verdict,
)
from .common import fmt, markdown_table
from .paper_draw import save
from .paper_figures import figure9_paper, figure_radius, outcome, point_text

__all__ = ["obstacle_sections"]


def _attempt_row(prefix: list[str], index: int, attempt: Attempt, scene: Any) -> list[str]:
    radii = [o.radius for o in scene.obstacles]
    gaps = attempt.clearances(radii, scene.link_radius)
    status = attempt.status(radii, scene.link_radius)
    cells = [f"{g:+.4f}" for g in gaps] + ["-"] * (2 - len(gaps))
    return [
        *prefix,
        str(index + 1),
        f"{attempt.shift:+g}",
        point_text(attempt.result.info.get("p1")),
        status.value,
        fmt(attempt.result.error, ".1e"),
        *cells,
        "yes" if min(gaps) < 0 else "no",
    ]


def _attempt_table(study: ObstacleStudy) -> list[str]:
    rows = [
        _attempt_row([f"`{run.reading.key}`", run.scene.name], i, attempt, run.scene)
        for run in study.runs
        for i, attempt in enumerate(run.attempts)
    ]
    header = ["reading", "scene", "attempt", "P1,1 shift", "P1 final", "status", "tip error"]
    header += ["clearance disc 1", "clearance disc 2", "collides"]
    return markdown_table(header, rows)


def _outcome_table(study: ObstacleStudy) -> list[str]:
    rows = []
    for reading in READINGS:
        runs = study.reading_runs(reading.key)
        cells = [
            outcome(run.rejected) + (" **as the paper**" if run.matches_paper else "")
            for run in runs
        ]
        rows.append(
            [f"`{reading.key}`", ", ".join(f"{s:+g}" for s in reading.shifts), reading.text, *cells]
        )
    scenes = [f"{name} (paper: {n} rejected)" for name, n in PAPER_REJECTED.items()]
    return markdown_table(["reading", "shifts", "meaning", *scenes], rows)


def _sweep_summary(study: ObstacleStudy) -> list[str]:
    """Which shifts converge at all, and which reach collision-free in either scene."""
    ok = [a.shift for a in study.sweep if a.converged]
    failed_pos = [a for a in study.sweep if a.shift > 0 and not a.converged]
    one_level = all(a.result.info.get("p1_levels") == 1 for a in failed_pos)
    lines = [
        f"Shift sweep from {study.sweep[0].shift:+g} to {study.sweep[-1].shift:+g} (step "
        f"{study.sweep[1].shift - study.sweep[0].shift:.2g}): the paper's mode converges for "
        f"shifts {min(ok):+g} to {max(ok):+g} only"
        + (
            f"; every positive shift that fails ({len(failed_pos)}) stops at its first level, "
            "P1 at the end effector's height, with the last link too short: the curve is "
            "already shorter than the chain there and the paper only lowers P1."
            if failed_pos and one_level
            else "."
        ),
        "",
    ]
    total = float(link_lengths(study.runs[0].scene.joints).sum())
    rows = []
    for shift, (short, long) in sorted(study.lengths.items()):
        if long < total:
            why = "every level too short: no level can hold the chain"
        elif short > total:
            why = "every level longer than the chain"
        else:
            why = "the chain's length lies between"
        rows.append([f"{shift:+g}", f"{short:.4f}", f"{long:.4f}", why])
    lines += [
        f"Curve length over all {study.options.get('k')} levels of P1 at each reading's shift "
        f"(the paper's estimate, {study.options.get('n')} points), beside the chain's "
        f"{total:g}; a chord is never longer than its arc, so a curve shorter than the chain "
        "cannot hold it, whichever way the levels are searched (down as the text says, up as "
        "the pseudo-code's loop reads, or binary):",
        "",
        *markdown_table(["shift", "shortest [link units]", "longest [link units]", "so"], rows),
    ]
    return lines


def _sweep_details(study: ObstacleStudy) -> list[str]:
    scene = max((run.scene for run in study.runs), key=lambda s: len(s.obstacles))
    rows = [_attempt_row([], i, a, scene)[1:] for i, a in enumerate(study.sweep)]
    header = ["P1,1 shift", "P1 final", "status", "tip error", "clearance disc 1"]
    header += ["clearance disc 2", "collides"]
    return [
        "<details><summary>Every shift of the sweep (scene b's discs)</summary>",
        "",
        *markdown_table(header, rows),
        "",
        "</details>",
    ]


def _remedy_sign(remedy: Any) -> str:
    linear = {shift: solve for mode, shift, solve in remedy if mode == "bezier-paper-linear"}
    if not {-0.2, 0.2} <= set(linear):
        return ""
    left, right = linear[-0.2], linear[0.2]
    numbers = (
        f"error {fmt(left.error, '.1e')} ({left.status}) at -0.2 against "
        f"{fmt(right.error, '.1e')} ({right.status}) at +0.2"
    )
    if left.status == "reached" and right.status != "reached":
        return (
            " The paper's other left/right instruction, 'shifting the point P1 by 0.2 to the "
            f"left' at (2, 2), works only as -x: {numbers}; so the paper's 'left' is -x, and "
            "its 'right' for the obstacles is the word that disagrees."
        )
    return f" The paper's '0.2 to the left' at (2, 2), in this run's settings: {numbers}."


def _sign_sentences(study: ObstacleStudy, remedy: Any) -> str:
    """What the two signs of the shift give in scene (a), from this run's numbers."""
    first = {run.reading.key: run for run in study.runs if run.scene.name == "paper-fig10a"}
    total = float(link_lengths(first["+x"].scene.joints).sum())
    plus, minus = first["+x"], first["-x"]
    plus_shift = plus.attempts[1].shift
    longest = study.lengths.get(plus_shift, (0.0, 0.0))[1]
    text = []
    if plus.rejected is None:
        why = (
            f" P1,1 then sits right of the end effector at its height, the longest curve over "
            f"all levels is {longest:.4f}, shorter than the chain ({total:g}), and the level "
            "search only lowers P1."
            if longest < total
            else ""
        )
        text.append(
            f"Read as +x, the shift {plus_shift:+g} does not reach in the paper's mode.{why}"
        )
    else:
        text.append(f"Read as +x, scene (a) gives: {outcome(plus.rejected)}.")
    gap = min(
        minus.attempts[1].clearances(
            [o.radius for o in minus.scene.obstacles], minus.scene.link_radius
        )
    )
    if minus.matches_paper:
        text.append(
            "Read as -x - the direction section III.G itself gives for obstacles ('shifted "
            "iteratively in negative x axis direction') - the second attempt reaches with "
            f"clearance {gap:+.4f}, as the paper's scene (a) says."
        )
    else:
        text.append(f"Read as -x, scene (a) gives: {outcome(minus.rejected)}.")
    return " ".join(text) + _remedy_sign(remedy)


def _conclusion(study: ObstacleStudy, remedy: Any) -> list[str]:
    verdict = reading_verdict(study)
    per_scene = verdict["scene"]
    names = list(PAPER_REJECTED)
    said = {name: ", ".join(f"`{k}`" for k in per_scene[name]) or "no reading" for name in names}
    windows = [
        f"`{key}` for radii {', '.join(f'[{lo:.4f}, {hi:.4f})' for lo, hi in spans)}"
        for key, spans in verdict["windows"].items()
        if spans
    ]
    unequal = [
        f"`{key}` with radius sums (disc + link) {b[0]:.3f} to {b[1]:.3f} for disc 1 and "
        f"{b[2]:.3f} to {b[3]:.3f} for disc 2"
        for key, b in study.unequal.items()
        if b is not None
    ]
    equal = (
        "equal radii that give both scenes' outcomes: " + "; ".join(windows) + "."
        if windows
        else "no equal radius gives both scenes' outcomes under any reading (next section)."
    )
    different = (
        " With unequal discs (grid step 0.005) the paper's outcome appears "
        "for " + "; ".join(unequal) + ": the second shift read as a move back or as replacing "
        "the first, and the discs of different sizes."
        if unequal
        else " Unequal discs (grid step 0.005) do not give it either."
    )
    why = []
    for reading in READINGS:
        run = [r for r in study.reading_runs(reading.key) if len(r.attempts) == 3][0]
        second, third = run.attempts[1], run.attempts[2]
        if not second.converged:
            continue
        free = (
            f"free only below {min(third.distances):.4f}"
            if third.converged
            else "never free: it does not converge"
        )
        why.append(
            f"`{reading.key}`: attempt 2 ({second.shift:+g}) collides only above "
            f"{min(second.distances):.4f}, attempt 3 ({third.shift:+g}) is {free}"
        )
    reasons = " In radius sums (disc + link) for scene (b): " + "; ".join(why) + "." if why else ""
    return [
        f"**What the paper meant.** At our radii, scene (a) is reproduced by {said[names[0]]} "
        f"and scene (b) by {said[names[1]]}. {_sign_sentences(study, remedy)}",
        "",
        f"Scene (b): {equal}{reasons}{different}",
    ]


def _radius_section(study: ObstacleStudy, folder: Path) -> list[str]:
    path = save(figure_radius(study), folder / "fig10-radius.png")
    rows = []
    for key, bands in study.bands.items():
        for band in bands:
            cells = [outcome(r) for r in band.rejected]
            rows.append(
                [
                    f"`{key}`",
                    f"{band.low:.4f}",
                    f"{band.high:.4f}",
                    *cells,
                    "yes" if band.matches else "no",
                ]
            )
    scenes = list(PAPER_REJECTED)
    lines = [
        "",
        "## What the paper leaves open: the radii",
        "",
        "The paper gives neither the obstacles' nor the links' radius. A disc and a link "
        "capsule touch when the link's axis comes within the sum of the two radii of the "
        "disc's centre, so only the sum matters: below, the sum of the discs' common radius "
        f"and the link radius grows from 0 (ours: {PAPER_OBSTACLE_RADIUS:g} + "
        f"{PAPER_LINK_RADIUS:g}). The outcome can change only where an attempt's gap crosses "
        "zero, so the bands are exact, not sampled.",
        "",
        f"![Attempts over the obstacle radius]({path.name})",
        "",
        *markdown_table(
            ["reading", "radius sum from", "radius sum to", *scenes, "both as the paper"], rows
        ),
        "",
        _radius_decision(study),
    ]
    return lines


def _radius_decision(study: ObstacleStudy) -> str:
    ours = PAPER_OBSTACLE_RADIUS + PAPER_LINK_RADIUS
    held: list[tuple[float, float]] = []
    for b in study.bands.get("-x", ()):
        if b.rejected and b.rejected[0] == PAPER_REJECTED["paper-fig10a"]:
            if held and held[-1][1] == b.low:  # scene (b) may change where (a) does not
                held[-1] = (held[-1][0], b.high)
            else:
                held.append((b.low, b.high))
    inside = [(lo, hi) for lo, hi in held if lo <= ours < hi]
    both = any(b.matches for bands in study.bands.values() for b in bands)
    where = (
        f"Their sum, {ours:g}, lies inside the band [{inside[0][0]:.4f}, {inside[0][1]:.4f}) "
        "of radius sums where scene (a) "
        "holds under the -x reading (first attempt collides, second reaches)"
        if inside
        else f"Their sum, {ours:g}, does not lie where scene (a) holds under the -x reading"
    )
    better = (
        "; no common radius gives scene (b)'s two rejections, so none would match the paper "
        "better, and fitting unequal radii to one reading of an inconsistent sentence would be "
        "tuning the scene to the text"
        if not both
        else "; some common radius reproduces both scenes (table above)"
    )
    return (
        f"**Our choice: discs of radius {PAPER_OBSTACLE_RADIUS:g}, links of "
        f"{PAPER_LINK_RADIUS:g}, kept.** "
        f"{where}{better}. The same radii are in the MuJoCo scene, where the trials check them "
        "in physics."
    )


def obstacle_sections(study: ObstacleStudy, remedy: Any, folder: Path) -> list[str]:
    """Fig. 9/10 in the paper's mode, the evidence on the shift's sign, and the radius sweep."""
    path = save(figure9_paper(study), folder / "fig10-paper-linear.png")
    n, k = study.options.get("n"), study.options.get("k")
    lines = [
        "",
        "## Fig. 9/10 in the paper's own mode",
        "",
        f"`bezier-paper-linear` (n = {n}, k = {k}; the paper used 4101 and 800), target (2, 4), "
        f"discs of radius {PAPER_OBSTACLE_RADIUS:g} at (1.5, 3.9) and (1.7, 3.5), links of "
        f"radius {PAPER_LINK_RADIUS:g}. The paper: in scene (a) P1 'was shifted by 1.3 to the "
        "right and the second attempt succeeded'; in scene (b) 'shifted subsequently by 0.7 to "
        "the right and the third attempt prevailed'. Each attempt is the paper's level search "
        "from P1,1 = end effector + shift; the paper's mode measures obstacles but does not "
        "avoid them. Colours as in the paper's Fig. 9: attempts 1, 2, 3 purple, blue, black.",
        "",
        f"![Fig. 9/10, paper's mode]({path.name})",
        "",
        *_outcome_table(study),
        "",
        "Every attempt (clearance: gap between the link capsules and the disc, negative when "
        "they overlap):",
        "",
        *_attempt_table(study),
        "",
        *_sweep_summary(study),
        "",
        *_sweep_details(study),
        "",
        *_conclusion(study, remedy),
    ]
    lines += _radius_section(study, folder)
    return lines
