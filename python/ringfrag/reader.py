# SPDX-License-Identifier: GPL-3.0-or-later
"""Readers of ringfrag's output directories into numpy arrays and column tables.

The layouts are those of docs/output.md (a run) and docs/campaigns.md (a campaign). Only numpy,
h5py and the standard library are used. A directory that does not exist, or that holds another
kind of output than the one asked for, raises FileNotFoundError or ValueError naming the path.
"""

import csv
import dataclasses
import glob
import json
import math
import os
import re

import numpy as np

#: The fragment types in the order of their codes (common/fragments.hpp, FragmentType).
FRAGMENT_TYPES = ("spanning", "inner_surface", "outer_surface", "bulk")


# --- small helpers ------------------------------------------------------------------------------


def _h5py():
    try:
        import h5py  # noqa: PLC0415 (imported when a file is read, so the figures of the tables
        #                 work without it)
    except ImportError as error:  # pragma: no cover - Debian's python3-h5py is a dependency
        raise ImportError("ringfrag: reading HDF5 files needs python3-h5py") from error
    return h5py


def _pandas():
    try:
        import pandas
    except ImportError as error:  # pragma: no cover - a dependency of the package
        raise ImportError(f"the DataFrames need pandas (Debian: apt-get install python3-pandas): {error}")
    return pandas


# One name per quantity in the DataFrames: the tables' column `strain_rate` is the normalised
# rate ε̇R/v_e, which the runs' records and the summaries call strain_rate_normalized.
_FRAME_NAMES = {"strain_rate": "strain_rate_normalized"}


def _frame(columns):
    """A DataFrame of {column: array}, the rate column named as everywhere else."""
    pandas = _pandas()
    return pandas.DataFrame({_FRAME_NAMES.get(name, name): value for name, value in columns.items()})


def _require_dir(path):
    if not os.path.isdir(path):
        raise FileNotFoundError(f"{path}: no such directory")


def _read_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except json.JSONDecodeError as error:
        raise ValueError(f"{path}: not valid JSON ({error})") from error


def _marker(path):
    """The kind named by DIR/.ringfrag ('run', 'campaign', ...), or None without a marker."""
    marker = os.path.join(path, ".ringfrag")
    if not os.path.isfile(marker):
        return None
    with open(marker, encoding="utf-8") as f:
        return f.read().strip()


def _number(text):
    return math.nan if text == "" else float(text)


def read_csv_columns(path):
    """A CSV table with a header line as a dict {column: numpy array}, in the file's order.

    A column whose cells are all numbers (an empty cell is a number missing: NaN) is a float
    array; any other column is an array of str. Raises FileNotFoundError when the file is missing
    and ValueError when a row has another number of cells than the header.
    """
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{path}: no such file")
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError(f"{path}: empty table (no header line)")
    header, body = rows[0], rows[1:]
    for k, row in enumerate(body, start=2):
        if len(row) != len(header):
            raise ValueError(f"{path}: line {k} has {len(row)} cells, the header {len(header)}")
    columns = {}
    for c, name in enumerate(header):
        cells = [row[c] for row in body]
        try:
            columns[name] = np.array([_number(v) for v in cells], dtype=float)
        except ValueError:
            columns[name] = np.array(cells, dtype=str)
    return columns


def _group_arrays(group):
    """Every dataset directly under an h5py group as {name: numpy array}."""
    return {name: item[()] for name, item in group.items() if not hasattr(item, "keys")}


def _text(value):
    """An HDF5 attribute as Python gives text: str, not bytes (fixed-length strings come as bytes)."""
    return value.decode() if isinstance(value, bytes) else value


def _attributes(obj):
    """The attributes of an HDF5 object, text as str."""
    return {name: _text(value) for name, value in obj.attrs.items()}


def _units(f):
    """{dataset path: its unit} of every dataset of an open file that states one."""
    units = {}

    def visit(name, obj):
        if not hasattr(obj, "keys") and "units" in obj.attrs:
            units[name] = str(_text(obj.attrs["units"]))

    f.visititems(visit)
    return units


