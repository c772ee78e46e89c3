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


def draw_phase_diagram(comparison):
    """Every arm's four characteristic rates against ΔR/R: colour and marker = arm, line style =
    rate (two legends)."""
    plt = f._plt()
    from matplotlib.lines import Line2D  # noqa: PLC0415

    fig, ax = plt.subplots(figsize=(f.SINGLE_COLUMN, 2.8))
    ax.set_xscale("log")
    ax.set_yscale("log")
    for a, arm in enumerate(comparison.arms):
        table = comparison.campaigns[arm].characteristic_rates
        for name, _, style in f.BOUNDARIES:
            keep = np.isfinite(table[name])
            ax.plot(table["thickness"][keep], table[name][keep], color=f"C{a}", linestyle=style,
                    marker=MARKERS[a % len(MARKERS)], gid=f"{arm}_{name}")
    f._thickness_ticks(ax, np.asarray(comparison.plan.thicknesses, float))
    ax.set_xlabel(f.THICKNESS_LABEL)
    ax.set_ylabel(f.RATE_LABEL)
    arms = [Line2D([], [], color=f"C{a}", marker=MARKERS[a % len(MARKERS)], linestyle="none",
                   label=arm) for a, arm in enumerate(comparison.arms)]
    rates = [Line2D([], [], color="0.3", linestyle=style, label=symbol)
             for _, symbol, style in f.BOUNDARIES]
    first = ax.legend(handles=arms, loc="upper right", fontsize=6)  # inside: kept by bbox "tight"
    ax.add_artist(first)
    ax.legend(handles=rates, loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=6)
    fig.tight_layout()
    return fig


def _panels(comparison):
    plt = f._plt()
    thicknesses = [float(t) for t in comparison.plan.thicknesses]
    fig, axes = f._grid(plt, len(thicknesses))
    return fig, axes, thicknesses


def draw_tau_vs_rate(comparison):
    """Per thickness: τ of every arm against the rate, with τ = 3/2."""
    fig, axes, thicknesses = _panels(comparison)
    for ax, t in zip(axes, thicknesses):
        f._rate_axis(ax)
        for a, arm in enumerate(comparison.arms):
            p = f._thickness_points(comparison.campaigns[arm], t)
            f._errorbar(ax, p["strain_rate"], p["tau"], p.get("tau_se"), color=f"C{a}",
                        label=arm)
        ax.axhline(1.5, color="k", linestyle=":", linewidth=0.8, label=r"$\tau = 3/2$")
        ax.set_ylabel(r"$\tau$")
        ax.set_title(f"{f.THICKNESS_LABEL} = {f._format_number(t)}")
    f._legend(axes[0], loc="best")
    fig.tight_layout()
    return fig


def draw_fractions_vs_rate(comparison):
    """Per thickness: spanning, non-spanning and powder mass fractions: colour = fraction,
    marker = arm."""
    fig, axes, thicknesses = _panels(comparison)
    columns = (
        ("fraction_spanning", "spanning", "spanning"),
        ("fraction_non_spanning", "non-spanning", "bulk"),
        ("fraction_powder", "powder", "powder"),
    )
    for ax, t in zip(axes, thicknesses):
        f._rate_axis(ax)
        for a, arm in enumerate(comparison.arms):
            p = f._thickness_points(comparison.campaigns[arm], t)
            for column, label, category in columns:
                f._errorbar(ax, p["strain_rate"], p[column], p.get(column + "_se"),
                            color=f.TYPE_COLORS[category], label=f"{arm} {label}",
                            marker=MARKERS[a % len(MARKERS)])
        ax.set_ylabel("mass fraction")
        ax.set_title(f"{f.THICKNESS_LABEL} = {f._format_number(t)}")
    f._legend(axes[0], loc="upper center", bbox_to_anchor=(0.5, -0.28), ncol=2)
    fig.tight_layout()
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
    """At the chosen grid points: every arm's spanning and non-spanning mass densities."""
    points = _distribution_points(comparison)
    plt = f._plt()
    fig, axes = f._grid(plt, len(points))
    for ax, (t, rate) in zip(axes, points):
        for a, arm in enumerate(comparison.arms):
            for population, style in (("non_spanning", "-"), ("spanning", "--")):
                m, d, e = f._histogram(comparison.campaigns[arm], t, rate, population)
                if len(m):
                    ax.errorbar(m, d, yerr=e, color=f"C{a}", linestyle=style,
                                marker=MARKERS[a % len(MARKERS)],
                                label=f"{arm} {population.replace('_', '-')}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(f.MASS_LABEL)
        ax.set_ylabel(r"$p(m)$")
        ax.set_title(f"{f.THICKNESS_LABEL} = {f._format_number(t)}, "
                     f"{f.RATE_LABEL} = {f._format_number(rate)}")
        if ax.lines:
            f._legend(ax, loc="best")
    if not any(ax.lines for ax in axes):
        raise f.MissingData("needs tables/histograms.csv in the arms' campaigns")
    fig.tight_layout()
    return fig


#: Every figure of a comparison, by name.
COMPARISON_FIGURES = {
    "phase_diagram": draw_phase_diagram,
    "tau_vs_rate": draw_tau_vs_rate,
    "fractions_vs_rate": draw_fractions_vs_rate,
    "mass_distributions": draw_mass_distributions,
}
