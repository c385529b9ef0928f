"""thermofrac: thermally activated fracture of porous spring networks, from Python.

The engine is the same as the ``thermofrac`` command line's (Rust, through a native
module): the same parameters, checked by the same rules, the same seeds and the same
numbers, bit for bit.

- :func:`modulus`, :func:`strength`, :func:`lifetime` run a batch of samples, as the
  commands of the same names do, and return a :class:`Result` (NumPy arrays per
  quantity, ``to_pandas()``, the summary).
- :class:`Network` is one sample's network: its displacement field and spring forces
  as arrays, broken by hand, one quasi-static step at a time, or by a thermal run.
- :class:`Plan`, :func:`run` and :func:`load` run sweeps into an SQLite store and read
  them back as pandas tables.

A bad value raises ``ValueError`` with the command line's message; a failed
computation raises :class:`SolverError`. Long runs release the GIL, use every core
unless ``threads=`` says otherwise, and stop at Ctrl-C (the samples in flight finish
first; a sweep keeps what it stored).
"""

from __future__ import annotations

import functools
import inspect
import json
import math
import os
import sys
import tempfile
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import pandas as pd

from . import _native
from ._native import SolverError

__version__: str = _native.__version__

__all__ = [
    "Network",
    "Plan",
    "Result",
    "SolverError",
    "backends",
    "lifetime",
    "load",
    "modulus",
    "run",
    "strength",
]

PathLike = Union[str, "os.PathLike[str]"]
Progress = Union[bool, Callable[[str, int, int], None], None]

_DEFAULTS: Dict[str, Any] = json.loads(_native.defaults())
_SCENARIO_DEFAULTS: Dict[str, Any] = _DEFAULTS["scenario"]
_REQUIRED = inspect.Parameter.empty


def _keywords(*entries: Tuple[str, Any, Any]) -> List[inspect.Parameter]:
    return [
        inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=default, annotation=annotation)
        for name, default, annotation in entries
    ]


#: The scenario's keywords (the command line's flags), with the engine's defaults.
_SCENARIO = _keywords(
    ("size", _SCENARIO_DEFAULTS["width"], int),
    ("width", None, Optional[int]),
    ("height", None, Optional[int]),
    ("depth", None, Optional[int]),
    *((name, _SCENARIO_DEFAULTS[name], float if name == "porosity" else str)
      for name in ("geometry", "porosity", "lateral", "ensemble", "pore_sites", "thresholds", "stiffness")),
)
#: Which samples of the scenario, and the backend that solves them.
_SAMPLES = _keywords(
    ("samples", 1, int),
    ("seed", 0, int),
    ("sample_seed", None, Optional[int]),
    ("backend", _DEFAULTS["backend"], str),
)
#: The thermal run's keywords.
_THERMAL = _keywords(
    ("force", _REQUIRED, float),
    ("kt", _REQUIRED, float),
    ("dynamics", _DEFAULTS["dynamics"], str),
    ("criterion", _DEFAULTS["criterion"], str),
    ("noise_variance", _DEFAULTS["noise_variance"], str),
    ("max_steps", None, Optional[int]),
)
_THREADS = _keywords(("threads", None, Optional[int]))
_PROGRESS = _keywords(("progress", False, Progress))


