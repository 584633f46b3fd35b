"""Property-based tests of the public constructors and ``simulate`` (issue 30, Build).

Random values, types and shapes inside and outside the documented ranges: inside, a short run
is finite or ends with a clear status; outside, a ``ValueError``/``TypeError`` that names the
parameter.  The number of cases run is printed at the end of the module.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ideomotor_ctrl as ic
from ideomotor_ctrl.controllers.idrnn.config import _BOOLS, _INTS, _REALS
from ideomotor_ctrl.simulate import STATUSES

CASES = {"count": 0}
FAST = settings(deadline=None, database=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
PLANT = ic.plants.make("rnn-converging", seed=1)


@pytest.fixture(scope="module", autouse=True)
def _print_case_count(request):
    yield
    line = f"\nhypothesis cases run in {__name__}: {CASES['count']}"
    capture = request.config.pluginmanager.get_plugin("capturemanager")
    if capture is None:  # pragma: no cover - run without output capture
        print(line)
        return
    with capture.global_and_fixture_disabled():
        print(line)


def anything():
    """Values of every kind: reals (non-finite too), integers, booleans, text, None, lists."""
    return st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**6, 10**6),
                     st.booleans(), st.text(max_size=4), st.none(),
                     st.lists(st.floats(-2, 2), max_size=2))


def is_real(value, low=-math.inf, high=math.inf, low_open=False, high_open=False,
            allow_inf=False) -> bool:
    """The documented rule of a real parameter."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return False
    v = float(value)
    if math.isnan(v) or (math.isinf(v) and not allow_inf):
        return False
    return (v > low if low_open else v >= low) and (v < high if high_open else v <= high)


def is_int(value, low=None, high=None) -> bool:
    if isinstance(value, bool) or not isinstance(value, int):
        return False
    return (low is None or value >= low) and (high is None or value <= high)


def check_short_run(ctrl, steps=15):
    """A short closed loop: it finishes with finite signals or ends with a known status."""
    run = ic.simulate(PLANT, ctrl, 0.3, steps)
    assert run.status in STATUSES, run.status
    assert np.isfinite(run.y).all() and np.isfinite(run.u).all()
    assert len(run.y) == run.end_tick <= steps
    if run.finished:
        assert run.end_tick == steps
    else:
        assert run.message


def check_case(make, name, inside):
    """``make()`` works and runs when ``inside``; else is an error naming ``name``."""
    CASES["count"] += 1
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if inside:
            check_short_run(make())
        else:
            with pytest.raises((TypeError, ValueError)) as err:
                make()
            assert name in str(err.value), str(err.value)


# --- the IDRNN: every integer, real and boolean parameter of its configuration ----------------
IDRNN_INTS = {k: v for k, v in _INTS.items() if k not in ("n_y", "n_u")}
IDRNN_REALS = dict(_REALS)
SMALL = {"n_r": 8, "warmup": 3}


@settings(FAST, max_examples=250)
@given(name=st.sampled_from(sorted(IDRNN_INTS)), value=st.one_of(st.integers(-3, 12),
                                                                 anything()))
def test_idrnn_integer_parameters(name, value):
    low = IDRNN_INTS[name]
    inside = is_int(value, low, None) and value <= 12
    if value is None or (is_int(value) and value > 12):
        return  # None: the default; large sizes: too slow for a property test
    params = SMALL | {name: value}
    check_case(lambda: ic.IDRNN(seed=0, **params), name, inside)


@settings(FAST, max_examples=300)
@given(name=st.sampled_from(sorted(IDRNN_REALS)), data=st.data())
def test_idrnn_real_parameters(name, data):
    low, high, low_open, high_open, allow_inf = IDRNN_REALS[name]
    finite_low = max(low, -1e6)
    finite_high = min(high, 1e6)
    value = data.draw(st.one_of(
        st.floats(finite_low, finite_high, exclude_min=low_open, exclude_max=high_open),
        st.floats(finite_low - 10, finite_low), st.floats(finite_high, finite_high + 10),
        anything()))
    if value is None:
        return
    inside = is_real(value, low, high, low_open, high_open, allow_inf)
    # future_innovation is read by Algorithm 3 only, scaled_weight and offset_walk by its
    # future_moves
    algorithm = {"future_innovation": {"delay": 2}, "scaled_weight": {"delay": 12},
                 "offset_walk": {"delay": 12}}.get(name, {})
    check_case(lambda: ic.IDRNN(seed=0, **SMALL, **algorithm, **{name: value}), name, inside)


def test_a_negative_zero_is_zero():
    # found by test_idrnn_real_parameters: numpy refuses the babbling's scale of -0.0
    assert math.copysign(1.0, ic.validation.check_real("x", -0.0, low=0.0)) == 1.0
    assert ic.IDRNN(seed=0, **SMALL, babble_amplitude=-0.0).step([0.0], [0.1]).shape == (1,)


@settings(FAST, max_examples=100)
@given(name=st.sampled_from(sorted(_BOOLS)), value=anything())
def test_idrnn_boolean_parameters(name, value):
    if value is None:
        return
    # future_moves is Algorithm 3's at a long horizon (refused without delay, by name too)
    algorithm = {"delay": 12} if name == "future_moves" else {}
    check_case(lambda: ic.IDRNN(seed=0, **SMALL, **algorithm, **{name: value}), name,
               isinstance(value, bool))


