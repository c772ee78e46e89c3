# SPDX-License-Identifier: GPL-3.0-or-later
"""Python access to ringfrag's outputs (numpy + h5py, from Debian).

``read_run(dir)`` reads the files of one run (``ringfrag dem``, ``fem`` or ``run``),
``read_campaign(dir)`` those of a campaign (``ringfrag sweep`` / ``analyze``). The figures of a
campaign and of a comparison are drawn by :mod:`ringfrag.figures` and
:mod:`ringfrag.comparison_figures` (matplotlib) and written by :mod:`ringfrag.draw`. Campaigns
at several radii are set side by side by :mod:`ringfrag.finite_size`, and the reference study's
claims checked against campaigns by :mod:`ringfrag.reproduction` (docs/reproduction.md).
"""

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

__all__ = [
    "FRAGMENT_TYPES",
    "Campaign",
    "KeptState",
    "Run",
    "read_campaign",
    "read_csv_columns",
    "read_kept_state",
    "read_run",
]