def _accepts(*groups: List[inspect.Parameter]) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Gives a function declared ``f(**options)`` (or ``f(self, **options)``) the keyword
    groups' signature, as ``help()`` and ``inspect`` show it: a call is checked against
    it (an unknown or missing keyword is a ``TypeError``) and passes every keyword, its
    default applied, in ``options``."""

    def decorate(function: Callable[..., Any]) -> Callable[..., Any]:
        own = [
            p for p in inspect.signature(function).parameters.values() if p.kind != inspect.Parameter.VAR_KEYWORD
        ]
        signature = inspect.Signature(own + [p for group in groups for p in group])

        @functools.wraps(function)
        def call(*args: Any, **kwargs: Any) -> Any:
            bound = signature.bind(*args, **kwargs)
            bound.apply_defaults()
            positional = [bound.arguments.pop(p.name) for p in own]
            return function(*positional, **bound.arguments)

        call.__signature__ = signature  # type: ignore[attr-defined]
        return call

    return decorate


def backends() -> Dict[str, str]:
    """The linear-solver backends, ``{name: description}``, ``auto`` first."""
    return dict(_native.backends())


class _Bar:
    """A progress bar: tqdm when it is installed, else one line on stderr."""

    def __init__(self) -> None:
        self._label: Optional[str] = None
        self._bar: Any = None
        self._done = 0
        self._shown: Optional[int] = None
        try:
            from tqdm.auto import tqdm
        except ImportError:
            tqdm = None
        self._tqdm = tqdm

    def __call__(self, label: str, done: int, total: int) -> None:
        if label != self._label:
            self.close()
            self._label, self._done, self._shown = label, 0, None
            if self._tqdm is not None:
                self._bar = self._tqdm(total=total, desc=label, unit="sample")
        if self._bar is not None:
            self._bar.update(done - self._done)
        elif total and done != self._shown:
            # Each count once: a repeated final report would print the last line again.
            sys.stderr.write(f"\r{label}: {done}/{total}")
            if done >= total:
                sys.stderr.write("\n")
            self._shown = done
        self._done = done

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def _progress(progress: Progress) -> Tuple[Optional[Callable[[str, int, int], None]], Optional[_Bar]]:
    """The native callback for ``progress=``: ``True`` a bar, a callable itself."""
    if progress is True:
        bar = _Bar()
        return bar, bar
    if callable(progress):
        return progress, None
    return None, None


def _column(name: str, values: Sequence[Any]) -> np.ndarray:
    """One quantity of every sample as a NumPy array (``None`` is NaN)."""
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, bool) for v in present) and len(present) == len(values):
        return np.array(values, dtype=bool)
    if present and all(isinstance(v, str) for v in present):
        return np.array(values, dtype=object)
    if name == "seed":
        return np.array(values, dtype=np.uint64)
    if all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        return np.array(values, dtype=np.int64)
    return np.array([math.nan if v is None else v for v in values], dtype=np.float64)


class Result:
    """A batch's results: the command line's JSON document, as arrays.

    Every per-sample quantity is an attribute holding a NumPy array, one entry per
    sample in sample order (``result.lifetime``, ``result.critical_force``, …; NaN
    where a sample has no value, e.g. the lifetime of a censored sample).
    ``to_pandas()`` is one row per sample with the CSV's columns; ``summary`` and
    ``parameters`` are the document's.
    """

    def __init__(self, document: Dict[str, Any]) -> None:
        self.command: str = document["command"]
        self.parameters: Dict[str, Any] = document["parameters"]
        self.summary: Dict[str, Any] = document["summary"]
        self.samples: List[Dict[str, Any]] = document["samples"]
        self.columns: List[str] = list(self.samples[0].keys()) if self.samples else []
        #: Every sample's trace (:func:`lifetime` with ``trace=True``), else ``None``.
        self.trace: Optional[pd.DataFrame] = None

    def __getattr__(self, name: str) -> np.ndarray:
        columns = self.__dict__.get("columns", [])
        if name in columns:
            return _column(name, [s.get(name) for s in self.samples])
        raise AttributeError(f"{type(self).__name__} has no quantity {name!r}; it has {columns}")

    def __dir__(self) -> List[str]:
        return sorted(set(super().__dir__()) | set(self.columns))

    def __len__(self) -> int:
        return len(self.samples)

    def to_pandas(self) -> pd.DataFrame:
        """One row per sample, the CSV's columns in the CSV's order."""
        return pd.DataFrame({c: _column(c, [s.get(c) for s in self.samples]) for c in self.columns})

    def __repr__(self) -> str:
        p = self.parameters
        parts = [f"{len(self)} samples of {p.get('lattice')}, porosity {p.get('porosity')}"]
        for q, s in self.summary.items():
            if isinstance(s, dict) and s.get("mean") is not None:
                parts.append(f"{q} = {s['mean']:.6g} ± {(s.get('stderr') or 0.0):.2g}")
        return f"<thermofrac.Result {self.command}: " + "; ".join(parts) + ">"


def _simulate(command: str, options: Dict[str, Any], progress: Progress, trace: Optional[str] = None) -> Result:
    callback, bar = _progress(progress)
    try:
        text = _native.simulate(command, options, callback, trace)
    finally:
        if bar is not None:
            bar.close()
    return Result(json.loads(text))


#: A trace's columns after ``sample`` and ``seed`` (``lifetime --trace``'s).
_TRACE_COLUMNS = ("time", "thermal", "overload", "energy", "largest_energy", "strain", "modulus", "largest_ratio")


def _read_trace(path: str) -> pd.DataFrame:
    """A trace file as ``lifetime --trace`` writes it, every number exactly."""
    types = {"sample": np.int64, "seed": np.uint64, "thermal": np.int64, "overload": np.int64}
    # pandas 3 parses floats exactly by default (and deprecates the option); before it,
    # only the round-trip parser does.
    exact = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
    return pd.read_csv(path, dtype=types, **exact)


def _flag(name: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise ValueError(f"{name} is True or False, not {value!r}")
    return value


@_accepts(_SCENARIO, _SAMPLES, _THREADS, _PROGRESS)
def modulus(**options: Any) -> Result:
    """Young modulus ``E`` of each sample (``E0 = 1`` for the intact network).

    The keywords are the command line's flags (``thermofrac modulus --help``):
    ``geometry`` ``square``, ``bundle`` or ``cubic``; ``size`` the side ``L`` (or
    ``width``/``height``, and ``depth`` for a cubic box); ``porosity`` Φ in [0, 1);
    ``lateral`` ``periodic`` or ``free``; ``samples`` from master ``seed`` (or the one
    ``sample_seed`` a run reported); ``backend`` one of :func:`backends`; ``threads``
    (default: every core); ``ensemble`` ``redrawn`` or ``fixed``; ``pore_sites``
    ``all`` or ``interior``; ``thresholds`` and ``stiffness`` laws as on the command
    line (``uniform:0.2``, ``log-uniform:1``, …); ``progress`` ``True`` for a bar, or a
    callable ``(label, done, total)``.
    """
    progress = options.pop("progress")
    return _simulate("modulus", options, progress)


@_accepts(_SCENARIO, _SAMPLES, _THREADS, _keywords(("plastic_bound", False, bool)), _PROGRESS)
def strength(**options: Any) -> Result:
    """Critical force ``F_c`` of each sample (quasi-static breaking at ``k_BT = 0``),
    with ``E`` and the run's bursts; ``plastic_bound`` adds the plastic-limit bound
    ``F_plastic ≥ F_c``. The other keywords are :func:`modulus`'s."""
    progress = options.pop("progress")
    return _simulate("strength", options, progress)