# --- the DRA --------------------------------------------------------------------------------
DRA_REALS = {"lam": (0.0, 1.0, True, False), "mu": (0.0, math.inf, False, False),
             "eta": (0.0, math.inf, True, False), "readout_init_std": (0.0, math.inf, False, False),
             "noise_std": (0.0, math.inf, False, False),
             "input_std": (0.0, math.inf, False, False), "tau": (0.0, math.inf, True, False),
             "leak": (0.0, math.inf, False, False)}
DRA_INTS = {"delay": 1, "n_r": 1, "noise_ticks": 0}
DRA_BOOLS = ("symmetrize", "readout_inputs", "readout_bias")


@settings(FAST, max_examples=150)
@given(name=st.sampled_from(sorted(DRA_REALS) + sorted(DRA_INTS) + list(DRA_BOOLS)),
       data=st.data())
def test_dra_parameters(name, data):
    if name in DRA_INTS:
        value = data.draw(st.one_of(st.integers(-3, 10), anything()))
        inside = is_int(value, DRA_INTS[name], 10)
        if is_int(value) and value > 10:
            return
    elif name in DRA_BOOLS:
        value = data.draw(anything())
        inside = isinstance(value, bool)
    else:
        low, high, low_open, high_open = DRA_REALS[name]
        value = data.draw(st.one_of(
            st.floats(low, min(high, 1e3), exclude_min=low_open, exclude_max=high_open),
            st.floats(low - 5, low), anything()))
        inside = is_real(value, low, high, low_open, high_open)
    if value is None:
        return
    params = {"n_r": 8, "delay": 2} | {name: value}
    check_case(lambda: ic.DRA(seed=0, **params), name, inside)


# --- the PID --------------------------------------------------------------------------------
PID_REALS = {"kp": (0.0, math.inf, False), "ki": (0.0, math.inf, False),
             "kd": (0.0, math.inf, False), "dt": (0.0, math.inf, True),
             "n_filter": (0.0, math.inf, True), "b": (0.0, 1.0, False),
             "c": (0.0, 1.0, False), "u0": (-math.inf, math.inf, False)}


@settings(FAST, max_examples=200)
@given(name=st.sampled_from(sorted(PID_REALS) + ["direction"]), data=st.data())
def test_pid_parameters(name, data):
    if name == "direction":
        value = data.draw(st.one_of(st.sampled_from([1, -1, 0, 2]), anything()))
        inside = not isinstance(value, bool | str) and value in (1, -1)
    else:
        low, high, low_open = PID_REALS[name]
        value = data.draw(st.one_of(st.floats(max(low, -1e3), min(high, 1e3),
                                              exclude_min=low_open), anything()))
        inside = is_real(value, low, high, low_open)
    if value is None:
        return
    check_case(lambda: ic.PID(**{name: value}), name, inside)


# --- simulate -------------------------------------------------------------------------------
@settings(FAST, max_examples=250)
@given(steps=st.one_of(st.integers(-3, 40), st.floats(-3, 40), st.text(max_size=2),
                       st.booleans()),
       divergence=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=2),
                            st.booleans()),
       rows=st.integers(0, 45), cols=st.integers(1, 2),
       spoil=st.sampled_from([None, np.nan, np.inf]),
       record=st.one_of(st.lists(st.sampled_from(["d", "p", "v", "bogus", 3]), max_size=2),
                        st.text(max_size=3)))
def test_simulate_arguments(steps, divergence, rows, cols, spoil, record):
    CASES["count"] += 1
    reference = np.full((rows, cols), 0.2)
    if spoil is not None and rows:
        reference[rows // 2, 0] = spoil
    good_steps = (not isinstance(steps, bool | str) and math.isfinite(steps) and steps >= 0
                  and int(steps) == steps)
    good_div = is_real(divergence, 0.0, math.inf, True)
    good_record = not isinstance(record, str) and all(isinstance(r, str) for r in record)
    good_ref = cols == 1 and spoil is None and good_steps and rows >= int(steps)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            run = ic.simulate(ic.plants.make("linear-oscillator"), ic.PID(kp=0.5), reference,
                              steps, divergence=divergence, record=record)
    except (TypeError, ValueError) as exc:
        assert not (good_steps and good_div and good_record and good_ref), exc
        assert str(exc)
        return
    assert good_steps and good_div and good_record, (steps, divergence, record)
    assert run.status in STATUSES
    assert np.isfinite(run.y).all() and np.isfinite(run.u).all()


_ENTRIES = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                     st.sampled_from([1e308, -1e308, 1e200, math.nan, math.inf, -math.inf]))


@FAST
@given(st.lists(st.lists(_ENTRIES, max_size=40), min_size=1, max_size=3))
def test_all_finite_of_several_arrays_is_numpys_isfinite(entries):
    """The fast test of validation.all_finite (a running sum of the entries) decides as
    np.isfinite does, vectors whose sum overflows included, without a warning."""
    from ideomotor_ctrl.validation import all_finite

    CASES["count"] += 1
    arrays = [np.array(e, dtype=float) for e in entries]
    assert all_finite(*arrays) == all(bool(np.isfinite(a).all()) for a in arrays)
