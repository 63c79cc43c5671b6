"""Monte Carlo and parameter studies: one scenario run on many variants of a bench, every run's
metrics in one pandas DataFrame.

``study(bench, scenario, vary={...}, n=..., seed=...)`` draws the varied parameters in this
process from one seeded generator (numpy's PCG64), so the samples depend on ``seed`` alone. The
runs are cut into chunks and sent to an executor: local processes by default, threads, this
process (``"serial"``), any ``concurrent.futures.Executor``, or a ``dask.distributed.Client``.
A run is deterministic (the bench's sensor noise has its own seed), so every executor gives the
same table, bit for bit, in sample order. A run that fails (a diverging plant, a variant the
bench refuses) keeps its row, with the reason in ``error`` and its metrics NaN.

Varied keys name a field of the bench or of the scenario by its path in the document
(``bench.cylinder.moving_mass_kg``, ``bench.sensors.pressure_offset_pa.0``,
``scenario.duration_s``), or the constant tuning that replaces the scenario's schedule
(``kcl_n_per_m``, ``bcl_n_s_per_m``). Values are SI, pressures absolute Pa, as in the files.
"""

from __future__ import annotations

import concurrent.futures
import copy
import itertools
import json
import math
import multiprocessing
import os
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Mapping, Sequence, Union

import numpy as np

from pneu import _pneu

if TYPE_CHECKING:
    from pneu.files import Bench, Scenario

#: the keys that set the run's constant tuning instead of a document field
TUNING_KEYS = ("kcl_n_per_m", "bcl_n_s_per_m")
#: the most runs one chunk holds (progress stays visible on long studies)
MAX_CHUNK = 256
#: the most runs one study may have (a million runs of a few seconds of bench time are days on
#: a workstation): a larger one is refused before its table is allocated
MAX_RUNS = 1_000_000
#: the longest study file read (characters)
MAX_STUDY_FILE_CHARS = 1 << 20


@dataclass(frozen=True)
class Normal:
    """A normal distribution: ``mean``, standard deviation ``std`` (>= 0), in the field's unit."""

    mean: float
    std: float

    def __post_init__(self) -> None:
        _finite("mean", self.mean)
        _finite("std", self.std)
        if self.std < 0:
            raise ValueError(f"normal: std = {self.std} must be >= 0")

    def draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` samples."""
        return rng.normal(self.mean, self.std, n)


@dataclass(frozen=True)
class Uniform:
    """A uniform distribution on ``[low, high)``, in the field's unit."""

    low: float
    high: float

    def __post_init__(self) -> None:
        _finite("low", self.low)
        _finite("high", self.high)
        if not self.low < self.high:
            raise ValueError(f"uniform: low = {self.low} must be below high = {self.high}")
        if not math.isfinite(self.high - self.low):
            raise ValueError(f"uniform: high - low = {self.high} - ({self.low}) overflows; give a narrower range")

    def draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` samples."""
        return rng.uniform(self.low, self.high, n)


@dataclass(frozen=True)
class LogUniform:
    """A log-uniform distribution on ``[low, high)`` (``0 < low < high``): uniform in the
    logarithm, for scale parameters such as ``Kcl`` or a leak area."""

    low: float
    high: float

    def __post_init__(self) -> None:
        _finite("low", self.low)
        _finite("high", self.high)
        if not 0 < self.low < self.high:
            raise ValueError(f"loguniform: needs 0 < low < high, got low = {self.low}, high = {self.high}")

    def draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` samples."""
        return np.exp(rng.uniform(math.log(self.low), math.log(self.high), n))


@dataclass(frozen=True)
class Grid:
    """A list of values, each run with every value of the other grids (a full factorial)."""

    values: tuple[float, ...]

    def __post_init__(self) -> None:
        if len(self.values) == 0:
            raise ValueError("grid: needs at least one value")
        for v in self.values:
            _finite("grid value", v)


Distribution = Union[Normal, Uniform, LogUniform]
Variation = Union[Distribution, Grid, Sequence[float], np.ndarray]


def _finite(name: str, x: Any) -> None:
    if not isinstance(x, (int, float, np.integer, np.floating)) or not math.isfinite(x):
        raise ValueError(f"{name} = {x!r} must be a finite number")