def _sizes(obj, names):
    """"name: shape" of the array fields of a record, for a short repr."""
    parts = []
    for name in names:
        value = getattr(obj, name)
        if isinstance(value, np.ndarray):
            parts.append(f"{name}{list(value.shape)}")
        elif isinstance(value, dict):
            parts.append(f"{name}{{{len(value)}}}")
    return ", ".join(parts)


def _type_names(codes):
    codes = np.asarray(codes, dtype=int)
    bad = (codes < 0) | (codes >= len(FRAGMENT_TYPES))
    if bad.any():
        raise ValueError(f"fragment type code {codes[bad][0]} is not one of 0..3")
    return np.array(FRAGMENT_TYPES, dtype=str)[codes] if codes.size else np.array([], dtype=str)


def _polygons(vertices, offsets):
    return [vertices[offsets[c] : offsets[c + 1]] for c in range(len(offsets) - 1)]


# --- a run --------------------------------------------------------------------------------------


@dataclasses.dataclass
class Fragments:
    """The fragment table of a run (or of a kept state): one entry per fragment."""

    mass: np.ndarray  #: [rho*l0^2] (the cells' areas times the density)
    n_cells: np.ndarray  #: cells of each fragment [1]
    type: np.ndarray  #: codes, 0 spanning, 1 inner surface, 2 outer surface, 3 bulk
    type_name: np.ndarray  #: the same as names (FRAGMENT_TYPES)
    powder: np.ndarray  #: bool: a single cell
    center_of_mass: np.ndarray  #: (n, 2) [l0]
    velocity: np.ndarray  #: (n, 2) [l0/t]

    @classmethod
    def from_columns(cls, mass, n_cells, type, powder, center_of_mass, velocity):
        """The table from run.h5's /fragments columns (or the in-process run's): the type names
        derived from the codes, the points as (n, 2)."""
        codes = np.asarray(type).astype(int)
        return cls(
            mass=np.asarray(mass).astype(float),
            n_cells=np.asarray(n_cells).astype(int),
            type=codes,
            type_name=_type_names(codes),
            powder=np.asarray(powder).astype(bool),
            center_of_mass=np.asarray(center_of_mass).reshape(-1, 2),
            velocity=np.asarray(velocity).reshape(-1, 2),
        )

    def __len__(self):
        return len(self.mass)

    def frame(self):
        """The table as a pandas DataFrame: mass, n_cells, type, type_name, powder, x, y, vx, vy."""
        return _frame(
            {
                "mass": self.mass,
                "n_cells": self.n_cells,
                "type": self.type,
                "type_name": self.type_name,
                "powder": self.powder,
                "x": self.center_of_mass[:, 0],
                "y": self.center_of_mass[:, 1],
                "vx": self.velocity[:, 0],
                "vy": self.velocity[:, 1],
            }
        )

    def __repr__(self):
        counts = ", ".join(
            f"{int((self.type_name == t).sum())} {t}" for t in FRAGMENT_TYPES if (self.type_name == t).any()
        )
        return f"<Fragments: {len(self)} ({counts}; {int(self.powder.sum())} powder)>"


