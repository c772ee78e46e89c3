# SPDX-License-Identifier: GPL-3.0-or-later
"""ringfrag's jobs run in this Python process (the compiled module ``ringfrag._native``).

Each function takes the path of the same code as the command line — ``mesh``, ``run`` (``dem``,
``fem``), ``sweep`` and ``analyze`` — and writes the same files when given ``out``; the results
come back as the reader's classes (:class:`ringfrag.reader.Run`,
:class:`ringfrag.reader.Campaign`) with numpy arrays, without reading any file back. docs/python.md.

The configuration ``config`` is one of: None (the defaults), the path of a TOML file (as
``ringfrag dem FILE``), or a dict — nested (``{"ring": {"R": 60}}``) or with dotted keys
(``{"ring.R": 60}``). ``set`` adds ``key=value`` texts or a dict on top, as ``--set`` does. A bad
key or value raises :class:`ConfigError` (a ValueError) naming the key. Ctrl-C stops a run at its
step boundary (a campaign keeps its finished runs) and raises KeyboardInterrupt.
"""

import json
import os
import sys
import threading

import numpy as np

from ringfrag.reader import Fragments, Run, _units, _h5py, read_campaign

try:
    from ringfrag import _native
except ImportError as _error:  # a package without its compiled part (pip install ./python)
    _native = None
    _IMPORT_ERROR = _error

__all__ = ["ConfigError", "Mesh", "analyze", "methods", "mesh", "resolve_config", "run", "sweep"]


def _module():
    if _native is None:
        raise ImportError(
            "ringfrag._native is not built or not on the path: build the project (it is built "
            "into build/python; PYTHONPATH=python:build/python) or install it (cmake --install, "
            f"the .deb) ({_IMPORT_ERROR})"
        )
    return _native


class _Missing(Exception):
    pass


ConfigError = _native.ConfigError if _native is not None else _Missing
InstabilityError = _native.InstabilityError if _native is not None else _Missing


def _toml_value(key, value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_toml_value(key, v) for v in value) + "]"
    raise ValueError(f"{key}: a value of type {type(value).__name__} has no TOML form")


def _flatten(table, prefix=""):
    """{"ring": {"R": 60}} -> ["ring.R=60"], in the dict's order."""
    out = []
    for key, value in table.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.extend(_flatten(value, name + "."))
        else:
            out.append(f"{name}={_toml_value(name, value)}")
    return out


def _overrides(config, set):
    """The TOML file (or None) and the --set texts of a config and its overrides."""
    file = None
    overrides = []
    if isinstance(config, dict):
        overrides.extend(_flatten(config))
    elif config is not None:
        file = os.fspath(config)
    if isinstance(set, dict):
        overrides.extend(_flatten(set))
    elif isinstance(set, str):
        overrides.append(set)
    else:
        overrides.extend(set)
    return file, overrides


def _in_main_thread():
    return threading.current_thread() is threading.main_thread()


def _progress(progress):
    return sys.stderr.isatty() if progress is None else bool(progress)


def _out(out):
    return "" if out is None else os.fspath(out)


def methods():
    """The methods of this build, e.g. ["dem", "fem"]."""
    return list(_module().methods())


def resolve_config(config=None, *, set=(), docs=False):
    """The resolved configuration as TOML text (every key; with ``docs`` each key's doc line),
    as ``ringfrag config`` prints it."""
    file, overrides = _overrides(config, set)
    return _module().resolve_config(file, overrides, docs)