@_accepts(
    _THERMAL,
    _SCENARIO,
    _SAMPLES,
    _THREADS,
    _keywords(("with_strength", False, bool), ("trace", False, bool)),
    _PROGRESS,
)
def lifetime(**options: Any) -> Result:
    """Thermal lifetime of each sample at per-column force ``force`` (F0 > 0) and
    temperature ``kt`` (k_BT ≥ 0). ``dynamics`` ``event`` (exact) or ``stepped``;
    ``criterion`` ``two-sided`` or ``one-sided``; ``max_steps`` censors samples still
    intact after that many steps; ``with_strength`` also measures each sample's own
    ``F_c`` and ``E``; ``trace`` also gives ``result.trace``, every sample's trace as
    ``lifetime --trace`` writes it (a DataFrame: ``sample``, ``seed``, ``time``,
    ``thermal``, ``overload``, ``energy``, ``largest_energy``, ``strain``, ``modulus``,
    ``largest_ratio``; a row for the state at load and one per step with breaks). The
    other keywords are :func:`modulus`'s."""
    progress = options.pop("progress")
    if not _flag("trace", options.pop("trace")):
        return _simulate("lifetime", options, progress)
    with tempfile.TemporaryDirectory(prefix="thermofrac-trace-") as directory:
        path = os.path.join(directory, "trace.csv")
        result = _simulate("lifetime", options, progress, trace=path)
        result.trace = _read_trace(path)
    return result


def _array(data: bytes, dtype: Any, width: int = 1) -> np.ndarray:
    values = np.frombuffer(data, dtype=dtype).copy()
    return values.reshape(-1, width) if width > 1 else values


