"""Generated sweep files: every document is either a sweep or one InputError line, nothing else.

Hypothesis builds ``[sweep]`` tables from the real keys with values of every TOML type
(numbers, NaN and infinities, strings, booleans, lists, tables) and the derived expressions
from numbers, names and operators; ``sweep_from_dict`` must return a spec or raise
:class:`~autovoyage.errors.InputError` with a one-line message, never another exception (a
TypeError, a RecursionError, a hang). Valid specs have every run's scenario validated.
"""

import math

from hypothesis import given
from hypothesis import strategies as st

from autovoyage.errors import InputError
from autovoyage.sweep import sweep_from_dict
from autovoyage.sweep.expr import evaluate
from autovoyage.tuning.command import WEIGHT_MAX, check_tuning_options

SCALARS = st.one_of(
    st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True),
    st.booleans(), st.text(max_size=8), st.none(),
)  # fmt: skip
VALUES = st.recursive(SCALARS, lambda inner: st.lists(inner, max_size=3)
                      | st.dictionaries(st.text(max_size=4), inner, max_size=2),
                      max_leaves=6)  # fmt: skip
KEYS = st.sampled_from([
    "environment.current", "sensors.position_noise", "sensors.seed", "voyage.goal",
    "voyage.heading", "simulation.duration", "moving_obstacles[0].heading", "planner.cell",
    "colregs.safety_distance", "nope.key", "x", "run", "gains", "environment..current", "",
])  # fmt: skip
EXPR = st.recursive(
    st.one_of(st.integers(-100, 100).map(str), st.sampled_from(["run", "sample", "pi", "x",
                                                                "1e308", "0"])),
    lambda inner: st.one_of(
        st.tuples(inner, st.sampled_from(["+", "-", "*", "/", "//", "%", "**"]), inner)
        .map(lambda t: f"({t[0]} {t[1]} {t[2]})"),
        st.tuples(st.sampled_from(["sin", "sqrt", "log", "exp", "int", "min", "bogus"]), inner)
        .map(lambda t: f"{t[0]}({t[1]})"),
        st.lists(inner, min_size=1, max_size=2).map(lambda xs: f"[{', '.join(xs)}]"),
    ),
    max_leaves=8,
)  # fmt: skip


@st.composite
def sweep_documents(draw):
    sw = {"scenario": draw(st.sampled_from(["base.toml"] * 6 + ["missing.toml", 3]))}
    for key in draw(st.lists(st.sampled_from(["samples", "seed", "name", "gains"] * 3 + ["bogus"]),
                             max_size=3, unique=True)):  # fmt: skip
        sw[key] = draw(VALUES)
    for table in draw(st.lists(st.sampled_from(["uniform", "grid", "derived"]), max_size=3,
                               unique=True)):  # fmt: skip
        if draw(st.booleans()):
            sw[table] = draw(VALUES)
            continue
        entries = {}
        for key in draw(st.lists(KEYS, max_size=2, unique=True)):
            entries[key] = draw(EXPR) if table == "derived" else draw(VALUES)
        sw[table] = entries
    return {"sweep": sw}


@given(sweep_documents())
def test_generated_sweep_documents_are_a_spec_or_one_input_error(base_folder, document):
    try:
        spec = sweep_from_dict(document, base_folder, name="fuzz")
    except InputError as exc:
        assert "\n" not in str(exc) and str(exc)
        return
    assert len(spec.runs) >= 1
    for run in spec.runs[:3]:
        assert spec.scenario(run).name.startswith(spec.name)


@given(EXPR)
def test_generated_expressions_evaluate_or_raise_one_input_error(text):
    try:
        value = evaluate(text, {"run": 3, "sample": 1, "x": 0.5}, "sensors.seed")
    except InputError as exc:
        assert "\n" not in str(exc) and len(str(exc)) < 400
        return
    assert isinstance(value, int | float | list)


FLOATS = st.floats(allow_nan=True, allow_infinity=True)


@given(st.one_of(st.none(), FLOATS), st.integers(-5, 50),
       st.one_of(st.none(), st.lists(FLOATS, min_size=3, max_size=3)))  # fmt: skip
def test_tuning_options_are_accepted_exactly_when_they_name_a_tuning(horizon, maxiter, weights):
    ok = ((horizon is None or (math.isfinite(horizon) and horizon > 0)) and maxiter >= 1
          and (weights is None or (all(math.isfinite(w) and 0 <= w <= WEIGHT_MAX
                                       for w in weights)
                                   and any(w > 0 for w in weights))))  # fmt: skip
    try:
        check_tuning_options(horizon, maxiter, weights)
    except InputError as exc:
        assert not ok and str(exc).startswith("`--") and "\n" not in str(exc)
    else:
        assert ok
