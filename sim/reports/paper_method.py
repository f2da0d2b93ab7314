"""Report sections for the paper's method figures: Fig. 5 (smoothing) and Fig. 7 (reflection).

Each section draws its figure beside the report (:mod:`sim.reports.paper_figures`) and says, in
numbers measured in this run, what matches the paper, what does not, and why.
"""

from __future__ import annotations

from pathlib import Path

from bezier_ik.result import Status

from ..studies.paper_reflection import Reflection
from ..studies.paper_smoothing import SmoothingStudy
from .common import fmt, markdown_table
from .paper_draw import save
from .paper_figures import figure5, figure7, point_text

__all__ = ["reflection_section", "smoothing_section"]


def reflection_section(reflection: Reflection, folder: Path) -> list[str]:
    """Fig. 7: shifting alone fails, reflecting and shifting succeeds; paper's mode and exact."""
    scene = reflection.scene
    path = save(figure7(reflection), folder / "fig7.png")
    radii = [o.radius for o in scene.obstacles]
    base_y = float(scene.joints[0, 1])
    above = [o for o in scene.obstacles if o.a[1] > base_y]
    below = [o for o in scene.obstacles if o.a[1] <= base_y]
    rows = [
        [
            str(i + 1),
            "yes" if a.reflected else "no",
            f"{a.shift:+g}",
            point_text(a.result.info.get("p1")),
            a.status(radii, scene.link_radius).value,
            f"{min(a.clearances(radii, scene.link_radius)):+.4f}",
        ]
        for i, a in enumerate(reflection.attempts)
    ]
    exact = reflection.exact
    rejected = exact.info.get("attempts", ()) or ()
    plain = sum(not a.reflected for a in reflection.attempts)
    shifted_ok = any(
        a.status(radii, scene.link_radius) is Status.REACHED for a in reflection.attempts[:plain]
    )
    win = reflection.attempts[reflection.winner] if reflection.winner is not None else None
    return [
        "",
        "## Fig. 7 - reflecting P1,1",
        "",
        f"The paper gives no scene for its Fig. 7; ours: target {point_text(scene.target)}, "
        f"{len(above)} discs of radius {', '.join(sorted({f'{o.radius:g}' for o in above}))} "
        "as a ceiling over every pose that bends up (the paper's 'several obstacles blocking "
        f"the path') and {len(below)} of radius "
        f"{', '.join(sorted({f'{o.radius:g}' for o in below}))} under the base line, where the "
        "reflected pose of the unshifted P1,1 runs; nothing else under the base, as the paper "
        "assumes. Reflected means P1,1 mirrored about the x axis (the horizontal line through "
        "the base).",
        "",
        f"![Fig. 7]({path.name})",
        "",
        *markdown_table(
            ["attempt", "reflected", "P1,1 shift", "P1 final", "status", "clearance"], rows
        ),
        "",
        f"Paper's mode: {plain} shifts without reflection, "
        + (
            "one of which reaches (the scene does not show the point). "
            if shifted_ok
            else "all colliding; "
        )
        + (
            f"reflected, attempt {reflection.winner + 1} (shift {win.shift:+g}) reaches with "
            f"clearance {min(win.clearances(radii, scene.link_radius)):.4f}: shifting after "
            "reflecting is what succeeds, as in the paper's Fig. 7."
            if win is not None and win.reflected
            else "no reflected shift reaches either."
        ),
        "",
        f"Exact mode's automatic search: {exact.status.value}, clearance "
        f"{fmt(exact.clearance, '.4f')}, chosen '{exact.info.get('chosen', 'default')}' after "
        f"{len(rejected)} rejected poses (shifts along the line, arc and fold on the first "
        "side, as its search order says)."
        + (
            " Its first reflected pose already has P1 at along = 0.5, the symmetric placement "
            "that the paper's mode reaches only by shifting (cf. Fig. 5), so it needs no "
            "further shift."
            if "reflected" in str(exact.info.get("chosen", ""))
            else ""
        ),
    ]


def smoothing_section(study: SmoothingStudy, folder: Path) -> list[str]:
    """Fig. 5: the pose with and without P1,1 shifted in +x, paper's mode and exact."""
    path = save(figure5(study), folder / "fig5.png")
    rows = [
        [
            pose.mode,
            f"{pose.shift:+g}" if pose.mode != "bezier" else "-",
            f"{pose.along:.4g}",
            point_text(
                pose.result.control_points[1] if pose.result.control_points is not None else None
            ),
            pose.result.status.value,
            fmt(pose.result.error, ".1e"),
            f"{pose.max_bend:.1f}",
            f"{pose.spread:.1f}",
        ]
        for pose in (*study.paper, *study.exact)
    ]
    (p0, p1), (e0, e1) = study.paper, study.exact
    return [
        "",
        "## Fig. 5 - smoothing the pose by shifting P1,1 in +x",
        "",
        "The paper names neither the target nor the shift of its Fig. 5. Ours: its Fig. 8 "
        f"target {point_text(study.target)} and the shift of a sweep (0 to "
        f"{study.sweep[-1].shift:g}) with the smallest spread, {study.shift:+g}. Smoothness: "
        "the bends of the interior joints (relative angles after the first); largest |bend| "
        "and spread (largest minus smallest) [deg]; equal bends (spread 0) are a circular arc.",
        "",
        f"![Fig. 5]({path.name})",
        "",
        *markdown_table(
            [
                "mode",
                "P1,1 shift",
                "P1 along",
                "P1",
                "status",
                "tip error",
                "largest bend [deg]",
                "spread [deg]",
            ],
            rows,
        ),
        "",
        f"As in the paper, the shifted P1,1 smooths the pose: in its mode the largest bend goes "
        f"from {p0.max_bend:.1f} to {p1.max_bend:.1f} deg and the spread from {p0.spread:.1f} to "
        f"{p1.spread:.1f} deg. The exact mode at the same P1 positions along the line gives "
        f"{e0.max_bend:.1f} / {e0.spread:.1f} and {e1.max_bend:.1f} / {e1.spread:.1f} deg"
        + (
            ": the same poses up to the paper's discretisation."
            if max(abs(e0.max_bend - p0.max_bend), abs(e1.max_bend - p1.max_bend)) < 1.0
            else ": the discretisation changes the pose by more than a degree."
        )
        + f" The smoothest shift puts P1 at along = {p1.along:.3g}"
        + (
            ", over the middle of base and target: the exact mode's default (0.5), so the "
            "exact mode is smooth without a shift."
            if abs(p1.along - 0.5) < 0.05
            else "."
        )
        + " The paper does not say that +x always helps, and it does not: at (2, 4) large +x "
        "shifts make the curve shorter than the chain and the paper's search fails (the shift "
        "sweep under Fig. 9/10 below).",
    ]
