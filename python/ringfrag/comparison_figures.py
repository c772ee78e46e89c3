# SPDX-License-Identifier: GPL-3.0-or-later
"""The figures of a comparison (``ringfrag compare``): every arm's campaign overlaid.

Drawn by ``python3 -m ringfrag.draw DIR`` when DIR is a comparison directory; each arm's
campaign is read from DIR/<arm>/ (its summary.json and tables, written by the comparison).
"""

import dataclasses
import json
import os

import numpy as np

from ringfrag import figures as f
from ringfrag.reader import read_campaign

MARKERS = ("o", "s", "^", "D", "v", "P")


@dataclasses.dataclass
class Comparison:
    dir: str
    document: dict  #: comparison.json
    arms: list  #: names, in the comparison's order
    campaigns: dict  #: {arm: Campaign}

    @property
    def plan(self):
        return self.campaigns[self.arms[0]].plan


def read_comparison(path):
    """Reads DIR/comparison.json and each arm's campaign DIR/<arm>/."""
    document_path = os.path.join(path, "comparison.json")
    if not os.path.isfile(document_path):
        raise FileNotFoundError(f"{document_path}: no such file (is {path} a comparison?)")
    with open(document_path, encoding="utf-8") as file:
        document = json.load(file)
    arms = [a["name"] for a in document["arms"]]
    campaigns = {a["name"]: read_campaign(os.path.join(path, a["campaign"])) for a in document["arms"]}
    return Comparison(dir=path, document=document, arms=arms, campaigns=campaigns)


def arm_colors(n):
    """n distinct colours, one per arm: the style's cycle (7 colours) for up to 7 arms, tab20
    for up to 20, a sampled rainbow (turbo) beyond: no two arms share a colour."""
    if n <= 7:
        return [f"C{a}" for a in range(n)]
    from matplotlib import colormaps  # noqa: PLC0415

    if n <= 20:
        return [colormaps["tab20"](a) for a in range(n)]
    return [colormaps["turbo"](0.05 + 0.9 * a / (n - 1)) for a in range(n)]


def _arm_style(a, n):
    """Colour and marker of arm a of n (its own colour, the a-th marker); arms after the first
    have open markers, so that two arms with equal values show both."""
    style = {"color": arm_colors(n)[a], "marker": MARKERS[a % len(MARKERS)]}
    if a > 0:
        style["markerfacecolor"] = "none"
    return style


def _dodge_points(n):
    """The shift between neighbouring arms: DODGE_POINTS, less for many arms (10 pt in all)."""
    return min(f.DODGE_POINTS, 10.0 / max(n - 1, 1))


def _arm_handles(comparison, linestyle="-"):
    from matplotlib.lines import Line2D  # noqa: PLC0415

    n = len(comparison.arms)
    return [Line2D([], [], linestyle=linestyle, label=arm, **_arm_style(a, n))
            for a, arm in enumerate(comparison.arms)]


def draw_phase_diagram(comparison):
    """Every arm's four characteristic rates against ΔR/R: colour = arm, marker and line style =
    rate; the arms side by side (a display offset), so that equal rates do not hide each other.
    A rate outside the sampled ones is not drawn (characteristic_rates.csv leaves it empty)."""
    plt = f._plt()
    from matplotlib.lines import Line2D  # noqa: PLC0415

    fig, ax = plt.subplots(figsize=(f.SINGLE_COLUMN, 2.8))
    ax.set_xscale("log")
    ax.set_yscale("log")
    n = len(comparison.arms)
    for a, arm in enumerate(comparison.arms):
        table = comparison.campaigns[arm].characteristic_rates
        style = _arm_style(a, n)
        for k, (name, _, linestyle) in enumerate(f.BOUNDARIES):
            keep = np.isfinite(table[name])
            line, = ax.plot(table["thickness"][keep], table[name][keep], color=style["color"],
                            linestyle=linestyle, marker=MARKERS[k],
                            markerfacecolor=style.get("markerfacecolor", style["color"]),
                            gid=f"{arm}_{name}")
            f.dodge(fig, [line], a, n, _dodge_points(n))
    f._thickness_ticks(ax, np.asarray(comparison.plan.thicknesses, float))
    ax.set_xlabel(f.THICKNESS_LABEL)
    ax.set_ylabel(f.RATE_LABEL)
    arms = [Line2D([], [], color=_arm_style(a, n)["color"], linewidth=2.0, label=arm)
            for a, arm in enumerate(comparison.arms)]
    rates = [Line2D([], [], color="0.3", linestyle=style, marker=MARKERS[k], label=symbol)
             for k, (_, symbol, style) in enumerate(f.BOUNDARIES)]
    ax.set_title("filled: first arm; open: the others", fontsize=6.5)
    fig.tight_layout()
    f._figure_legend(fig, handles=arms + rates, ncol=4)
    return fig


