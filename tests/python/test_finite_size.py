# SPDX-License-Identifier: GPL-3.0-or-later
"""ringfrag.finite_size: the 1/R fits recover what synthetic campaigns were made with, the
uncertainties enter as documented, and bad input is refused naming the directory."""

import importlib
import json
import math
import os
import shutil
import tempfile
import unittest

from ringfrag import finite_size


def _thickness_entry(thickness, radius, *, tau_inf=1.5, tau_a=12.0, rate_c_inf=0.002,
                     rate_a=-6.0, mu=(3.0, 0.2), tau_flag=None):
    """A per_thickness entry whose quantities follow X_inf + a/R exactly (rates in ln)."""
    rate_c = rate_c_inf * math.exp(rate_a / radius)
    points = [
        # inside the segmentation range, enough spanning masses: counted
        {"strain_rate": 0.01, "spanning_mass": {"n": 100},
         "weibull_mu": {"value": mu[0], "error": mu[1]}},
        {"strain_rate": 0.02, "spanning_mass": {"n": 100},
         "weibull_mu": {"value": mu[0] + 0.4, "error": 2.0 * mu[1]}},
        # too few spanning masses, and outside the range: not counted
        {"strain_rate": 0.03, "spanning_mass": {"n": 5},
         "weibull_mu": {"value": 100.0, "error": 0.01}},
        {"strain_rate": 5.0, "spanning_mass": {"n": 500},
         "weibull_mu": {"value": -100.0, "error": 0.01}},
    ]
    entry = {
        "thickness": thickness,
        "rate_c": rate_c,
        "rate_c_uncertainty": {"standard_error": 0.1 * rate_c},
        "rate_c_bracket": {"ratio": 1.1},
        "rate_sc": 0.5,
        "rate_sc_uncertainty": {"standard_error": None},
        "rate_sc_bracket": {"ratio": None},
        "rate_f": None,
        "rate_s": 1.0,
        "tau_planar": {"value": tau_inf + tau_a / radius, "error": 0.05},
        "alpha": {"value": 0.6, "error": None},
        "points": points,
    }
    if tau_flag is not None:  # summaries written since the flag exists
        entry["tau_planar"]["tau_at_bound"] = tau_flag
    return entry


def _write_campaign(root, name, radius, thicknesses, nu=(0.3, 0.02), nu_direct=(0.35, 0.03),
                    **kw):
    path = os.path.join(root, name)
    os.makedirs(path)
    with open(os.path.join(path, "sweep.toml"), "w", encoding="utf-8") as f:
        f.write(f"[ring]\nR = {radius!r}\n\n[sweep]\nmethod = \"dem\"\n")
    summary = {
        "realizations": 8,
        "thicknesses": thicknesses,
        "refinement": {"enabled": True},
        "nu_collapse": {"value": nu[0] + 3.0 / radius, "error": nu[1]},
        "nu_direct": ({"value": nu_direct[0], "error": nu_direct[1]} if nu_direct
                      else {"value": None, "error": None}),
        "per_thickness": [_thickness_entry(t, radius, **kw) for t in thicknesses],
        "provenance": {"commit": "test"},
    }
    with open(os.path.join(path, "summary.json"), "w", encoding="utf-8") as f:
        json.dump(summary, f)
    return path


def _series(result, quantity, thickness):
    (s,) = [s for s in result["series"]
            if s["quantity"] == quantity and s["thickness"] == thickness]
    return s