def _read_rows(rows: bytes) -> pd.DataFrame:
    """A run's trace events (rows of ``_TRACE_COLUMNS`` as float64) as a DataFrame."""
    table = pd.DataFrame(_array(rows, np.float64, len(_TRACE_COLUMNS)), columns=list(_TRACE_COLUMNS))
    return table.astype({"thermal": np.int64, "overload": np.int64})


class Network:
    """One sample's network, kept in equilibrium by a backend.

    ``Network(size=32, porosity=0.1, seed=1)`` is sample ``sample`` (default 0) of the
    run ``thermofrac strength --size 32 --porosity 0.1 --seed 1`` would make (or the
    sample with ``sample_seed``); the keywords are :func:`modulus`'s. Fields are at a
    per-column force of 1 — they are linear in the load, so ``F0 * net.forces`` is the
    field at ``F0``.
    """

    @_accepts(
        _SCENARIO,
        _keywords(("seed", 0, int), ("sample", 0, int), ("sample_seed", None, Optional[int])),
        _keywords(("backend", _DEFAULTS["backend"], str)),
    )
    def __init__(self, **options: Any) -> None:
        self._net = _native.Network(options)
        ends, vertical = self._net.springs()
        #: Per spring, its two ends: node ids, ``-1`` the bottom bar, ``-2`` the top bar.
        self.springs: np.ndarray = _array(ends, np.int64, 2)
        #: Per spring, whether it is along the load.
        self.vertical: np.ndarray = _array(vertical, np.uint8).astype(bool)
        #: Node coordinates ``(x, y, z)``: 2D ``(column, row, 0)``; cubic ``(i, j, k)``,
        #: ``k`` along the load.
        self.positions: np.ndarray = _array(self._net.positions(), np.float64, 3)
        #: Per spring: present when the network was built (porosity took the others).
        self.present: np.ndarray = self.intact

    @property
    def seed(self) -> int:
        """The sample seed (``sample_seed=`` rebuilds this network)."""
        return self._net.seed

    @property
    def shape(self) -> Tuple[int, int, int]:
        """``(width, height, depth)`` of the lattice (depth 1 in 2D)."""
        return self._net.shape

    @property
    def node_count(self) -> int:
        """Free nodes."""
        return self._net.node_count

    @property
    def spring_count(self) -> int:
        """Springs of the lattice, intact or not."""
        return self._net.spring_count

    @property
    def spanning(self) -> bool:
        """Whether an intact path still joins the bars."""
        return self._net.spanning

    @property
    def intact(self) -> np.ndarray:
        """Per spring: intact (porosity and breaks remove springs)."""
        return _array(self._net.intact(), np.uint8).astype(bool)

    @property
    def thresholds(self) -> np.ndarray:
        """Per spring: its breaking threshold ``f_c``."""
        return _array(self._net.thresholds(), np.float64)

    @property
    def stiffnesses(self) -> np.ndarray:
        """Per spring: its stiffness ``k``."""
        return _array(self._net.stiffnesses(), np.float64)

    @property
    def displacement(self) -> np.ndarray:
        """Displacement of each free node at unit per-column force (the top bar's is
        :attr:`top_displacement`)."""
        return _array(self._net.displacement(), np.float64)[:-1]

    @property
    def top_displacement(self) -> float:
        """The top bar's displacement at unit per-column force."""
        return float(_array(self._net.displacement(), np.float64)[-1])

    @property
    def forces(self) -> np.ndarray:
        """Spring forces at unit per-column force (0 where a spring carries nothing)."""
        return _array(self._net.forces(), np.float64)

    def modulus(self) -> float:
        """Young modulus ``E`` of the network as it is now."""
        return self._net.modulus()

    def break_springs(self, springs: Sequence[int]) -> None:
        """Breaks these springs (each intact, none twice) and re-solves."""
        self._net.break_springs(springs)

    def next_break(self) -> Optional[Tuple[int, float]]:
        """``(spring, load)``: the spring that breaks first as the per-column force
        rises, and that force; ``None`` once nothing carries force."""
        return self._net.next_break()

    def step(self) -> Optional[Tuple[int, float]]:
        """One quasi-static step: breaks :meth:`next_break`'s spring and returns it."""
        return self._net.step()

    def critical_force(self) -> Dict[str, Any]:
        """The quasi-static run to rupture (``strength``'s; the network is left
        broken): ``critical_force``, ``modulus``, ``breaks_to_rupture``, ``bursts``, …"""
        return json.loads(self._net.critical_force())

    @_accepts(_THERMAL, _keywords(("trace", False, bool), ("frames", 0, int)))
    def lifetime(self, **options: Any) -> Dict[str, Any]:
        """A thermal run from the network as it is now, with the sample's own noise
        (the network is left broken): ``lifetime`` (NaN when censored),
        ``log_lifetime``, ``thermal_breaks``, ``overload_breaks`` and ``cascades``, an
        array of ``(time, size)`` rows. ``trace=True`` adds ``trace``, the run's trace
        as a DataFrame (the columns of ``lifetime --trace`` after ``sample`` and
        ``seed``, the same rows); ``frames=n`` (2D) adds ``frames``, ``n`` frames of the
        run's film (``lifetime --film``'s pictures) as an ``(n, height, width, 3)``
        array of RGB bytes, for ``imshow`` or an animation."""
        trace = _flag("trace", options.pop("trace"))
        frames = options.pop("frames")
        if isinstance(frames, bool) or not isinstance(frames, int) or frames < 0:
            raise ValueError(f"frames is a whole number ≥ 0, not {frames!r}")
        text, rows, film = self._net.run_lifetime(options, trace, frames)
        out = json.loads(text)
        if rows is not None:
            out["trace"] = _read_rows(rows)
        if film is not None:
            width, height, pixels = film
            out["frames"] = np.frombuffer(pixels, dtype=np.uint8).reshape(-1, height, width, 3).copy()
        out["cascades"] = np.array(out["cascades"], dtype=np.float64).reshape(-1, 2)
        for key in ("lifetime", "log_lifetime", "censored_after"):
            out[key] = math.nan if out[key] is None else out[key]
        return out

    def segments(self, which: str = "intact") -> np.ndarray:
        """Line segments ``(n, 2, 2)`` of a 2D network's springs for matplotlib's
        ``LineCollection``: ``which`` ``intact``, ``broken`` (broken since the network
        was built), ``absent`` (the pores) or ``all``; bars drawn at rows ``-1`` and
        ``height``, wrap springs as stubs."""
        if self.shape[2] != 1 or self.node_count == 0:
            raise ValueError("segments draws 2D square networks")
        height = self.shape[1]
        intact = self.intact
        masks = {
            "intact": intact,
            "broken": self.present & ~intact,
            "absent": ~self.present,
            "all": np.ones(self.spring_count, bool),
        }
        if not isinstance(which, str) or which not in masks:
            raise ValueError(f"which is one of {list(masks)}, not {which!r}")
        keep = masks[which]
        out = []
        for s in np.flatnonzero(keep):
            a, b = self.springs[s]
            node = a if a >= 0 else b
            x = self.positions[node, 0]
            ends = []
            for t in (a, b):
                if t >= 0:
                    ends.append(self.positions[t, :2])
                else:
                    ends.append(np.array([x, -1.0 if t == -1 else float(height)]))
            if abs(ends[1][0] - ends[0][0]) > 1:
                ends[1] = np.array([max(ends[0][0], ends[1][0]) + 1.0, ends[0][1]])
            out.append(ends)
        return np.array(out, dtype=np.float64).reshape(-1, 2, 2)

    def __repr__(self) -> str:
        return f"<thermofrac.Network {self._net.description}, seed {self.seed}, {int(self.intact.sum())} intact springs>"


