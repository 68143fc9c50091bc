"""Where to put the peg's compliance centre: the insertion as a trajectory, for several μ and clearances.

The planar peg of ``jampin.scenes.peg_in_hole`` is inserted in 1 s: its tilt φ
goes from the start of two-point contact (depth 0) to the end of the peg, and
``check_trajectory`` reads the insertion velocity off that path. The x and
rotation joints are compliant (effort-controlled: no lateral force and a
1 N·m moment); the rotation axis is the remote compliance centre, ``h`` above
the peg's tip.

For each friction coefficient μ and clearance ratio c = (D − d)/D the script finds

* the **earliest depth** l* from which jamming is impossible, as the depth
  ratio l*/d, next to Whitney's small-angle wedging boundary l/d = μ (no
  wedging once l/d > μ, for one μ and a small clearance);
* the **highest compliance centre** h_max for which the insertion stays
  first-order stable all the way, so that the test applies and jamming is
  impossible from l* on; above h_max a stretch of the insertion is not
  first-order stable (Φ_I becomes singular where the two sliding-force lines
  meet straight above the compliance centre).

The efforts never change the jamming matrix; the compliance height h does
(at φ = 0.2, μ = 0.3 it is about [−1.38, 0.33] for h = 0 and [12.07, −2.84]
for h = 2), but not the corner element's zero crossing, which fixes l*: each
element is −det[Φ₁ Φ₂ Z_k] / det Φ_I, and the numerator, a determinant of
three planar wrenches, is the same about any point, so it does not involve the
compliance centre, while det Φ_I does. The wall element's sign changes only
where det Φ_I does, at a tilt that depends on h and lies outside the insertion
for every h ≤ h_max. So l* is the same for every h ≤ h_max: any compliance
centre from the tip (Whitney's design rule for a remote centre compliance) up
to h_max makes jamming impossible from the earliest possible depth, and no
choice of h makes it impossible earlier.

The two depth ratios answer different questions and differ by design. Whitney's
l/d = μ is where wedging stops being possible (small angles, one μ). jampin's
l*/d is where its sufficient condition for impossibility starts to hold; its
exact location is the tilt φ where (D cos φ − d)/sin φ = μ_wall D (docs/plan.md), i.e.
l*/d = μ_wall D/(d cos φ) + tan φ ≈ μ D/d + tan φ, deeper than Whitney's, and
the gap grows with the clearance.

Run: ``python examples/peg_compliance_centre.py [OUT_DIR]`` (writes
``peg_compliance_centre.png``).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import jampin
from jampin.scenes.peg_in_hole import PegGeometry, peg_in_hole

MUS = (0.1, 0.2, 0.3)
CLEARANCES = (0.02, 0.05)
EFFORTS = {"peg_x": 0.0, "peg_rotation": 1.0}  # [N], [N·m]
HIGHEST = 4.0  # [m]: the highest compliance centre tried


def insertion(
    mu: float, clearance: float, height: float, tol: float = 1e-7
) -> tuple[jampin.TrajectoryReport, PegGeometry]:
    """The insertion in 1 s as a callable path, checked along its whole length (changes to ``tol`` [s])."""
    geometry = PegGeometry(1.0 - clearance, 1.0, height, 2.0)
    scene = peg_in_hole(d=geometry.d, D=geometry.D, compliance_height=height, mu=mu)
    shallow, deep = scene.default_range[1], scene.default_range[0]

    def path(t: float) -> np.ndarray:
        return scene.plan(shallow + (deep - shallow) * t).q  # tilt φ(t), decreasing: deeper in time

    report = jampin.check_trajectory(scene.analyzer, path, t_range=(0.0, 1.0), tau=EFFORTS, times=np.linspace(0.0, 1.0, 41), tol=tol)
    return report, geometry


def safe_depth(report: jampin.TrajectoryReport, geometry: PegGeometry) -> float | None:
    """Depth [m] from which jamming is impossible to the end of the insertion (None: never)."""
    last = report.intervals[-1]
    if last.verdict is not jampin.Verdict.IMPOSSIBLE:
        return None
    return geometry.depth(float(report.configurations[np.searchsorted(report.times, last.start), 2]))


def stable_throughout(report: jampin.TrajectoryReport) -> bool:
    return jampin.Verdict.NOT_STABLE not in report.verdicts


def highest_centre(mu: float, clearance: float, tol: float = 5e-3) -> float:
    """The largest compliance height [m] keeping the insertion first-order stable, by bisection."""
    def stable(height: float) -> bool:  # stability is read at the grid points: no refinement needed
        return stable_throughout(insertion(mu, clearance, height, tol=1e-2)[0])

    low, high = 0.0, HIGHEST
    if not stable(low) or stable(high):
        raise RuntimeError(f"no stability change in [0, {HIGHEST}] m for mu={mu}, clearance={clearance}")
    while high - low > tol:
        middle = 0.5 * (low + high)
        low, high = (middle, high) if stable(middle) else (low, middle)
    return low


def study() -> list[dict[str, float]]:
    """One row per (μ, clearance): jampin's l*/d (jamming impossible beyond), Whitney's l/d = μ (no wedging beyond), h_max."""
    rows = []
    for clearance in CLEARANCES:
        for mu in MUS:
            report, geometry = insertion(mu, clearance, 0.0)  # compliance centre at the tip
            depth = safe_depth(report, geometry)
            rows.append(dict(
                mu=mu, clearance=clearance, depth=depth, ratio=depth / geometry.d,
                whitney_ratio=mu, highest=highest_centre(mu, clearance),
            ))
    return rows


def plot(rows: list[dict[str, float]], path: Path) -> Path:
    from jampin.plots.plan_plots import _pyplot, save_png

    plt = _pyplot()
    fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.6))
    for k, clearance in enumerate(CLEARANCES):
        part = [r for r in rows if r["clearance"] == clearance]
        mus = [r["mu"] for r in part]
        left.plot(mus, [r["ratio"] for r in part], "o-", color=f"C{k}", label=f"jampin l*/d: jamming impossible, c = {clearance:.0%}")
        right.plot(mus, [r["highest"] for r in part], "s-", color=f"C{k}", label=f"c = {clearance:.0%}")
    left.plot(MUS, MUS, "k--", label="Whitney l/d = mu: no wedging (small angle)")
    left.set(xlabel="mu", ylabel="depth / d", title="jamming impossible vs. no wedging")
    right.set(xlabel="mu", ylabel="h_max [m] above the tip", title="highest compliance centre")
    left.legend(fontsize=8), right.legend(fontsize=8)
    fig.tight_layout()
    save_png(plt, fig, path)
    return path


def main(out: Path = Path(".")) -> list[dict[str, float]]:
    rows = study()
    print(" mu   clearance  l*/d: jamming impossible (jampin)  l/d: no wedging (Whitney, small angle)  h_max [m]")
    for r in rows:
        print(f"{r['mu']:4.2f}  {r['clearance']:8.0%}  {r['ratio']:32.4f}  {r['whitney_ratio']:37.2f}  {r['highest']:9.3f}")
    out.mkdir(parents=True, exist_ok=True)
    print(f"picture: {plot(rows, out / 'peg_compliance_centre.png')}")
    return rows


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("."))
