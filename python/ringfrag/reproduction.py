# SPDX-License-Identifier: GPL-3.0-or-later
"""The reference study's qualitative claims (docs/reproduction.md) checked against finished campaigns, each
claim with the number we measure, its uncertainty, the rule that turns it into a verdict and the
verdict: the tables of docs/reproduction.md.

Usage::

    python3 -m ringfrag.reproduction CAMPAIGN [CAMPAIGN ...] [--out DIR]

prints the Markdown table (and writes ``DIR/reproduction.md`` and ``DIR/reproduction.json``
with ``--out``). Each campaign is a directory of ``ringfrag sweep`` / ``analyze`` (its
``sweep.toml``, ``summary.json`` and ``tables/points.csv``); each is checked on its own, one row
per claim and campaign, so that the rows of campaigns at several radii show how a verdict
moves with R. Exit status: 0 written, 2 a bad campaign directory (one line naming it).

Verdicts: ``reproduced`` (the rule holds), ``partly`` (it holds for some thicknesses, or the
trend has the right sign but is within the uncertainty), ``not reproduced`` (the rule fails
beyond the uncertainty), ``undecided`` (the campaign does not hold the numbers the rule needs).
The rules are written next to each claim in :data:`CLAIMS` and printed below the table; the
tolerances are those of ``ringfrag compare`` (docs/compare.md) where one applies.
"""

import csv
import math
import os
import sys

from ringfrag.files import table_tool_main
from ringfrag.finite_size import (
    StudyError,
    is_finite_number,
    rate_with_ln_error,
    read_campaign_summary,
    fit_at_bound,
    segmentation_weibull_shape,
    weighted_line,
)

RATE_FACTOR = 1.5  #: compare.rate_factor: two rates agree within this factor
ALPHA_TOLERANCE = 0.1  #: compare.alpha_tolerance
TAU_TOLERANCE = 0.1  #: compare.tau_tolerance
NU_TOLERANCE = 0.2  #: compare.nu_tolerance
MOTT_GRADY_ALPHA = 2.0 / 3.0
PLANAR_TAU = 1.5
NEARLY_ALL_SPANNING = 0.8  #: "nearly all fragments spanning": at least this share of them
COMPLETE_SHATTERING = 0.05  #: "complete shattering": S = 1 - s at most this
ROBUST_SPREAD = 0.2  #: a Weibull shape is robust when it varies by at most this share
MIN_SHAPE_RATES = 3  #: fewest rates with a Weibull shape behind a ring's μ


class Campaign:
    """What the checks read of one campaign directory."""

    def __init__(self, path):
        self.path = path
        self.radius, self.summary = read_campaign_summary(path)
        points_path = os.path.join(path, "tables", "points.csv")
        if not os.path.isfile(points_path):
            raise StudyError(f"{path}: tables/points.csv missing (run `ringfrag analyze` on it)")
        with open(points_path, newline="", encoding="utf-8") as f:
            self.points = list(csv.DictReader(f))
        self.entries = sorted(self.summary.get("per_thickness", []),
                              key=lambda e: e["thickness"])

    def rings(self):
        """The per-thickness entries of the rings (ΔR/R < 1), thinnest first."""
        return [e for e in self.entries if e["thickness"] < 1.0]

    def rows_at(self, thickness):
        rows = [r for r in self.points if abs(float(r["thickness"]) - thickness) < 1e-9]
        return sorted(rows, key=lambda r: float(r["strain_rate"]))


def _number(row, key):
    text = row.get(key, "")
    return float(text) if text not in ("", None) else None


def _check(verdict, measured, uncertainty=""):
    return {"verdict": verdict, "measured": measured, "uncertainty": uncertainty}


def _fmt_rate(v):
    return f"{v:.2g}"


def _ln_rates(name, entries):
    """[(thickness, ln rate, error of ln rate)] of the entries that have the rate."""
    out = []
    for e in entries:
        r = rate_with_ln_error(e, name)
        if r is not None:
            out.append((e["thickness"], math.log(r[0]), r[1]))
    return out


def _trend(series):
    """The trend of [(x, y, error)] in x order: 'falls' when every step goes down and the
    first-to-last drop exceeds two combined errors, 'falls within errors' when every step goes
    down but not by that much; 'rises' and 'rises within errors' likewise; 'mixed' otherwise."""
    steps = [b[1] - a[1] for a, b in zip(series, series[1:])]
    total = series[-1][1] - series[0][1]
    error = math.hypot(series[0][2], series[-1][2])
    if all(s < 0 for s in steps):
        return "falls" if -total > 2.0 * error else "falls within errors"
    if all(s > 0 for s in steps):
        return "rises" if total > 2.0 * error else "rises within errors"
    return "mixed"