@dataclasses.dataclass
class Run:
    """What ``read_run`` gives: the files of one run directory.

    Units are those of run.h5 (docs/output.md): lengths in l0, times in t (``summary`` has the
    time unit R/v_e as ``t_end / t_end_normalized``), masses in rho*l0^2. ``units`` maps each
    dataset of run.h5 that states one to its unit, e.g. ``units["final/velocity"] == "l0/t"``.
    """

    dir: str
    summary: dict  #: summary.json
    method: str  #: "dem" or "fem"
    fragments: Fragments
    cell_fragment: np.ndarray  #: fragment id of every cell [1]
    cell_vertices: np.ndarray  #: (n_vertices, 2) original cell polygons, concatenated [l0]
    cell_vertex_offset: np.ndarray  #: (n_cells + 1): cell c is rows offset[c]..offset[c+1]-1
    cell_area: np.ndarray  #: [l0^2]
    mesh_attributes: dict  #: the attributes of /mesh (radii [l0], thickness, seed, ...), text as str
    time_series: dict  #: {name: array} of /time_series (time [t], kinetic, ..., broken_links)
    final: dict  #: {name: array} of /final (position [l0], velocity [l0/t], ...)
    units: dict = dataclasses.field(default_factory=dict)  #: {dataset path in run.h5: unit}
    config_toml: str = None  #: the configuration as run (TOML; read_run: config.toml if present)

    @property
    def n_cells(self):
        return len(self.cell_fragment)

    def frame(self, name):
        """A pandas DataFrame of the run: "fragments" (one row per fragment), "time_series"
        (one row per sample: time [t], the energies [E*l0^2], broken_links) or "cells" (one row
        per cell: fragment, area [l0^2], final position x, y [l0] and velocity vx, vy [l0/t])."""
        if name == "fragments":
            return self.fragments.frame()
        if name == "time_series":
            return _frame(self.time_series)
        if name == "cells":
            columns = {"fragment": self.cell_fragment, "area": self.cell_area}
            if "position" in self.final:
                position = np.asarray(self.final["position"]).reshape(-1, 2)
                velocity = np.asarray(self.final["velocity"]).reshape(-1, 2)
                columns.update(x=position[:, 0], y=position[:, 1], vx=velocity[:, 0], vy=velocity[:, 1])
            return _frame(columns)
        raise ValueError(f"frame {name!r}: one of 'fragments', 'time_series', 'cells'")

    def __repr__(self):
        s = self.summary
        end = ""
        if "t_end_normalized" in s:
            end = f", ended by {s.get('end_reason', '?')} at t = {s['t_end_normalized']:.2f} R/v_e"
        return (
            f"<Run {self.dir!r}: {self.method}, {self.n_cells} cells, {len(self.fragments)} fragments"
            f"{end}; fields: dir, summary, method, fragments, cell_*, mesh_attributes, time_series"
            f"{{{len(self.time_series)}}}, final{{{len(self.final)}}}, units>"
        )

    def cell_polygons(self):
        """The original polygon of every cell, a list of (k, 2) arrays."""
        return _polygons(self.cell_vertices, self.cell_vertex_offset)


def read_run(path):
    """Reads the run in directory ``path`` (summary.json and run.h5) into a :class:`Run`.

    The cells' polygons come from run.h5's /mesh group, or from a mesh.h5 beside it when run.h5
    holds none. Raises FileNotFoundError when the directory or its run.h5 is missing and
    ValueError when the directory holds another kind of output (its .ringfrag marker says so).
    """
    _require_dir(path)
    kind = _marker(path)
    if kind is not None and kind != "run":
        raise ValueError(f"{path}: holds a {kind} (.ringfrag), not a run")
    h5_path = os.path.join(path, "run.h5")
    if not os.path.isfile(h5_path):
        raise FileNotFoundError(f"{h5_path}: no such file (is {path} a run directory?)")
    h5py = _h5py()
    with h5py.File(h5_path, "r") as f:
        if "fragments" not in f:
            raise ValueError(f"{h5_path}: no /fragments group: not a ringfrag run file")
        summary_path = os.path.join(path, "summary.json")
        if os.path.isfile(summary_path):
            summary = _read_json(summary_path)
        else:
            summary = json.loads(f.attrs["summary"])
        method = f.attrs.get("method", summary.get("method", ""))
        if isinstance(method, bytes):
            method = method.decode()
        g = f["fragments"]
        fragments = Fragments.from_columns(
            *(g[name][()] for name in ("mass", "n_cells", "type", "powder", "center_of_mass", "velocity"))
        )
        cell_fragment = g["cell_fragment"][()].astype(int)
        mesh_file = f if "mesh/cells/vertices" in f else None
        if mesh_file is not None:
            mesh = mesh_file["mesh"]
            vertices = mesh["cells/vertices"][()]
            offsets = mesh["cells/vertex_offset"][()].astype(int)
            area = mesh["cells/area"][()]
            mesh_attributes = _attributes(mesh)
        time_series = _group_arrays(f["time_series"]) if "time_series" in f else {}
        units = _units(f)
        final = _group_arrays(f["final"]) if "final" in f else {}
    if mesh_file is None:
        mesh_path = os.path.join(path, "mesh.h5")
        if not os.path.isfile(mesh_path):
            raise FileNotFoundError(f"{h5_path}: no /mesh group, and no {mesh_path}")
        with h5py.File(mesh_path, "r") as m:
            vertices = m["mesh/cells/vertices"][()]
            offsets = m["mesh/cells/vertex_offset"][()].astype(int)
            area = m["mesh/cells/area"][()]
            mesh_attributes = _attributes(m["mesh"])
    return Run(
        dir=path,
        summary=summary,
        method=str(method),
        fragments=fragments,
        cell_fragment=cell_fragment,
        cell_vertices=vertices,
        cell_vertex_offset=offsets,
        cell_area=area,
        mesh_attributes=mesh_attributes,
        time_series=time_series,
        final=final,
        units=units,
        config_toml=_read_text(os.path.join(path, "config.toml")),
    )