def variation(spec: Union[Variation, Mapping[str, Any]]) -> Union[Distribution, Grid]:
    """A variation from an object, a list of values (a grid) or its TOML table:
    ``{distribution = "normal", mean, std}``, ``{distribution = "uniform" | "loguniform", low,
    high}`` or ``{grid = [...]}``."""
    if isinstance(spec, (Normal, Uniform, LogUniform, Grid)):
        return spec
    if isinstance(spec, Mapping):
        d = dict(spec)
        if "grid" in d:
            if len(d) != 1:
                raise ValueError(f"a grid takes only 'grid', not {sorted(set(d) - {'grid'})}")
            return Grid(tuple(d["grid"]))
        kinds = {"normal": (Normal, ("mean", "std")), "uniform": (Uniform, ("low", "high")),
                 "loguniform": (LogUniform, ("low", "high"))}
        kind = d.pop("distribution", None)
        if kind not in kinds:
            raise ValueError(f"distribution = {kind!r}: choose one of {', '.join(kinds)}, or give grid = [...]")
        cls: Any
        cls, fields = kinds[kind]
        if set(d) != set(fields):
            raise ValueError(f"a {kind} distribution takes {', '.join(fields)}; got {', '.join(sorted(d)) or 'nothing'}")
        out: Union[Distribution, Grid] = cls(**d)
        return out
    if isinstance(spec, (str, bytes)):
        raise ValueError(f"a variation is a distribution, a grid or a list of values, not {spec!r}")
    return Grid(tuple(float(v) for v in np.asarray(spec, dtype=float).ravel()))


def normal(mean: float, std: float) -> Normal:
    """A normal distribution (see :class:`Normal`)."""
    return Normal(mean, std)


def uniform(low: float, high: float) -> Uniform:
    """A uniform distribution (see :class:`Uniform`)."""
    return Uniform(low, high)


def loguniform(low: float, high: float) -> LogUniform:
    """A log-uniform distribution (see :class:`LogUniform`)."""
    return LogUniform(low, high)


def grid(values: Sequence[float]) -> Grid:
    """A grid of values (see :class:`Grid`)."""
    return Grid(tuple(values))


def samples(vary: Mapping[str, Any], n: int | None = None, seed: int = 0) -> tuple[list[str], np.ndarray]:
    """The study's parameter table: ``(keys, rows)`` with one row per run. Grids combine as a
    full factorial (in the order given); each combination then takes ``n`` draws of the
    distributions, drawn key by key in sorted key order from ``numpy.random.default_rng(seed)``."""
    if not vary:
        raise ValueError("vary: give at least one parameter to vary")
    keys = list(vary)
    spec = {k: variation(v) for k, v in vary.items()}
    grids = [k for k in keys if isinstance(spec[k], Grid)]
    dists = sorted(k for k in keys if not isinstance(spec[k], Grid))
    if dists and n is None:
        raise ValueError(f"n: give the number of samples to draw for {', '.join(dists)}")
    if n is not None and (isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1):
        raise ValueError(f"n = {n!r} must be a whole number >= 1")
    if not dists and n is not None:
        raise ValueError("n: a study of grids alone runs every combination once; leave n out")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed = {seed!r} must be a whole number >= 0")
    reps = int(n) if dists and n is not None else 1
    sizes = [len(spec[k].values) for k in grids]  # type: ignore[union-attr]
    total = math.prod(sizes) * reps
    if total > MAX_RUNS:
        what = " x ".join([str(x) for x in sizes] + ([f"n = {reps}"] if dists else []))
        raise ValueError(f"a study of {what} = {total} runs; at most {MAX_RUNS}")
    combos = list(itertools.product(*[spec[k].values for k in grids]))  # type: ignore[union-attr]
    rng = np.random.default_rng(seed)
    rows = np.empty((total, len(keys)))
    for j, k in enumerate(keys):
        if k in grids:
            g = grids.index(k)
            rows[:, j] = np.repeat([c[g] for c in combos], reps)
    for k in dists:
        d = spec[k].draw(rng, total)  # type: ignore[union-attr]
        if not np.isfinite(d).all():
            raise ValueError(f"vary: {k!r}: its draws overflow to infinity; give a narrower distribution")
        rows[:, keys.index(k)] = d
    return keys, rows