# --- the claims ---------------------------------------------------------------------------------


def threshold_flat(c):
    """Rule: the largest and smallest ε̇_c over the thicknesses differ by at most
    compare.rate_factor (1.5), or by at most two combined errors of their ln."""
    rates = _ln_rates("rate_c", c.entries)
    if len(rates) < 2:
        return _check("undecided", "ε̇_c at fewer than two thicknesses")
    hi, lo = max(rates, key=lambda r: r[1]), min(rates, key=lambda r: r[1])
    ratio = math.exp(hi[1] - lo[1])
    error = math.hypot(hi[2], lo[2])
    ok = ratio <= RATE_FACTOR or hi[1] - lo[1] <= 2.0 * error
    measured = (", ".join(f"{_fmt_rate(math.exp(y))}" for _, y, _ in rates)
                + f" at ΔR/R = {', '.join(f'{t:g}' for t, _, _ in rates)}; max/min {ratio:.2f}")
    return _check("reproduced" if ok else "not reproduced", measured,
                  f"±{100 * (math.exp(error) - 1):.0f} % on the ratio")


def _falls_with_thickness(name, entries):
    rates = _ln_rates(name, entries)
    if len(rates) < 2:
        return _check("undecided", f"{name} at fewer than two thicknesses")
    trend = _trend(rates)
    verdict = {"falls": "reproduced", "falls within errors": "partly"}.get(trend,
                                                                           "not reproduced")
    measured = (", ".join(_fmt_rate(math.exp(y)) for _, y, _ in rates)
                + f" at ΔR/R = {', '.join(f'{t:g}' for t, _, _ in rates)}: {trend}")
    error = max(e for _, _, e in rates)
    return _check(verdict, measured, f"±{100 * (math.exp(error) - 1):.0f} % each (at most)")


def crossover_start_falls(c):
    """Rule: ε̇_sc falls at every step to a thicker ring, and from the thinnest to the thickest
    ring by more than two combined errors (partly: every step falls, within the errors)."""
    return _falls_with_thickness("rate_sc", c.rings())


def crossover_end_falls(c):
    """Rule: as for ε̇_sc, with ε̇_f (the rings where spanning pieces end inside the grid)."""
    return _falls_with_thickness("rate_f", c.rings())


def _width(c, upper, lower):
    """[(thickness, ln(upper/lower), error)] of the rings that have both rates."""
    out = []
    for e in c.rings():
        a, b = rate_with_ln_error(e, upper), rate_with_ln_error(e, lower)
        if a is not None and b is not None:
            out.append((e["thickness"], math.log(a[0] / b[0]), math.hypot(a[1], b[1])))
    return out


def critical_thickness(c):
    """Rule: the width of the segmentation range, W = ε̇_sc/ε̇_c, falls with thickness (as
    ε̇_sc does); the critical thickness is where ln W, fitted linearly in ΔR/R over the rings,
    reaches 0 (W = 1: no segmentation left), reported when it lies in (0, 1]."""
    widths = _width(c, "rate_sc", "rate_c")
    if len(widths) < 2:
        return _check("undecided", "ε̇_sc/ε̇_c at fewer than two ring thicknesses")
    trend = _trend(widths)
    xs, ys = [w[0] for w in widths], [w[1] for w in widths]
    line = weighted_line(xs, ys, [None] * len(xs))  # unweighted: a trend, not a fit with errors
    critical = -line["intercept"] / line["slope"] if line["slope"] < 0 else None
    measured = ("W = " + ", ".join(f"{math.exp(y):.3g}" for y in ys)
                + f" at ΔR/R = {', '.join(f'{x:g}' for x in xs)} ({trend})")
    if critical is not None and 0.0 < critical <= 1.0:
        measured += f"; W = 1 extrapolated at ΔR/R ≈ {critical:.2f}"
    verdict = {"falls": "reproduced", "falls within errors": "partly"}.get(trend,
                                                                           "not reproduced")
    error = max(w[2] for w in widths)
    return _check(verdict, measured, f"W to ±{100 * (math.exp(error) - 1):.0f} %")