def _read_text(path):
    if not os.path.isfile(path):
        return None
    with open(path, encoding="utf-8") as f:
        return f.read()


# --- a kept final state of a campaign run -------------------------------------------------------


@dataclasses.dataclass
class KeptState:
    """A final state a sweep kept (``sweep.keep_states``): DIR/states/t<ti>_r<ri>.h5."""

    path: str
    thickness_index: int
    rate_index: int
    thickness: float  #: ΔR/R
    strain_rate: float  #: ε̇R/v_e
    seed: int
    realization: int
    cell_vertices: np.ndarray  #: (n_vertices, 2), original positions [l0]
    cell_offsets: np.ndarray  #: (n_cells + 1)
    cell_fragment: np.ndarray  #: (n_cells)
    fragment_type: np.ndarray  #: per fragment, codes as FRAGMENT_TYPES
    fragment_powder: np.ndarray  #: per fragment, bool

    def cell_polygons(self):
        return _polygons(self.cell_vertices, self.cell_offsets)

    def __repr__(self):
        return (
            f"<KeptState {self.path!r}: dR/R = {self.thickness:g}, rate {self.strain_rate:g}, "
            f"realisation {self.realization}, {len(self.cell_fragment)} cells, "
            f"{len(self.fragment_type)} fragments>"
        )

    def cell_category(self):
        """Per cell: the type name of its fragment, or 'powder' for a powder grain."""
        names = np.array(FRAGMENT_TYPES + ("powder",), dtype=str)
        codes = self.fragment_type[self.cell_fragment].copy()
        codes[self.fragment_powder[self.cell_fragment]] = len(FRAGMENT_TYPES)
        return names[codes]


_STATE_NAME = re.compile(r"t(\d+)_r(\d+)\.h5$")


def read_kept_state(path):
    """One kept final state (the layout of docs/campaigns.md, "Kept final states")."""
    match = _STATE_NAME.search(os.path.basename(path))
    if not match:
        raise ValueError(f"{path}: not a kept state's name (t<thickness index>_r<rate index>.h5)")
    h5py = _h5py()
    with h5py.File(path, "r") as f:
        try:
            a = f.attrs
            state = KeptState(
                path=path,
                thickness_index=int(match.group(1)),
                rate_index=int(match.group(2)),
                thickness=float(a["thickness"]),
                strain_rate=float(a["strain_rate"]),
                seed=int(a["seed"]),
                realization=int(a["realization"]),
                cell_vertices=f["cells/vertices"][()].reshape(-1, 2),
                cell_offsets=f["cells/offsets"][()].astype(int),
                cell_fragment=f["cells/fragment"][()].astype(int),
                fragment_type=f["fragments/type"][()].astype(int),
                fragment_powder=f["fragments/powder"][()].astype(bool),
            )
        except KeyError as error:
            raise ValueError(f"{path}: not a kept state ({error})") from error
    if len(state.cell_offsets) != len(state.cell_fragment) + 1:
        raise ValueError(f"{path}: cells/offsets must have n_cells + 1 entries")
    return state