def _parent(doc: Any, path: list[str], key: str) -> tuple[Any, Union[str, int]]:
    """The container of the field at ``path`` and the field's key in it (``ValueError`` naming
    the missing part and what is there)."""
    for i, part in enumerate(path):
        last = i == len(path) - 1
        if isinstance(doc, dict):
            if part not in doc:
                where = ".".join(path[:i]) or "the document"
                raise ValueError(f"vary: {key!r}: {where} has no field {part!r}; it has {', '.join(doc)}")
            if last:
                return doc, part
            doc = doc[part]
        elif isinstance(doc, list):
            if not part.isdigit() or int(part) >= len(doc):
                raise ValueError(f"vary: {key!r}: {part!r} is not an index of a list of {len(doc)}")
            if last:
                return doc, int(part)
            doc = doc[int(part)]
        else:
            raise ValueError(f"vary: {key!r}: {'.'.join(path[:i])} is a value, not a table")
    raise ValueError(f"vary: {key!r} names no field")


def _targets(bench: dict[str, Any], scenario: dict[str, Any], keys: Sequence[str]) -> list[Any]:
    """Where each key's value goes: ``(container, field, is_int)``, or the tuning key itself."""
    out: list[Any] = []
    for key in keys:
        if key in TUNING_KEYS:
            out.append(key)
            continue
        head, _, rest = key.partition(".")
        if head not in ("bench", "scenario") or not rest:
            raise ValueError(f"vary: {key!r}: start with 'bench.' or 'scenario.', or use one of {', '.join(TUNING_KEYS)}")
        doc, field = _parent(bench if head == "bench" else scenario, rest.split("."), key)
        value = doc[field]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"vary: {key!r} is {value!r}, not a number")
        out.append((doc, field, isinstance(value, int)))
    if "bcl_n_s_per_m" in keys and "kcl_n_per_m" not in keys:
        raise ValueError("vary: bcl_n_s_per_m replaces the tuning with kcl_n_per_m; vary both")
    return out


def run_chunk(bench_json: str, scenario_json: str, keys: list[str], rows: list[list[float]],
              allow_infeasible: bool = False,
              controller: Any = None) -> tuple[list[tuple[Union[str, None], Union[str, None]]], float]:
    """Runs one chunk of a study (in a worker): per row, ``(report JSON, None)`` or
    ``(None, error)`` (``(report JSON, reason)`` for a Python controller that stopped the run),
    and the seconds the runs took. A ``controller`` is copied afresh for each run."""
    bench, scenario = json.loads(bench_json), json.loads(scenario_json)
    targets = _targets(bench, scenario, keys)
    out: list[tuple[Union[str, None], Union[str, None]]] = []
    # a document no key varies goes to Rust as it came
    vary_bench = any(k.startswith("bench.") for k in keys)
    vary_scenario = any(k.startswith("scenario.") for k in keys)
    t0 = time.perf_counter()
    for row in rows:
        tuning: dict[str, float] = {}
        for t, v in zip(targets, row):
            if isinstance(t, str):
                tuning[t] = v
            else:
                doc, field, is_int = t
                doc[field] = int(round(v)) if is_int else float(v)
        sc_doc = json.dumps(scenario) if vary_scenario else scenario_json
        b_doc = json.dumps(bench) if vary_bench else bench_json
        try:
            if controller is None:
                report = _pneu.measure(sc_doc, b_doc, allow_infeasible, tuning.get("kcl_n_per_m"),
                                       tuning.get("bcl_n_s_per_m"))
                out.append((report, None))
            else:
                out.append(_pneu.measure_with(sc_doc, b_doc, copy.deepcopy(controller), allow_infeasible,
                                              tuning.get("kcl_n_per_m"), tuning.get("bcl_n_s_per_m")))
        except (ValueError, _pneu.SimulationError) as e:
            out.append((None, str(e)))
    return out, time.perf_counter() - t0