def crossover_closes(c):
    """Rule: the width of the crossover, X = ε̇_f/ε̇_sc, falls with thickness over the rings
    that have both (the disc has neither: closed); partly when it falls within the errors."""
    widths = _width(c, "rate_f", "rate_sc")
    if len(widths) < 2:
        return _check("undecided", "ε̇_f/ε̇_sc at fewer than two ring thicknesses"
                      + (f" (X = {math.exp(widths[0][1]):.3g} at ΔR/R = {widths[0][0]:g})"
                         if widths else ""))
    trend = _trend(widths)
    verdict = {"falls": "reproduced", "falls within errors": "partly"}.get(trend,
                                                                           "not reproduced")
    measured = ("X = " + ", ".join(f"{math.exp(y):.3g}" for _, y, _ in widths)
                + f" at ΔR/R = {', '.join(f'{t:g}' for t, _, _ in widths)} ({trend})")
    return _check(verdict, measured,
                  f"±{100 * (math.exp(max(w[2] for w in widths)) - 1):.0f} % each (at most)")


def weibull_shapes(c):
    """[(thickness, μ, error, spread, rates)] of the rings with a Weibull shape at
    MIN_SHAPE_RATES or more rates of their segmentation range (segmentation_weibull_shape)."""
    shapes = []
    for e in c.rings():
        mu = segmentation_weibull_shape(e)
        if mu is not None and mu[3] >= MIN_SHAPE_RATES:
            shapes.append((e["thickness"],) + mu)
    return shapes


def weibull_robust(c):
    """Rule: at every ring thickness with a shape at three or more rates of its segmentation
    range, the per-rate Weibull shapes μ spread by at most 20 % of their mean, and the means of
    the thicknesses lie within 20 % of each other (partly: one of the two). Only the shape is
    tested: the goodness of a Weibull fit is not."""
    shapes = weibull_shapes(c)
    if not shapes:
        return _check("undecided", "no ring thickness with Weibull shapes at three rates")
    within = all(s[3] <= ROBUST_SPREAD * s[1] for s in shapes)
    means = [s[1] for s in shapes]
    across = max(means) <= (1.0 + ROBUST_SPREAD) * min(means)
    verdict = ("reproduced" if within and across else
               "partly" if within or across else "not reproduced")
    measured = "; ".join(f"ΔR/R = {t:g}: μ = {m:.2f} (spread {s:.2f}, {n} rates)"
                         for t, m, _, s, n in shapes)
    return _check(verdict, measured, "; ".join(f"±{e:.2f}" for _, _, e, _, _ in shapes))


def alpha_mott_grady(c):
    """Rule: |α − 2/3| ≤ compare.alpha_tolerance (0.1) + 2σ at every ring thickness with a
    segmentation range (partly: at some)."""
    alphas = []
    for e in c.rings():
        a = e.get("alpha") or {}
        if is_finite_number(a.get("value")) and is_finite_number(e.get("rate_sc")):
            alphas.append((e["thickness"], a["value"], a.get("error") or 0.0))
    if not alphas:
        return _check("undecided", "no ring thickness with α over a segmentation range")
    ok = [abs(a - MOTT_GRADY_ALPHA) <= ALPHA_TOLERANCE + 2.0 * s for _, a, s in alphas]
    verdict = "reproduced" if all(ok) else "partly" if any(ok) else "not reproduced"
    measured = ", ".join(f"{a:.2f}" for _, a, _ in alphas) + \
        f" at ΔR/R = {', '.join(f'{t:g}' for t, _, _ in alphas)}"
    return _check(verdict, measured, ", ".join(f"±{s:.2g}" for _, _, s in alphas))