# --- a campaign ---------------------------------------------------------------------------------


@dataclasses.dataclass
class Plan:
    """The campaign grid: thicknesses × normalised rates × realisations.

    The rates that ``sweep.refine`` added after the grid are not here: they are per thickness,
    in summary.json (``per_thickness[i].added_rates``) and among the rows of points.csv
    (``refinement_round`` > 0).
    """

    thicknesses: np.ndarray  #: ΔR/R, ascending
    strain_rates: np.ndarray  #: ε̇R/v_e, ascending
    realizations: int
    method: str = ""

    def run_id(self, thickness_index, rate_index, realization):
        """run_id = (thickness_index · n_rates + rate_index) · n_realizations + realization.

        Of a run of the grid; the refinement's runs follow the grid's (docs/campaigns.md).
        """
        n_rates = len(self.strain_rates)
        return (thickness_index * n_rates + rate_index) * self.realizations + realization


@dataclasses.dataclass
class Campaign:
    """What ``read_campaign`` gives: the files of one campaign directory.

    ``runs`` is the store's per-run table as a numpy structured array (fields run_id,
    thickness, strain_rate_normalized, realization, seed, mean_cell_mass, n_fragments,
    n_links_broken, wall_time_s, time_step_factor — those the store has); ``fragments`` the
    store's fragment columns (mass, type, powder) of every run, split by ``run_fragments``. Both
    are None when the directory has no store.h5 (a campaign's tables without its runs).
    """

    dir: str
    plan: Plan
    summary: dict  #: summary.json (the analysis)
    points: dict  #: tables/points.csv, {column: array}
    characteristic_rates: dict  #: tables/characteristic_rates.csv, {column: array}
    histograms: dict = None  #: tables/histograms.csv when present
    runs: np.ndarray = None
    run_summaries: list = None  #: the per-run summaries (dicts), in the order of ``runs``
    fragments: dict = None  #: {mass, type, powder} of every fragment of every run
    fragment_offset: np.ndarray = None
    failed_runs: np.ndarray = None  #: structured array of the failed runs (store format 3)
    state_files: list = dataclasses.field(default_factory=list)  #: DIR/states/*.h5, sorted

    def run_fragments(self, k):
        """Fragments of the k-th run of ``runs``: {mass, type, type_name, powder} arrays."""
        if self.fragments is None:
            raise ValueError(f"{self.dir}: no store.h5, so no per-run fragments")
        lo, hi = int(self.fragment_offset[k]), int(self.fragment_offset[k + 1])
        codes = self.fragments["type"][lo:hi].astype(int)
        return {
            "mass": self.fragments["mass"][lo:hi].astype(float),
            "type": codes,
            "type_name": _type_names(codes),
            "powder": self.fragments["powder"][lo:hi].astype(bool),
        }

    def frame(self, name):
        """A pandas DataFrame of one table of the campaign.

        "points" (tables/points.csv: a row per thickness and rate), "characteristic_rates",
        "histograms" (tables/*.csv), "runs" (the store's runs, with the summaries' end reason),
        "fragments" (every fragment of every run: mass, type, type_name, powder and ``run``, the
        row of ``runs`` it belongs to), "failed_runs". The normalised rate ε̇R/v_e is the column
        strain_rate_normalized in every one (the CSV files call it strain_rate).
        """
        if name in ("points", "characteristic_rates", "histograms"):
            table = getattr(self, name)
            if table is None:
                raise ValueError(f"{self.dir}: no tables/{name}.csv")
            return _frame(table)
        if name in ("runs", "fragments", "failed_runs") and self.runs is None:
            raise ValueError(f"{self.dir}: no store.h5, so no {name}")
        if name == "runs":
            columns = {n: self.runs[n] for n in self.runs.dtype.names}
            if self.run_summaries and len(self.run_summaries) == len(self.runs):
                columns["end_reason"] = [s.get("end_reason", "") for s in self.run_summaries]
            return _frame(columns)
        if name == "fragments":
            codes = self.fragments["type"].astype(int)
            counts = np.diff(self.fragment_offset)
            return _frame(
                {
                    "run": np.repeat(np.arange(len(counts)), counts),
                    "mass": self.fragments["mass"].astype(float),
                    "type": codes,
                    "type_name": _type_names(codes),
                    "powder": self.fragments["powder"].astype(bool),
                }
            )
        if name == "failed_runs":
            if self.failed_runs is None:
                return _frame({})
            return _frame({n: self.failed_runs[n] for n in self.failed_runs.dtype.names})
        raise ValueError(
            f"frame {name!r}: one of 'points', 'characteristic_rates', 'histograms', 'runs', "
            "'fragments', 'failed_runs'"
        )

    def kept_states(self):
        """Every kept final state (DIR/states/*.h5) as a :class:`KeptState`."""
        return [read_kept_state(p) for p in self.state_files]

    def point_rows(self, thickness):
        """Boolean mask of the rows of ``points`` at that thickness."""
        return np.isclose(self.points["thickness"], thickness, rtol=1e-9, atol=0.0)

    def select(self, thickness=None, rate=None):
        """The runs and points at a thickness ΔR/R and/or a normalised rate ε̇R/v_e (None: any).

        Returns a :class:`Selection`: ``indices`` into ``runs`` (for ``run_fragments``), those
        ``runs`` rows, and the ``points`` rows ({column: array}). A value matches to a relative
        1e-9 (the tables print 17 digits); one that matches nothing gives empty arrays.
        """

        def matches(values, wanted):
            if wanted is None:
                return np.ones(len(values), dtype=bool)
            return np.isclose(np.asarray(values, dtype=float), wanted, rtol=1e-9, atol=0.0)

        point_mask = matches(self.points["thickness"], thickness) & matches(
            self.points["strain_rate"], rate
        )
        points = {name: column[point_mask] for name, column in self.points.items()}
        if self.runs is None:
            return Selection(np.array([], dtype=int), None, points)
        run_mask = matches(self.runs["thickness"], thickness) & matches(
            self.runs["strain_rate_normalized"], rate
        )
        indices = np.flatnonzero(run_mask)
        return Selection(indices, self.runs[indices], points)

    def __repr__(self):
        n_runs = "no store" if self.runs is None else f"{len(self.runs)} runs"
        return (
            f"<Campaign {self.dir!r}: {self.plan.method or '?'}, "
            f"{len(self.plan.thicknesses)} thicknesses x {len(self.plan.strain_rates)} rates x "
            f"{self.plan.realizations} realisations, {n_runs}, "
            f"{len(self.points.get('thickness', []))} points, {len(self.state_files)} kept states; "
            f"fields: {_sizes(self, ('points', 'characteristic_rates', 'runs', 'fragments'))}>"
        )