class FiniteSizeTest(unittest.TestCase):
    def setUp(self):
        self.root = tempfile.mkdtemp(prefix="ringfrag-finite-size-")
        self.addCleanup(shutil.rmtree, self.root, ignore_errors=True)

    def test_the_fit_recovers_an_exact_one_over_r_law(self):
        dirs = [_write_campaign(self.root, f"r{r}", float(r), [0.05, 0.4]) for r in (30, 60, 120)]
        result = finite_size.study(dirs)
        self.assertEqual(result["radii"], [30.0, 60.0, 120.0])
        self.assertEqual(result["thicknesses"], [0.05, 0.4])
        tau = _series(result, "tau_planar", 0.05)
        # exact data: intercept and slope to rounding, chi2 zero with one degree of freedom
        self.assertAlmostEqual(tau["fit"]["extrapolated"], 1.5, places=10)
        self.assertAlmostEqual(tau["fit"]["slope"], 12.0, places=8)
        self.assertEqual(tau["fit"]["dof"], 1)
        self.assertAlmostEqual(tau["fit"]["chi2"], 0.0, places=12)
        # a rate is fitted in ln: ln(rate_c) = ln(0.002) - 6/R
        rate_c = _series(result, "rate_c", 0.4)
        self.assertAlmostEqual(rate_c["fit"]["extrapolated"], 0.002, places=12)
        self.assertAlmostEqual(rate_c["fit"]["slope"], -6.0, places=8)
        # the exponent of rate_c in R: ln(rate_c) - ln(0.002) = -6/R is no power law; checked
        # against the least-squares slope of ln(rate) on ln(R) by hand
        xs = [math.log(r) for r in (30.0, 60.0, 120.0)]
        ys = [math.log(0.002) - 6.0 / r for r in (30.0, 60.0, 120.0)]
        mx, my = sum(xs) / 3, sum(ys) / 3
        beta = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
        self.assertAlmostEqual(rate_c["fit"]["radius_exponent"], beta, places=10)
        nu = _series(result, "nu_collapse", None)
        self.assertAlmostEqual(nu["fit"]["extrapolated"], 0.3, places=10)

    def test_errors_enter_as_documented(self):
        dirs = [_write_campaign(self.root, f"r{r}", float(r), [0.1]) for r in (30, 60)]
        result = finite_size.study(dirs)
        rate_c = _series(result, "rate_c", 0.1)
        # ln error: bootstrap 10 % combined with a bracket of ratio 1.1 (uniform: ln r / sqrt 12)
        expected = math.sqrt(0.1**2 + math.log(1.1) ** 2 / 12.0)
        self.assertAlmostEqual(rate_c["error"][0], expected, places=12)
        # two radii: the line through both, no chi2
        self.assertEqual(rate_c["fit"]["dof"], 0)
        self.assertIsNone(rate_c["fit"]["chi2"])
        # no bootstrap error and no bracket: the rate has no uncertainty to weigh with
        self.assertEqual(_series(result, "rate_sc", 0.1)["error"], [0.0, 0.0])
        # mu: the inverse-variance mean of the two counted points only
        w1, w2 = 1.0 / 0.2**2, 1.0 / 0.4**2
        mu = _series(result, "weibull_mu", 0.1)
        self.assertAlmostEqual(mu["value"][0], (w1 * 3.0 + w2 * 3.4) / (w1 + w2), places=12)
        self.assertAlmostEqual(mu["error"][0], 1.0 / math.sqrt(w1 + w2), places=12)
        self.assertEqual(mu["points"][0]["rates"], 2)
        self.assertAlmostEqual(mu["points"][0]["spread"], 0.2, places=12)  # of 3.0 and 3.4
        # a quantity without a value at any radius has no points and no fit
        self.assertEqual(_series(result, "rate_f", 0.1)["R"], [])

    def test_nu_is_taken_only_from_campaigns_whose_rings_shatter(self):
        # no direct fit of eps_s (fewer than two thicknesses shatter): its collapse is left out
        a = _write_campaign(self.root, "a", 30.0, [0.1])
        b = _write_campaign(self.root, "b", 60.0, [0.1], nu_direct=None)
        result = finite_size.study([a, b])
        self.assertEqual(_series(result, "nu_collapse", None)["R"], [30.0])
        self.assertEqual(_series(result, "nu_direct", None)["R"], [30.0])
        self.assertIsNone(_series(result, "nu_collapse", None)["fit"])

    def test_noisy_data_extrapolate_within_their_uncertainty(self):
        # tau = 1.5 + 12/R, shifted by +-1 sigma (sigma 0.05): the intercept's error bounds it
        radii = (30.0, 60.0, 120.0)
        dirs = [_write_campaign(self.root, f"r{int(r)}", r, [0.05],
                                tau_inf=1.5 + (0.05 if k % 2 else -0.05))
                for k, r in enumerate(radii)]
        tau = _series(finite_size.study(dirs), "tau_planar", 0.05)
        fit = tau["fit"]
        self.assertLess(abs(fit["extrapolated"] - 1.5), 3.0 * fit["intercept_error"])
        self.assertGreater(fit["chi2"], 0.0)

    def test_a_rate_proportional_to_r_has_exponent_one(self):
        # a rate fixed in units of l0 (a constant raw rate) doubles with R in units of v_e/R
        self.assertAlmostEqual(finite_size.radius_exponent([30.0, 60.0, 120.0],
                                                           [1.0, 2.0, 4.0], [0.1, 0.1, 0.1])[0],
                               1.0, places=12)

    def test_a_tau_at_the_bound_of_its_fit_is_no_value(self):
        # tau = 3.999 is the upper end of the fit's search interval (common/src/statistics/fits.cpp)
        a = _write_campaign(self.root, "a", 30.0, [0.15], tau_inf=3.999, tau_a=0.0)
        b = _write_campaign(self.root, "b", 60.0, [0.15], tau_inf=2.0, tau_a=0.0)
        tau = _series(finite_size.study([a, b]), "tau_planar", 0.15)
        self.assertEqual(tau["R"], [60.0])
        self.assertIsNone(tau["fit"])

    def test_the_summary_s_own_bound_flag_decides_when_it_is_there(self):
        # where the flag is written it decides, not the value (made to differ here so that the
        # test tells them apart): flagged is dropped, unflagged kept, no flag: the value decides
        a = _write_campaign(self.root, "a", 30.0, [0.15], tau_inf=2.5, tau_a=0.0, tau_flag=True)
        b = _write_campaign(self.root, "b", 60.0, [0.15], tau_inf=3.0, tau_a=0.0, tau_flag=False)
        c = _write_campaign(self.root, "c", 120.0, [0.15], tau_inf=2.0, tau_a=0.0)
        tau = _series(finite_size.study([a, b, c]), "tau_planar", 0.15)
        self.assertEqual(tau["R"], [60.0, 120.0])

    def test_only_shared_thicknesses_are_compared(self):
        a = _write_campaign(self.root, "a", 30.0, [0.05, 0.15])
        b = _write_campaign(self.root, "b", 120.0, [0.05, 0.1])
        result = finite_size.study([a, b])
        self.assertEqual(result["thicknesses"], [0.05])

    def test_bad_input_is_refused_naming_it(self):
        a = _write_campaign(self.root, "a", 30.0, [0.05])
        b = _write_campaign(self.root, "b", 30.0, [0.05])
        with self.assertRaisesRegex(finite_size.StudyError, "R = 30 again"):
            finite_size.study([a, b])
        with self.assertRaisesRegex(finite_size.StudyError, "two or more radii"):
            finite_size.study([a])
        empty = os.path.join(self.root, "empty")
        os.makedirs(empty)
        with self.assertRaisesRegex(finite_size.StudyError, "empty: not a finished campaign"):
            finite_size.study([a, empty])

    def test_main_writes_the_tables(self):
        dirs = [_write_campaign(self.root, f"r{r}", float(r), [0.05]) for r in (30, 60, 120)]
        out = os.path.join(self.root, "study")
        try:
            importlib.import_module("matplotlib")
            have_plot = True
        except ImportError:
            have_plot = False
        status = finite_size.main(["--out", out, "--format", "png", *dirs])
        self.assertEqual(status, 0 if have_plot else 3)
        with open(os.path.join(out, "finite_size.json"), encoding="utf-8") as f:
            self.assertEqual(json.load(f)["radii"], [30.0, 60.0, 120.0])
        with open(os.path.join(out, "finite_size.csv"), encoding="utf-8") as f:
            rows = f.read().splitlines()
        self.assertTrue(rows[0].startswith("quantity,thickness,R,value,error"))
        self.assertTrue(any(r.startswith("tau_planar,0.05,30.0,") for r in rows))
        with open(os.path.join(out, "finite_size.md"), encoding="utf-8") as f:
            table = f.read()
        self.assertIn("| R = 30 | R = 60 | R = 120 |", table)
        self.assertIn("| $\\tau$ (planar) | 0.05 | 1.9 ± 0.05 | 1.7 ± 0.05 | 1.6 ± 0.05 "
                      "| 1.5 ± ", table)
        self.assertIn("β of X ∝ R^β", table)
        if have_plot:
            self.assertTrue(os.path.isfile(os.path.join(out, "plots", "finite_size.png")))
        self.assertEqual(finite_size.main(["--out", out, dirs[0]]), 2)


if __name__ == "__main__":
    unittest.main()