def _toml_key(key: Any, where: str) -> str:
    if not isinstance(key, str):
        raise TypeError(f"invalid key in {where}: {key!r} is not a string (a plan's keys are strings)")
    bare = key and all(c.isalnum() or c in "_-" for c in key)
    return key if bare else json.dumps(key)


def _toml_value(value: Any, where: str) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v, f"{where}[{i}]") for i, v in enumerate(value)) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(_toml_entry(k, v, where) for k, v in value.items()) + "}"
    raise TypeError(f"invalid value for {where}: a plan holds numbers, strings, booleans, lists and tables, not {value!r}")


def _toml_entry(key: Any, value: Any, where: str) -> str:
    """``key = value`` of the table at ``where`` (``spec``, ``spec['grid']``)."""
    return f"{_toml_key(key, where)} = {_toml_value(value, f'{where}[{key!r}]')}"


def _toml(spec: Dict[str, Any]) -> str:
    """A plan's dict as TOML: scalars first, then one ``[table]`` per dict value."""
    if not isinstance(spec, dict):
        raise TypeError(f"invalid value for spec: {spec!r} is not a dict (the plan's TOML as a dict)")
    lines = [_toml_entry(k, v, "spec") for k, v in spec.items() if not isinstance(v, dict)]
    for k, v in spec.items():
        if isinstance(v, dict):
            lines.append(f"\n[{_toml_key(k, 'spec')}]")
            lines.extend(_toml_entry(kk, vv, f"spec[{k!r}]") for kk, vv in v.items())
    return "\n".join(lines) + "\n"


