# SPDX-License-Identifier: GPL-3.0-or-later
"""The analysis' rules that the tables and the figures share, in one place: the interval the τ
fit searches and the fewest spanning pieces behind a per-point Weibull shape. A module of its
own below both ringfrag.finite_size and ringfrag.figures, so that neither imports the other."""

#: The interval the τ fit searches (common/src/statistics/fits.cpp, kTauLow and kTauHigh): a τ this close
#: to an end is the bound, not a fit, and is left out of the extrapolation.
TAU_SEARCH = (1e-3, 4.0 - 1e-3)

#: Fewest spanning masses behind a per-point Weibull shape that enters μ of a thickness (and a
#: grid point of spanning_collapse).
MIN_SPANNING = 30


def tau_at_bound(tau):
    """Whether a fitted τ is an end of the search interval (as near_tau_bound in fits.cpp)."""
    return not TAU_SEARCH[0] + 1e-6 < tau < TAU_SEARCH[1] - 1e-6