def _panels(comparison):
    plt = f._plt()
    thicknesses = [float(t) for t in comparison.plan.thicknesses]
    fig, axes = f._grid(plt, len(thicknesses))
    return fig, axes, thicknesses


def draw_tau_vs_rate(comparison):
    """Per thickness: τ of every arm against the rate, with τ = 3/2; a fit at its bound an arrow
    at the bound, not a value (figures.tau_series); the arms side by side."""
    from matplotlib.lines import Line2D  # noqa: PLC0415

    fig, axes, thicknesses = _panels(comparison)
    n = len(comparison.arms)
    for ax, t in zip(axes, thicknesses):
        f._rate_axis(ax)
        for a, arm in enumerate(comparison.arms):
            style = _arm_style(a, n)
            line = f.tau_series(ax, comparison.campaigns[arm], t, style["color"], style["marker"],
                                arm, fig, a, n, _dodge_points(n))
            if "markerfacecolor" in style:
                line.set_markerfacecolor(style["markerfacecolor"])
        ax.axhline(1.5, color="k", linestyle=":", linewidth=0.8)
        ax.set_ylabel(r"$\tau$")
        ax.set_title(f"{f.THICKNESS_LABEL} = {f._format_number(t)}")
    handles = _arm_handles(comparison)
    handles.append(Line2D([], [], color="k", linestyle=":", linewidth=0.8, label=r"$\tau = 3/2$"))
    if any(str(l.get_gid()).endswith("bound") for ax in axes for l in ax.lines):
        handles.append(f.at_bound_handle())
    fig.tight_layout()
    f._figure_legend(fig, handles=handles, ncol=5)
    return fig


#: The arms' line styles in fractions_vs_rate (colour there is the fraction).
ARM_LINESTYLES = ("-", "--", ":", "-.", (0, (5, 1)), (0, (3, 1, 1, 1, 1, 1)), (0, (1, 2)))


def draw_fractions_vs_rate(comparison):
    """Per thickness: spanning, non-spanning and powder mass fractions: colour = fraction,
    marker and line style = arm, the arms side by side."""
    from matplotlib.lines import Line2D  # noqa: PLC0415
    from matplotlib.patches import Patch  # noqa: PLC0415

    fig, axes, thicknesses = _panels(comparison)
    columns = (
        ("fraction_spanning", "spanning", "spanning"),
        ("fraction_non_spanning", "non-spanning", "bulk"),
        ("fraction_powder", "powder", "powder"),
    )
    n = len(comparison.arms)
    for ax, t in zip(axes, thicknesses):
        f._rate_axis(ax)
        for a, arm in enumerate(comparison.arms):
            p = f._thickness_points(comparison.campaigns[arm], t)
            style = _arm_style(a, n)
            for column, label, category in columns:
                x, y = np.asarray(p["strain_rate"], float), np.asarray(p[column], float)
                keep = np.isfinite(x) & np.isfinite(y)
                err = p.get(column + "_se")
                err = None if err is None else np.nan_to_num(np.asarray(err, float)[keep])
                container = ax.errorbar(
                    x[keep], y[keep], yerr=err, color=f.TYPE_COLORS[category],
                    marker=style["marker"], linestyle=ARM_LINESTYLES[a % len(ARM_LINESTYLES)],
                    markerfacecolor=style.get("markerfacecolor", f.TYPE_COLORS[category]))
                container.lines[0].set_gid(f"{arm} {label}")
                f.dodge(fig, [container.lines[0], container.lines[1], container.lines[2]], a, n,
                        _dodge_points(n))
        ax.set_ylabel("mass fraction")
        ax.set_title(f"{f.THICKNESS_LABEL} = {f._format_number(t)}")
    handles = [Patch(color=f.TYPE_COLORS[c], label=label) for _, label, c in columns]
    handles += [Line2D([], [], color="0.3", linestyle=ARM_LINESTYLES[a % len(ARM_LINESTYLES)],
                       marker=_arm_style(a, n)["marker"],
                       markerfacecolor=_arm_style(a, n).get("markerfacecolor", "0.3"), label=arm)
                for a, arm in enumerate(comparison.arms)]
    fig.tight_layout()
    f._figure_legend(fig, handles=handles, ncol=5)
    return fig