def tau_plateau(c):
    """Rule: the pooled τ of the planar regime (above ε̇_f; the disc: every rate) satisfies
    |τ − 3/2| ≤ compare.tau_tolerance (0.1) + 2σ, and the per-rate τ of the non-spanning pieces
    falls with the rate (least-squares slope against ln ε̇ over the rates above ε̇_sc, fits at
    the bound of the search left out). Reproduced: both at every thickness that has a planar τ;
    partly: either somewhere; the τ verdict of the window (power law, truncated, log-normal)
    is quoted."""
    rows, ok_plateau, ok_trend = [], [], []
    for e in c.entries:
        tp = e.get("tau_planar") or {}
        tau = tp.get("value") if is_finite_number(tp.get("value")) else None
        start = e.get("rate_sc") if is_finite_number(e.get("rate_sc")) else 0.0
        pts = [(math.log(p["strain_rate"]), p["tau"]) for p in e.get("points", [])
               if is_finite_number(p.get("tau")) and not p.get("tau_at_bound")
               and p["strain_rate"] >= start]
        line = (weighted_line([x for x, _ in pts], [y for _, y in pts], [None] * len(pts))
                if len(pts) >= 3 else None)
        slope = line["slope"] if line else None
        if tau is None and slope is None:
            continue
        at_bound = tau is not None and fit_at_bound(tp)
        error = tp.get("error") if is_finite_number(tp.get("error")) else 0.0
        if tau is not None and not at_bound:
            ok_plateau.append(abs(tau - PLANAR_TAU) <= TAU_TOLERANCE + 2.0 * error)
        if slope is not None:
            ok_trend.append(slope < 0)
        text = f"ΔR/R = {e['thickness']:g}: "
        text += (f"τ_planar {tau:.2f} ± {error:.2g} ({tp.get('verdict', '')})"
                 + (" at the fit's bound" if at_bound else "")) if tau is not None else \
            "no planar τ"
        if slope is not None:
            text += f", dτ/d ln ε̇ = {slope:+.2f} over {len(pts)} rates"
        rows.append(text)
    if not rows:
        return _check("undecided", "no τ of non-spanning pieces")
    both = ok_plateau and all(ok_plateau) and ok_trend and all(ok_trend)
    verdict = ("reproduced" if both else
               "partly" if any(ok_plateau) or any(ok_trend) else "not reproduced")
    return _check(verdict, "; ".join(rows), "")


def nu_collapse(c):
    """Rule: ν of the collapse of S(ε̇·ΔR^ν) and ν of the direct fit ε̇_s ∝ ΔR^−ν are both
    positive beyond 2σ and agree within compare.nu_tolerance (0.2) + 2σ; not reproduced when
    either is negative beyond 2σ (S then shifts the other way with thickness); partly
    otherwise."""
    nc, nd = c.summary.get("nu_collapse") or {}, c.summary.get("nu_direct") or {}
    if not (is_finite_number(nc.get("value")) and is_finite_number(nd.get("value"))):
        return _check("undecided", "ν not fitted (fewer than two thicknesses shatter)")
    ec, ed = nc.get("error") or 0.0, nd.get("error") or 0.0
    positive = nc["value"] > 2 * ec and nd["value"] > 2 * ed
    agree = abs(nc["value"] - nd["value"]) <= NU_TOLERANCE + 2.0 * math.hypot(ec, ed)
    negative = nc["value"] < -2 * ec or nd["value"] < -2 * ed
    verdict = ("reproduced" if positive and agree else
               "not reproduced" if negative or not agree else "partly")
    return _check(verdict, f"ν_collapse {nc['value']:.2f}, ν_direct {nd['value']:.2f}",
                  f"±{ec:.2g}, ±{ed:.2g}")


def spanning_rows(c):
    """{thickness: points.csv row} of the point each ring's spanning share is read at: the first
    sampled rate above ε̇_c at which every realisation broke (rings in thickness order)."""
    chosen = {}
    for e in c.rings():
        if not is_finite_number(e.get("rate_c")):
            continue
        rows = [r for r in c.rows_at(e["thickness"])
                if float(r["strain_rate"]) > e["rate_c"]
                and (_number(r, "fraction_broken") or 0.0) >= 1.0
                and _number(r, "number_fraction_spanning") is not None]
        if rows:
            chosen[e["thickness"]] = rows[0]
    return chosen


def spanning_above_threshold(c):
    """Rule: at the first sampled rate above ε̇_c of every ring at which every realisation broke
    (an intact ring would count as one spanning piece), at least 80 % of the fragments are
    spanning segments (mean number fraction over the realisations, within 2 standard errors;
    partly: at some rings)."""
    shares = [(t, float(r["strain_rate"]), _number(r, "number_fraction_spanning"),
               _number(r, "number_fraction_spanning_se") or 0.0)
              for t, r in spanning_rows(c).items()]
    if not shares:
        return _check("undecided", "no ring with a sampled rate above ε̇_c where all broke")
    ok = [s >= NEARLY_ALL_SPANNING - 2.0 * se for _, _, s, se in shares]
    verdict = "reproduced" if all(ok) else "partly" if any(ok) else "not reproduced"
    measured = "; ".join(f"ΔR/R = {t:g} at {r:.3g}: {100 * s:.0f} %" for t, r, s, _ in shares)
    return _check(verdict, measured, ", ".join(f"±{100 * se:.0f} %" for *_, se in shares))