class Mesh:
    """The Voronoi ring mesh of a configuration (what ``ringfrag mesh`` writes into mesh.h5)."""

    def __init__(self, arrays):
        self.summary = json.loads(arrays["summary"])  #: summary.json's fields
        self.cell_vertices = arrays["cell_vertices"]  #: (n_vertices, 2) [l0]
        self.cell_vertex_offset = arrays["cell_vertex_offset"]  #: (n_cells + 1)
        self.cell_area = arrays["cell_area"]  #: [l0^2]
        self.cell_centroid = arrays["cell_centroid"]  #: (n_cells, 2) [l0]
        self.on_inner_surface = arrays["on_inner_surface"]  #: bool per cell
        self.on_outer_surface = arrays["on_outer_surface"]  #: bool per cell
        self.links = arrays["links"]  #: (n_links, 2) cell ids, a < b
        self.attributes = dict(arrays["attributes"])  #: radii [l0], thickness, seed, areas, counts

    @property
    def n_cells(self):
        return len(self.cell_area)

    def __repr__(self):
        return (
            f"<Mesh: {self.n_cells} cells, {len(self.links)} links, R = "
            f"{self.attributes['outer_radius']:g} l0, dR/R = {self.attributes['thickness']:g}; "
            "fields: summary, cell_vertices, cell_vertex_offset, cell_area, cell_centroid, "
            "on_inner_surface, on_outer_surface, links, attributes>"
        )


def mesh(config=None, *, set=(), out=None):
    """The mesh of ``config`` as a :class:`Mesh`; with ``out`` its files too (``ringfrag mesh``)."""
    file, overrides = _overrides(config, set)
    return Mesh(_module().mesh(file, overrides, _out(out)))


def _run_from_arrays(arrays, out):
    summary = json.loads(arrays["summary"])
    f = arrays["fragments"]
    fragments = Fragments.from_columns(
        *(f[name] for name in ("mass", "n_cells", "type", "powder", "center_of_mass", "velocity"))
    )
    m = arrays["mesh"]
    units = {}
    if out is not None:
        with _h5py().File(os.path.join(os.fspath(out), "run.h5"), "r") as h5:
            units = _units(h5)
    return Run(
        dir=None if out is None else os.fspath(out),
        summary=summary,
        method=summary.get("method", ""),
        fragments=fragments,
        cell_fragment=f["cell_fragment"],
        cell_vertices=m["cell_vertices"],
        cell_vertex_offset=m["cell_vertex_offset"],
        cell_area=m["cell_area"],
        mesh_attributes=dict(m["attributes"]),
        time_series=dict(arrays["time_series"]),
        final=dict(arrays["final"]),
        units=units,
        config_toml=arrays["config"],
    )


def run(config=None, *, method="dem", set=(), out=None, restart=False, progress=None):
    """One run of ``method`` ("dem", "fem"; ``methods()``) as ``ringfrag METHOD`` does it.

    Returns a :class:`ringfrag.reader.Run` built from the run's own arrays (``dir`` is None
    without ``out``; ``config_toml`` is the configuration as run). With ``out`` the run writes
    the command's files there (and a checkpoint while it runs; ``restart=True`` continues an
    interrupted one); without, it writes nothing. ``progress``: the progress line on stderr
    (default: when stderr is a terminal).
    """
    file, overrides = _overrides(config, set)
    arrays = _module().run(
        method, file, overrides, _out(out), restart, _progress(progress), _in_main_thread()
    )
    return _run_from_arrays(arrays, out)


def sweep(config=None, *, out, set=(), retry_failed=False, progress=None, figures=False):
    """A campaign, as ``ringfrag sweep`` runs it into directory ``out`` (resumable: what is
    done there is kept), then its analysis (tables, summary.json; the figures too with
    ``figures=True``). Returns the :class:`ringfrag.reader.Campaign` of ``out``."""
    file, overrides = _overrides(config, set)
    outcome = _module().sweep(
        file, overrides, os.fspath(out), retry_failed, _progress(progress), figures, _in_main_thread()
    )
    _say(outcome)
    return read_campaign(os.fspath(out))


def analyze(dir, *, figures=False):
    """The analysis of a campaign directory, as ``ringfrag analyze`` (figures with
    ``figures=True``). Returns its :class:`ringfrag.reader.Campaign`."""
    _say(_module().analyze(os.fspath(dir), figures))
    return read_campaign(os.fspath(dir))


def _say(analysis):
    """On stderr, as the command says them: the journals' invalid lines (analyze; the sweep has
    said them itself), and why the figures were not drawn (the tables are written all the same)."""
    for line in analysis.get("journal_warnings", ()):
        print(line, file=sys.stderr)
    if analysis["figures_message"]:
        print(analysis["figures_message"], file=sys.stderr)