@dataclasses.dataclass
class Selection:
    """What ``Campaign.select`` gives."""

    indices: np.ndarray  #: into ``Campaign.runs`` (and so ``run_fragments(k)``)
    runs: np.ndarray  #: those rows of ``Campaign.runs`` (None without a store)
    points: dict  #: the rows of ``Campaign.points`` at the selection, {column: array}

    def __repr__(self):
        n_points = len(next(iter(self.points.values()), []))
        return f"<Selection: {len(self.indices)} runs, {n_points} points>"


def _is_campaign(path):
    kind = _marker(path)
    if kind is not None:
        return kind == "campaign", kind
    found = os.path.isfile(os.path.join(path, "sweep.toml")) or bool(
        glob.glob(os.path.join(path, "journal.*.jsonl"))
    )
    return found, None


def _structured(columns, names):
    present = [n for n in names if n in columns]
    if not present:
        return None
    return np.rec.fromarrays([columns[n] for n in present], names=present)


_RUN_COLUMNS = (
    "run_id",
    "thickness",
    "strain_rate_normalized",
    "realization",
    "seed",
    "mean_cell_mass",
    "n_fragments",
    "n_links_broken",
    "n_beams_broken",
    "wall_time_s",
    "time_step_factor",
)


def _read_store(path, campaign):
    h5py = _h5py()
    with h5py.File(path, "r") as f:
        if "runs" not in f or "grid" not in f:
            raise ValueError(f"{path}: no /runs or /grid group: not a campaign store")
        runs = _group_arrays(f["runs"])
        campaign.runs = _structured(runs, _RUN_COLUMNS)
        campaign.fragment_offset = runs["fragment_offset"].astype(int)
        text = runs.get("summaries")
        campaign.run_summaries = json.loads(bytes(text).decode()) if text is not None else []
        campaign.fragments = _group_arrays(f["fragments"])
        if "failed_runs" in f:
            campaign.failed_runs = _structured(_group_arrays(f["failed_runs"]), _RUN_COLUMNS)
        grid = f["grid"]
        method = f.attrs.get("method", "")
        plan = Plan(
            thicknesses=grid["thicknesses"][()].astype(float),
            strain_rates=grid["strain_rates"][()].astype(float),
            realizations=int(grid.attrs["realizations"]),
            method=method.decode() if isinstance(method, bytes) else str(method),
        )
    return plan