def _path(name: str, value: Any) -> str:
    """A path argument as text, or ``TypeError`` naming the argument."""
    try:
        path = os.fspath(value)
    except TypeError:
        raise TypeError(f"invalid value for {name}: {value!r} is not a path") from None
    return os.fsdecode(path)


class Plan:
    """A sweep plan, checked by the command line's rules (``docs`` of ``thermofrac
    sweep``), from a dict or with :meth:`from_toml`. ``spec`` is the plan with its
    defaults filled in.

    >>> plan = Plan({"observable": "strength", "samples": 8, "seed": 1,
    ...              "grid": {"size": [16], "porosity": [0.0, 0.1]}})
    >>> plan.spec["observable"], plan.spec["samples"]
    ('strength', 8)
    """

    def __init__(self, spec: Dict[str, Any], *, name: str = "plan") -> None:
        if not isinstance(name, str):
            raise TypeError(f"invalid value for name: {name!r} is not a string")
        self.file: str = f"{name}.toml"
        self.text: str = _toml(spec)
        self.spec: Dict[str, Any] = json.loads(_native.check_plan(self.file, self.text))

    @classmethod
    def from_toml(cls, path: PathLike) -> "Plan":
        """Reads and checks a plan file."""
        plan = cls.__new__(cls)
        plan.file = _path("path", path)
        with open(plan.file, encoding="utf-8") as f:
            plan.text = f.read()
        plan.spec = json.loads(_native.check_plan(plan.file, plan.text))
        return plan

    def __repr__(self) -> str:
        return f"<thermofrac.Plan {self.spec.get('name')!r}: {self.spec.get('observable')}>"


def run(
    plan: Plan,
    db: PathLike,
    *,
    threads: Optional[int] = None,
    shard: Optional[str] = None,
    replan: bool = False,
    progress: Progress = True,
) -> Dict[str, int]:
    """Runs what of ``plan`` the store ``db`` does not hold yet (``thermofrac sweep
    run``): resumable, identical whatever the threads or shards (``shard="2/4"``).
    Returns ``{planned, already, written, stored}``. Ctrl-C stops it; what it stored is
    kept and a rerun resumes."""
    if not isinstance(plan, Plan):
        raise TypeError(f"invalid value for plan: {plan!r} is not a Plan (make one with Plan(...) or Plan.from_toml)")
    db = _path("db", db)
    callback, bar = _progress(progress)
    try:
        text = _native.run_plan(plan.file, plan.text, db, threads, shard, replan, callback)
    finally:
        if bar is not None:
            bar.close()
    return json.loads(text)


def load(db: PathLike, *, points: bool = False) -> pd.DataFrame:
    """A sweep store as a pandas table: one row per sample (the export's columns), or
    with ``points=True`` one row per point (mean, std, stderr, n per quantity)."""
    document = json.loads(_native.load_store(_path("db", db)))
    rows = document["points" if points else "samples"]
    columns = list(rows[0].keys()) if rows else []
    return pd.DataFrame({c: _column(c, [r.get(c) for r in rows]) for c in columns})