def _distribution_points(comparison):
    """The grid points of the pictures (compare.pictures), else the middle rate of each
    thickness."""
    plan = comparison.plan
    chosen = []
    for picture in comparison.document.get("pictures", []):
        t, r = picture.get("thickness"), picture.get("strain_rate")
        if t is not None and r is not None and (t, r) not in chosen:
            chosen.append((float(t), float(r)))
    if not chosen:
        middle = float(plan.strain_rates[len(plan.strain_rates) // 2])
        chosen = [(float(t), middle) for t in plan.thicknesses]
    return chosen


def draw_mass_distributions(comparison):
    """At the chosen grid points: every arm's spanning and non-spanning mass densities
    (fragments per run per unit mass): colour and marker = arm, filled and solid non-spanning,
    open and dashed spanning; the arms side by side."""
    from matplotlib.lines import Line2D  # noqa: PLC0415

    points = _distribution_points(comparison)
    plt = f._plt()
    fig, axes = f._grid(plt, len(points))
    n = len(comparison.arms)
    for ax, (t, rate) in zip(axes, points):
        for a, arm in enumerate(comparison.arms):
            color, marker = arm_colors(n)[a], MARKERS[a % len(MARKERS)]
            for population, style, face in (("non_spanning", "-", color),
                                            ("spanning", "--", "none")):
                m, d, e = f._histogram(comparison.campaigns[arm], t, rate, population)
                if len(m):
                    container = ax.errorbar(m, d, yerr=e, color=color, linestyle=style,
                                            marker=marker, markerfacecolor=face)
                    container.lines[0].set_gid(f"{arm} {population.replace('_', '-')}")
                    f.dodge(fig, [container.lines[0], container.lines[1], container.lines[2]],
                            a, n, _dodge_points(n))
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(f.MASS_LABEL)
        ax.set_ylabel(r"$n(m)$ [per run per unit $m/\bar m_\mathrm{cell}$]")
        ax.set_title(f"{f.THICKNESS_LABEL} = {f._format_number(t)}, "
                     f"{f.RATE_LABEL} = {f._format_number(rate)}")
    if not any(ax.lines for ax in axes):
        raise f.MissingData("needs tables/histograms.csv in the arms' campaigns")
    # A grid point where no arm has a piece gets no panel.
    for ax in axes:
        if not ax.lines:
            ax.set_visible(False)
    handles = [Line2D([], [], color=arm_colors(n)[a], marker=MARKERS[a % len(MARKERS)],
                      label=arm) for a, arm in enumerate(comparison.arms)]
    handles += [Line2D([], [], color="0.3", marker="o", linestyle="-", label="non-spanning"),
                Line2D([], [], color="0.3", marker="o", markerfacecolor="none", linestyle="--",
                       label="spanning")]
    fig.tight_layout()
    f._figure_legend(fig, handles=handles, ncol=5)
    return fig


#: Every figure of a comparison, by name.
COMPARISON_FIGURES = {
    "phase_diagram": draw_phase_diagram,
    "tau_vs_rate": draw_tau_vs_rate,
    "fractions_vs_rate": draw_fractions_vs_rate,
    "mass_distributions": draw_mass_distributions,
}