def _flatten(prefix: str, x: Any, out: dict[str, Any]) -> None:
    if isinstance(x, dict):
        for k, v in x.items():
            # the paper's claims and the window labels are the same in every run
            if k != "label" and not k.startswith("paper_"):
                _flatten(f"{prefix}.{k}" if prefix else k, v, out)
    elif isinstance(x, list):
        for i, v in enumerate(x):
            _flatten(f"{prefix}.{i}", v, out)
    else:
        out[prefix] = math.nan if x is None else x


#: report fields that are not metrics of the variant
_NOT_METRICS = ("label", "key", "bench", "notes")


def metrics(report: Mapping[str, Any]) -> dict[str, Any]:
    """A run report as flat columns: ``max_abs_dkcl_pct``, ``supply_air_g``,
    ``tracking_rms_error_mm``, ``oscillation.verdict``, ``stiffness.0.dkcl_pct``, ...; missing
    values NaN."""
    out: dict[str, Any] = {}
    for k, v in report.items():
        if k not in _NOT_METRICS:
            _flatten(k, v, out)
    return out


def _executor(executor: Any, workers: int | None) -> tuple[concurrent.futures.Executor, int, bool]:
    """``(executor, its parallel workers, whether this call owns it)``."""
    cpus = os.cpu_count() or 1
    if executor is None or executor == "processes":
        n = workers or cpus
        # spawn, not fork: a forked child would inherit the parent's Rust and BLAS threads'
        # locks; the price is that a script must guard its study with __name__ == "__main__"
        ctx = multiprocessing.get_context("spawn")
        return concurrent.futures.ProcessPoolExecutor(max_workers=n, mp_context=ctx), n, True
    if executor == "threads":
        n = workers or cpus
        return concurrent.futures.ThreadPoolExecutor(max_workers=n), n, True
    if hasattr(executor, "get_executor") and hasattr(executor, "nthreads"):  # a dask.distributed.Client
        n = sum(executor.nthreads().values())
        return executor.get_executor(pure=False), max(1, n), False
    if isinstance(executor, concurrent.futures.Executor):
        n_exec: int = workers or getattr(executor, "_max_workers", None) or cpus
        return executor, n_exec, False
    raise ValueError(f"executor = {executor!r}: choose None or 'processes', 'threads', 'serial', "
                     "a concurrent.futures.Executor or a dask.distributed.Client")