def read_campaign(path):
    """Reads the campaign in directory ``path`` into a :class:`Campaign`.

    Reads summary.json and tables/points.csv, tables/characteristic_rates.csv (written by
    ``ringfrag sweep`` / ``analyze``), store.h5 when present (the runs and their fragments),
    tables/histograms.csv when present, and lists DIR/states/*.h5. The plan comes from store.h5,
    else from summary.json. Raises FileNotFoundError when the directory or its summary.json is
    missing (run ``ringfrag analyze DIR`` first) and ValueError when it holds another kind of
    output.
    """
    _require_dir(path)
    is_campaign, kind = _is_campaign(path)
    if not is_campaign:
        what = f"a {kind} (.ringfrag)" if kind else "no campaign (no .ringfrag, sweep.toml or journal)"
        raise ValueError(f"{path}: holds {what}, not a campaign")
    summary_path = os.path.join(path, "summary.json")
    if not os.path.isfile(summary_path):
        raise FileNotFoundError(f"{summary_path}: no such file (run `ringfrag analyze {path}`)")
    summary = _read_json(summary_path)
    tables = os.path.join(path, "tables")
    campaign = Campaign(
        dir=path,
        plan=None,
        summary=summary,
        points=read_csv_columns(os.path.join(tables, "points.csv")),
        characteristic_rates=read_csv_columns(os.path.join(tables, "characteristic_rates.csv")),
    )
    histograms = os.path.join(tables, "histograms.csv")
    if os.path.isfile(histograms):
        campaign.histograms = read_csv_columns(histograms)
    store = os.path.join(path, "store.h5")
    if os.path.isfile(store):
        campaign.plan = _read_store(store, campaign)
    else:
        campaign.plan = Plan(
            thicknesses=np.asarray(summary["thicknesses"], dtype=float),
            strain_rates=np.asarray(summary["strain_rates"], dtype=float),
            realizations=int(summary["realizations"]),
            method=str(summary.get("method", "")),
        )
    campaign.state_files = sorted(glob.glob(os.path.join(path, "states", "t*_r*.h5")))
    return campaign
