"""Issue 35 part 3: the public Python API called with random and hostile arguments (any
dtype, shape, order and writeability of arrays; NaN, infinities, huge and negative integers;
wrong types) raises only documented exceptions, never a ``PanicException`` (which derives from
``BaseException``, so ``except Exception`` below would not catch it and the test fails) and
never crashes the interpreter.

Deterministic (``derandomize``) with a bounded number of examples; a longer profile:
``PNEU_HYPOTHESIS_EXAMPLES=20000 pytest tests/test_hostile_api.py``."""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import pneu

EXAMPLES = int(os.environ.get("PNEU_HYPOTHESIS_EXAMPLES", "150"))
SETTINGS = settings(max_examples=EXAMPLES, derandomize=True, deadline=None)
# what the API documents that it raises on bad input
DOCUMENTED = (ValueError, TypeError, OverflowError, OSError, KeyError, IndexError, pneu.SimulationError)

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.sampled_from([0, -1, 1e308, -1e308, 5e-324, float("nan"), float("inf")]),
)
dtypes = st.sampled_from([np.float64, np.float32, np.int64, np.int8, np.uint8, np.bool_, np.complex128])


@st.composite
def arrays(draw: st.DrawFn) -> np.ndarray:
    shape = draw(hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=6))
    a = draw(hnp.arrays(draw(dtypes), shape))
    if draw(st.booleans()) and a.ndim >= 2:
        a = np.asfortranarray(a)
    if draw(st.booleans()) and a.ndim >= 1 and a.shape[0] > 1:
        a = a[::2]
    if draw(st.booleans()):
        a.flags.writeable = False
    return a


anything = st.one_of(numbers, arrays(), st.none(), st.text(max_size=8), st.booleans(),
                     st.lists(numbers, max_size=4))


def _call(f, *args, **kw) -> None:
    try:
        f(*args, **kw)
    except DOCUMENTED:
        pass


_TABLE = pneu.FlowTable.default()
_CTL = pneu.Backstepping(table=_TABLE)
_BATCH = pneu.BatchBench("abry16_realistic", 3)
_BATCH.reset()


@SETTINGS
@given(args=st.lists(anything, min_size=0, max_size=4))
def test_batch_bench_takes_anything_without_a_panic(args):
    _call(_BATCH.step, *args[:2])
    _call(_BATCH.reset, *args[:2])
    _call(_BATCH.reset_lane, *args[:3])
    _call(_BATCH._b.step, *args[:2])


# a 0-d complex array passed where a float is taken converts as float() converts it (its real
# part, with numpy's ComplexWarning): numpy's semantics, not an error
@pytest.mark.filterwarnings("ignore::numpy.exceptions.ComplexWarning")
@SETTINGS
@given(a=anything, b=anything, c=anything, d=anything)
def test_core_functions_take_anything_without_a_panic(a, b, c, d):
    _call(pneu.nozzle_mass_flow, a, b, c)
    _call(pneu.at_transform, a, b, c, d, a)
    _call(pneu.at_inverse, a, b, c, d, b)
    _call(pneu.min_damping, a, b)
    _call(pneu.Tuning, a, b, c)
    _call(_TABLE.flow, a, b)
    _call(_TABLE.voltage, c, d)
    _call(pneu.FlowTable.from_csv, a if isinstance(a, str) else "pressure_pa,voltage_v,mass_flow_kg_s\n1,2,3", b)
    _call(_CTL.set_tuning, a, b)


@pytest.mark.filterwarnings("ignore::numpy.exceptions.ComplexWarning")
@SETTINGS
@given(m=st.lists(anything, min_size=4, max_size=4), r=anything)
def test_controller_step_takes_anything_without_a_panic(m, r):
    _call(_CTL.step, *m)
    _call(_CTL.step, *m, r)
    _call(_CTL.step_many, *m)
    _call(_CTL.step_many, *m, r)


@pytest.mark.filterwarnings("ignore::numpy.exceptions.ComplexWarning")
@SETTINGS
@given(a=anything, b=anything)
def test_documents_take_anything_without_a_panic(a, b):
    bench = pneu.Bench.load("abry16_realistic")
    for path in (("supply", "pressure_pa"), ("sensors", "seed"), ("cylinder", "through_rod"), ("valves", "kind")):
        try:
            bench[path[0]][path[1]] = a
        except (*DOCUMENTED, AttributeError):
            pass
    _call(pneu.Bench.new, bore_m=a, rod_m=b, stroke_m=0.1, mass_kg=1.0, supply_pa=6e5)