def complete_shattering(c):
    """Rule: at the highest rate of the grid, S = 1 − s ≤ 0.05 (within 2 standard errors) at
    every thickness; partly: every thickness has shattered (S < 1/2) without being complete."""
    values = []
    for e in c.entries:
        rows = c.rows_at(e["thickness"])
        if rows and _number(rows[-1], "S") is not None:
            values.append((e["thickness"], float(rows[-1]["strain_rate"]), _number(rows[-1], "S"),
                           _number(rows[-1], "S_se") or 0.0))
    if not values:
        return _check("undecided", "no S in points.csv")
    complete = [s - 2.0 * se <= COMPLETE_SHATTERING for _, _, s, se in values]
    shattered = [s < 0.5 for _, _, s, _ in values]
    verdict = ("reproduced" if all(complete) else
               "partly" if all(shattered) else "not reproduced")
    measured = f"S at rate {values[0][1]:g}: " + ", ".join(
        f"{s:.2f} (ΔR/R = {t:g})" for t, _, s, _ in values)
    return _check(verdict, measured, ", ".join(f"±{se:.2g}" for *_, se in values))


#: The reference study's claims (docs/reproduction.md lists each with its source).
CLAIMS = (
    ("threshold_flat", "the breakup threshold ε̇_c is nearly flat in thickness", threshold_flat),
    ("spanning_above_threshold", "just above the threshold nearly all fragments span the ring",
     spanning_above_threshold),
    ("crossover_start_falls", "ε̇_sc falls with thickness", crossover_start_falls),
    ("crossover_end_falls", "ε̇_f falls with thickness", crossover_end_falls),
    ("critical_thickness", "beyond a critical thickness the segmentation is narrow",
     critical_thickness),
    ("crossover_closes", "the crossover closes at larger thickness", crossover_closes),
    ("weibull_robust", "spanning masses are Weibull-like with a robust shape", weibull_robust),
    ("alpha_mott_grady", "⟨m⟩ ∝ ε̇^−α between ε̇_c and ε̇_sc with α near Mott–Grady's 2/3",
     alpha_mott_grady),
    ("tau_plateau", "τ falls with the rate to a plateau at 3/2 above ε̇_f", tau_plateau),
    ("nu_collapse", "S collapses as a function of ε̇·ΔR^ν", nu_collapse),
    ("complete_shattering", "at high rates the ring shatters completely into single elements",
     complete_shattering),
)


def check(campaign_dirs):
    """{"campaigns": [...], "claims": [{"claim", "text", "rule", "results": [{R, dir, verdict,
    measured, uncertainty}]}]}."""
    if not campaign_dirs:
        raise StudyError("no campaign directory given")
    return check_campaigns([Campaign(d) for d in campaign_dirs])


def check_campaigns(campaigns):
    """check() of campaigns already read (Campaign objects)."""
    claims = []
    for key, text, rule in CLAIMS:
        results = []
        for c in campaigns:
            result = rule(c)
            result.update({"R": c.radius, "dir": c.path})
            results.append(result)
        claims.append({"claim": key, "text": text,
                       "rule": " ".join(rule.__doc__.split()).removeprefix("Rule: "),
                       "results": results})
    return {"campaigns": [{"dir": c.path, "R": c.radius} for c in campaigns], "claims": claims}


def markdown(result):
    lines = ["| claim | R | measured | uncertainty | verdict |", "|---|---|---|---|---|"]
    for claim in result["claims"]:
        for k, r in enumerate(claim["results"]):
            lines.append(f"| {claim['text'] if k == 0 else ''} | {r['R']:g} | {r['measured']} | "
                         f"{r['uncertainty'] or '—'} | **{r['verdict']}** |")
    lines += ["", "Rules:", ""]
    lines += [f"- *{c['text']}*: {c['rule']}" for c in result["claims"]]
    return "\n".join(lines) + "\n"


def main(argv=None):
    return table_tool_main(argv, "reproduction",
                           "Check the reference study's claims against ringfrag campaigns.",
                           "campaign directories", check, markdown, StudyError)


if __name__ == "__main__":
    sys.exit(main())