def study(
    bench: Union["Bench", str, "os.PathLike[str]"],
    scenario: Union["Scenario", str, "os.PathLike[str]"],
    vary: Mapping[str, Any],
    n: int | None = None,
    *,
    seed: int = 0,
    executor: Any = None,
    workers: int | None = None,
    chunk_size: int | None = None,
    allow_infeasible: bool = False,
    progress: bool = True,
    controller: Any = None,
) -> Any:
    """Runs ``scenario`` on variants of ``bench`` and returns a DataFrame: one row per run in
    sample order, the varied parameters first (named by their keys), then ``error`` (``None``
    for a run that finished) and the run's metrics (:func:`metrics`; ``oscillation.verdict``
    is the end-of-run verdict: settled, settling, limit_cycle or diverged).

    ``vary`` maps keys (see the module) to a :class:`Normal`, :class:`Uniform`,
    :class:`LogUniform`, a :class:`Grid` or a list of values; ``n`` draws per grid combination
    (see :func:`samples`). ``executor``: ``None`` or ``"processes"`` (local processes, ``workers``
    of them, default one per CPU), ``"threads"``, ``"serial"``, a ``concurrent.futures.Executor``
    or a ``dask.distributed.Client``. The table is the same for every executor. Runs go out in
    chunks of ``chunk_size`` (default: four chunks per worker, at most 256 runs).

    ``controller``: a Python controller (:mod:`pneu.controllers`) in place of the bench's, copied
    afresh for each run; with processes or Dask it must pickle. A run it stops has the reason
    in ``error`` and its metrics up to the stop.

    ``df.attrs`` holds ``bench``, ``scenario``, ``seed`` and ``timing``: ``wall_s``, ``run_s``
    (the runs' own time, summed), ``workers``, ``chunks`` and ``overhead_pct``, the share of the
    workers' wall time not spent in runs (scheduling, transfer, start-up and idle tails).
    """
    from pneu import progress as bars
    from pneu._optional import require
    from pneu.files import as_bench, as_scenario

    pd = require("pandas", "pneu.study", extra="study")
    b, sc = as_bench(bench), as_scenario(scenario)
    bench_json, scenario_json = b._json(), sc._json()
    keys, rows = samples(vary, n, seed)
    # fail on a bad key here, not in every worker
    _targets(json.loads(bench_json), json.loads(scenario_json), keys)
    total = len(rows)
    serial = executor == "serial"
    pool, n_workers, owned = (None, 1, False) if serial else _executor(executor, workers)
    if chunk_size is not None and (isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size < 1):
        raise ValueError(f"chunk_size = {chunk_size!r} must be a whole number >= 1")
    size = chunk_size or max(1, min(MAX_CHUNK, math.ceil(total / (4 * n_workers))))
    chunks = [rows[i:i + size].tolist() for i in range(0, total, size)]
    results: list[Any] = [None] * len(chunks)
    counter = bars.Counter(f"study {sc['name']}") if progress else None
    t0 = time.perf_counter()
    done = 0
    try:
        if pool is None:
            for i, c in enumerate(chunks):
                results[i] = run_chunk(bench_json, scenario_json, keys, c, allow_infeasible, controller)
                done += len(c)
                if counter:
                    counter(done, total)
        else:
            futures = {pool.submit(run_chunk, bench_json, scenario_json, keys, c, allow_infeasible, controller): i
                       for i, c in enumerate(chunks)}
            for f in concurrent.futures.as_completed(futures):
                i = futures[f]
                results[i] = f.result()
                done += len(chunks[i])
                if counter:
                    counter(done, total)
    finally:
        if counter:
            counter.close()
        if owned and pool is not None:
            pool.shutdown(cancel_futures=True)
    wall = time.perf_counter() - t0
    records = []
    for (runs, _), c in zip(results, chunks):
        for (report, err), row in zip(runs, c):
            rec: dict[str, Any] = dict(zip(keys, row))
            rec["error"] = err
            if report is not None:
                rec.update(metrics(json.loads(report)))
            records.append(rec)
    df = pd.DataFrame.from_records(records)
    run_s = sum(r[1] for r in results)
    df.attrs["bench"], df.attrs["scenario"], df.attrs["seed"] = b["name"], sc["name"], seed
    df.attrs["timing"] = {"wall_s": wall, "run_s": run_s, "workers": n_workers, "chunks": len(chunks),
                          "overhead_pct": 100.0 * max(0.0, 1.0 - run_s / (wall * n_workers)) if wall > 0 else 0.0}
    return df


#: a study file to start from (``pneu study FILE --write-example``): the moving mass and the
#: Coulomb friction of the [Abry16] bench drawn around their values, at two closed-loop stiffnesses
EXAMPLE = """bench = "abry16_realistic"
scenario = "abry16_test1"
n = 500
seed = 1

[vary."bench.cylinder.moving_mass_kg"]
distribution = "normal"
mean = 125.0
std = 12.5

[vary."bench.friction.coulomb_n"]
distribution = "uniform"
low = 20.0
high = 60.0

[vary.kcl_n_per_m]
grid = [1e5, 1e6]
"""

#: the columns :func:`summary` shows, when the study has them
SUMMARY_COLUMNS = ("max_abs_dkcl_pct", "tracking_rms_error_mm", "tracking_max_error_mm", "supply_air_g",
                   "spring.force_rms_error_n", "oscillation.position_amplitude_m")


