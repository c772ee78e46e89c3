# SPDX-License-Identifier: GPL-3.0-or-later
"""Python access to ringfrag's outputs (numpy + h5py, from Debian).

``read_run(dir)`` reads the files of one run (``ringfrag dem``, ``fem`` or ``run``),
``read_campaign(dir)`` those of a campaign (``ringfrag sweep`` / ``analyze``). The figures of a
campaign and of a comparison are drawn by :mod:`ringfrag.figures` and
:mod:`ringfrag.comparison_figures` (matplotlib) and written by :mod:`ringfrag.draw`. Campaigns
at several radii are set side by side by :mod:`ringfrag.finite_size`, and the reference study's
claims checked against campaigns by :mod:`ringfrag.reproduction` (docs/reproduction.md).

``mesh``, ``run``, ``sweep`` and ``analyze`` run the jobs of the command line in this process
(:mod:`ringfrag.inprocess`, over the compiled ``ringfrag._native``; docs/python.md). The tables
and the store are pandas DataFrames through ``Campaign.frame(name)`` and ``Run.frame(name)``.
"""

import pkgutil

# The compiled module is built into build/python/ringfrag (a folder of the same name on the
# path: PYTHONPATH=python:build/python) or installed into this folder.
__path__ = pkgutil.extend_path(__path__, __name__)

from ringfrag.reader import (
    FRAGMENT_TYPES,
    Campaign,
    KeptState,
    Run,
    read_campaign,
    read_csv_columns,
    read_kept_state,
    read_run,
)
from ringfrag.inprocess import analyze, mesh, methods, resolve_config, run, sweep

__all__ = [
    "FRAGMENT_TYPES",
    "Campaign",
    "KeptState",
    "Run",
    "read_campaign",
    "read_csv_columns",
    "read_kept_state",
    "read_run",
    "analyze",
    "mesh",
    "methods",
    "resolve_config",
    "run",
    "sweep",
]