def test_the_hostile_values_reach_the_bindings():
    # the strategies above are not vacuous: each kind of hostile array is drawn
    seen: set[str] = set()

    @settings(max_examples=200, derandomize=True, deadline=None)
    @given(a=arrays())
    def probe(a):
        seen.add(a.dtype.name)
        if not a.flags.writeable:
            seen.add("read-only")
        if a.ndim >= 2 and not a.flags.c_contiguous:
            seen.add("non-contiguous")

    probe()
    assert {"read-only", "non-contiguous", "complex128", "float64"} <= seen, seen


# Every public callable of the package, called with hostile positional arguments. Left out:
# the ones whose valid arguments start long work that a hostile list can reach (sweep_kcl
# runs a simulation per number; study starts worker pools; cosimulate needs FMU files).
_SLOW = {"sweep_kcl", "study", "cosimulate"}
# result types: pneu builds them from its own outputs and documents no constructor for users
# (their fields are typed dataclasses or wrap a run's trace)
_RESULTS = {"SimResult", "ScenarioReport", "DesignMap", "Sizing", "SpringRegion", "StiffnessMeasure", "Replay",
            "Identification", "TableFit", "SpringMetrics", "BacksteppingOutput", "Trace"}
_PUBLIC = sorted(n for n in pneu.__all__ if callable(getattr(pneu, n)) and n not in _SLOW | _RESULTS
                 and not (isinstance(getattr(pneu, n), type) and issubclass(getattr(pneu, n), BaseException))
                 and not isinstance(getattr(pneu, n), type(pneu.Fault)))
# one instance of each controller and model class, whose methods are called the same way
_INSTANCES = {"Backstepping": _CTL, "PidSpring": pneu.PidSpring(), "PredictiveController": pneu.PredictiveController(),
              "Predictor": pneu.Predictor(), "Spring": pneu.Spring(), "FlowTable": _TABLE,
              "Tuning": pneu.Tuning(2.0, 1e5)}
_METHODS = sorted((k, m) for k, o in _INSTANCES.items() for m in dir(o)
                  if not m.startswith("_") and callable(getattr(o, m)) and m not in ("from_csv", "default"))


@pytest.mark.filterwarnings("ignore::numpy.exceptions.ComplexWarning")
@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@settings(max_examples=max(20, EXAMPLES // 5), derandomize=True, deadline=None)
@given(args=st.lists(st.one_of(numbers, arrays(), st.text(max_size=8), st.booleans(), st.lists(numbers, max_size=4)),
                     min_size=1, max_size=4))
def test_every_public_callable_and_method_takes_hostile_arguments(args, tmp_path_factory):
    # issue 35 part 3, widened: not only the functions named above, every one the package
    # exports (None is left out of the arguments: it asks for a default, and the defaults
    # of reproduce() are the whole reproduction)
    here = os.getcwd()
    os.chdir(tmp_path_factory.mktemp("hostile"))  # a hostile string is never a file of the project
    try:
        for name in _PUBLIC:
            _call(getattr(pneu, name), *args)
        for cls, m in _METHODS:
            _call(getattr(_INSTANCES[cls], m), *args)
    finally:
        os.chdir(here)


def test_the_widened_test_reaches_the_whole_api():
    # not vacuous: the package's callables and the controllers' methods are all in it
    assert {"simulate", "design", "linearize", "export_fmu", "read_table", "Bench", "BatchBench"} <= set(_PUBLIC)
    assert {("PidSpring", "step"), ("PredictiveController", "update"), ("Predictor", "predict"),
            ("Spring", "masses_for"), ("Backstepping", "step_many")} <= set(_METHODS)
    assert len(_PUBLIC) >= 30, _PUBLIC


def test_the_widened_test_s_findings_are_type_errors_that_say_what_is_taken():
    # what the widened test found: margins(0.0) and read_table(path, columns=inf) raised
    # AttributeError from deep inside
    with pytest.raises(TypeError, match="takes the sampled loop pneu.linearize returns"):
        pneu.margins(0.0)
    with pytest.raises(TypeError, match="columns must map your column names to pneu's"):
        pneu.read_table("t.csv", float("inf"))