def summary(df: Any) -> str:
    """A study's table as text: runs and failures, the verdicts, and the 5 %, 50 % and 95 %
    quantiles and the maximum of its main metrics, and its timing."""
    t = df.attrs.get("timing", {})
    failed = int(df["error"].notna().sum())
    lines = [f"Study of {df.attrs.get('scenario', '?')} on {df.attrs.get('bench', '?')}: {len(df)} runs, {failed} failed"]
    if "oscillation.verdict" in df:
        counts = df["oscillation.verdict"].value_counts()
        lines.append("verdicts: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    lines += ["", "| metric | 5 % | median | 95 % | max |", "| --- | --- | --- | --- | --- |"]
    for c in SUMMARY_COLUMNS:
        if c in df and df[c].notna().any():
            q = df[c].quantile([0.05, 0.5, 0.95])
            lines.append(f"| {c} | {q.iloc[0]:.4g} | {q.iloc[1]:.4g} | {q.iloc[2]:.4g} | {df[c].max():.4g} |")
    if t:
        lines += ["", f"{t['wall_s']:.1f} s on {t['workers']} workers ({len(df) / max(t['wall_s'], 1e-9):.0f} runs/s, "
                      f"{t['run_s'] / max(len(df), 1) * 1e3:.1f} ms per run, overhead {t['overhead_pct']:.0f} %)"]
    return "\n".join(lines)


def load(source: Union[str, "os.PathLike[str]", Any]) -> dict[str, Any]:
    """A study file (TOML) as :func:`study`'s arguments: ``bench``, ``scenario`` (shipped names or
    paths, relative to the file), ``n``, ``seed``, ``allow_infeasible`` and the ``[vary]`` tables
    (``[vary."bench.cylinder.moving_mass_kg"]`` with ``distribution = "normal"``, ``mean``,
    ``std``; or ``grid = [...]``). Unknown fields are refused."""
    from pneu.files import _read_text, is_file_object

    try:
        import tomllib
    except ImportError:  # Python < 3.11
        import tomli as tomllib  # type: ignore[no-redef,import-not-found,unused-ignore]
    # bounded, a path as a stream: a study file is a few hundred bytes, and a link to
    # /dev/zero or a stream may never end
    if is_file_object(source):
        text, name = _read_text(source, "<stream>", MAX_STUDY_FILE_CHARS + 1)
    else:
        with open(os.fspath(source), encoding="utf-8") as f:
            text, name = _read_text(f, os.fspath(source), MAX_STUDY_FILE_CHARS + 1)
    if len(text) > MAX_STUDY_FILE_CHARS:
        raise ValueError(f"{name}: more than {MAX_STUDY_FILE_CHARS} characters; a study file is a few lines of TOML")
    try:
        d = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"{name}: {e}") from None
    allowed = {"bench", "scenario", "vary", "n", "seed", "allow_infeasible", "description"}
    unknown = set(d) - allowed
    if unknown:
        raise ValueError(f"{name}: unknown field {sorted(unknown)[0]!r}; a study file has {', '.join(sorted(allowed))}")
    for need in ("bench", "scenario", "vary"):
        if need not in d:
            raise ValueError(f"{name}: missing {need!r}")
    # each field's type, named in the file's terms (the fuzz target study_file found an
    # integer bench reaching os.path.join as a TypeError)
    for key, kind, what in (("bench", str, "a bench name or file"), ("scenario", str, "a scenario name or file"),
                            ("description", str, "text"), ("allow_infeasible", bool, "true or false")):
        if key in d and not isinstance(d[key], kind):
            raise ValueError(f"{name}: {key} = {d[key]!r} must be {what}")
    for key in ("n", "seed"):
        if key in d and (isinstance(d[key], bool) or not isinstance(d[key], int)):
            raise ValueError(f"{name}: {key} = {d[key]!r} must be a whole number")
    if not isinstance(d["vary"], dict) or not all(isinstance(v, (dict, list)) for v in d["vary"].values()):
        raise ValueError(f'{name}: vary must hold tables: [vary."bench.PATH"] with distribution or grid')
    base = os.path.dirname(name) if os.path.isfile(name) else ""

    def resolve(x: str) -> str:
        p = os.path.join(base, x)
        return p if x.endswith(".toml") and os.path.exists(p) else x

    try:
        vary = {k: variation(v) for k, v in d["vary"].items()}
    except (ValueError, TypeError) as e:
        raise ValueError(f"{name}: vary: {e}") from None
    return {"bench": resolve(d["bench"]), "scenario": resolve(d["scenario"]), "vary": vary,
            "n": d.get("n"), "seed": d.get("seed", 0), "allow_infeasible": d.get("allow_infeasible", False)}
