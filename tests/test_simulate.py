"""The lean closed loop: tick convention, statuses, scaling, preview, metrics."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from threadpoolctl import threadpool_info, threadpool_limits

import ideomotor_ctrl as ic
from ideomotor_ctrl import metrics


class Echo:
    """u[k] = gain * (r - y): a user's own controller class."""

    def __init__(self, gain=0.5, preview=0):
        self.gain, self.preview, self.seen = gain, preview, []

    def reset(self):
        self.seen = []

    def step(self, y, r):
        self.seen.append((np.copy(y), np.copy(r)))
        return self.gain * (np.asarray(r) - np.asarray(y))


def test_tick_convention_and_user_controller():
    plant = ic.plants.make("linear-oscillator")
    ctrl = Echo()
    run = ic.simulate(plant, ctrl, 1.0, steps=50, record_states=True)
    x = plant.x0
    for k in range(50):
        y = plant.output(x)
        np.testing.assert_allclose(run.y[k], y)
        u = 0.5 * (1.0 - y)
        np.testing.assert_allclose(run.u[k], u)
        x = plant.update(x, u)


def test_a_reference_for_the_first_outputs_is_measured_on_them():
    plant = ic.plants.StateOutput(ic.plants.make("linear-oscillator"))  # y, then the state
    ctrl = ic.IDRNN(seed=0, n_y=plant.n_y, controlled=[0])
    run = ic.simulate(plant, ctrl, ic.targets.sine(period=100), steps=300)
    assert run.r.shape == (300, 1) and run.tracked.shape == (300, 1)
    assert run.mae(last=100) == metrics.mae(run.y[:, :1], run.r, last=100)
    assert run.metrics()["iae"] == metrics.iae(run.y[:, :1], run.r)


def test_preview_gives_the_reference_ahead():
    ref = np.arange(20.0)
    ctrl = Echo(preview=3)
    run = ic.simulate(ic.plants.make("linear-oscillator"), ctrl, ref, steps=15)
    assert [float(r[0]) for _, r in ctrl.seen] == list(ref[3:18])
    np.testing.assert_array_equal(run.r[:, 0], ref[:15])
    with pytest.raises(ValueError, match="18 are needed"):
        ic.simulate(ic.plants.make("linear-oscillator"), Echo(preview=3), ref[:17], steps=15)


def test_divergence_and_invalid_measurement_statuses():
    plant = ic.plants.make("linear-oscillator")
    run = ic.simulate(plant, Echo(gain=-50.0), 1.0, steps=500)
    assert run.status == "diverged" and 0 < run.end_tick < 500
    assert len(run.y) == run.end_tick and np.isfinite(run.y).all()
    assert run.mae(last=10) == float("inf")

    class Bad(Echo):
        def step(self, y, r):
            return np.array([np.nan])

    run = ic.simulate(plant, Bad(), 1.0, steps=10)
    assert run.status == "controller-fault" and run.end_tick == 0


def test_nan_in_plant_state_is_reported_with_its_tick():
    plant = ic.plants.make("linear-oscillator")
    x0 = np.array([np.nan, 0.0])
    run = ic.simulate(plant, Echo(), 0.0, steps=10, x0=x0)
    assert run.status == "invalid-measurement" and run.end_tick == 0
    assert "tick 0" in run.message


def test_scaling_gives_the_controller_normalised_signals():
    plant = ic.plants.make("linear-oscillator")
    plant.scaling = ic.plants.Scaling([1.0], [2.0], [3.0], [4.0])
    ctrl = Echo(gain=0.0)
    run = ic.simulate(plant, ctrl, 5.0, steps=3)
    y0, r0 = ctrl.seen[0]
    np.testing.assert_allclose(r0, [(5.0 - 1.0) / 2.0])
    np.testing.assert_allclose(y0, (run.y[0] - 1.0) / 2.0)
    np.testing.assert_allclose(run.u, 3.0)  # u = 3 + 4 * 0


def test_recorded_idrnn_signals_and_pandas():
    run = ic.simulate(ic.plants.make("rnn-converging", seed=1), ic.IDRNN(seed=0),
                      ic.targets.sine(), steps=50, record=["prediction", "perception"])
    assert run.signals["prediction"].shape == (50, 1)
    df = run.to_pandas()
    assert {"y[0]", "u[0]", "r[0]", "prediction[0]"} <= set(df.columns)


def test_metrics_oracles():
    y = np.array([0.0, 1.0, 2.0, 3.0])
    r = np.array([1.0, 1.0, 1.0, 1.0])
    assert metrics.mae(y, r) == pytest.approx(1.0)
    assert metrics.mae(y, r, last=2) == pytest.approx(1.5)
    assert metrics.iae(y, r, dt=2.0) == pytest.approx(8.0)
    assert metrics.ise(y, r) == pytest.approx(6.0)
    np.testing.assert_allclose(metrics.sliding_l1(y, r, window=2), [0.5, 0.5, 1.5])
    np.testing.assert_allclose(metrics.sliding_l1(y, r, window=2, delay=1), [0.5, 1.5])
    e = np.r_[np.ones(50), np.zeros(100)]
    assert metrics.time_to_converge(e, np.zeros(150), tol=0.01, window=10) == 50
    assert metrics.time_to_converge(np.ones(50), np.zeros(50), tol=0.01, window=10) is None


@given(e=arrays(np.float64, st.integers(3, 40), elements=st.floats(-5, 5)),
       window=st.integers(1, 3), start=st.integers(0, 2))
def test_the_worst_window_is_the_largest_window_mean_from_start_on(e, window, start):
    means = [np.abs(e[k : k + window]).mean() for k in range(start, len(e) - window + 1)]
    if not means:
        with pytest.raises(ValueError, match="too short"):
            metrics.worst_window(e, np.zeros_like(e), window=window, start=start)
        return
    assert metrics.worst_window(e, np.zeros_like(e), window=window, start=start) == (
        pytest.approx(max(means)))


def test_the_worst_window_refuses_a_run_too_short_and_is_inf_for_a_failed_run():
    with pytest.raises(ValueError, match="start=3"):
        metrics.worst_window(np.zeros(5), np.zeros(5), window=3, start=3)
    plant = ic.plants.make("rnn-converging", seed=1)
    run = ic.simulate(plant, ic.IDRNN(seed=0), 0.5, steps=40, divergence=0.1)
    assert run.status == "diverged" and run.worst_window(window=5) == float("inf")


def test_targets():
    s = ic.targets.sine(period=100)
    np.testing.assert_allclose(s(np.array([25]))[0], [1.0])
    st = ic.targets.steps([1.0, 2.0], duration=3)
    assert st(np.arange(7))[:, 0].tolist() == [1, 1, 1, 2, 2, 2, 1]
    h = ic.targets.heating_tank_profile()
    v = h(np.arange(1800))[:, 0]
    assert np.array_equal(v[:900], v[900:])
    assert v[0] == 35 and v[449] == pytest.approx(43 - 8 / 225) and v[450] == 32
    assert v.min() >= 26 and v.max() <= 43
    arr = ic.targets.as_array(lambda k: np.sin(k), 5)
    assert arr.shape == (5, 1)
    with pytest.raises(ValueError, match="period"):
        ic.targets.sine(period=0)


def test_a_non_finite_reference_is_refused_with_its_first_tick_and_value():
    ref = np.zeros(6)
    ref[[3, 5]] = [np.nan, np.inf]
    with pytest.raises(ValueError, match=r"reference is \[nan\] at tick 3 \(2 ticks"):
        ic.targets.as_array(ref, 6)


def test_the_motor_target_is_recorded_across_the_warm_up_as_nan():
    run = ic.simulate(ic.plants.make("rnn-converging", seed=1), ic.IDRNN(seed=0, warmup=20),
                      ic.targets.sine(), steps=40, record=["motor_target"])
    target = run.signals["motor_target"]
    assert target.shape == (40, 1)
    assert np.isnan(target[:20]).all() and np.isfinite(target[20:]).all()


class _BlasProbe:
    """A user's controller that records the BLAS thread counts threadpoolctl reports."""

    n_y = n_u = 1

    def __init__(self):
        self.seen: list[set[int]] = []

    def reset(self) -> None:
        self.seen = []

    def step(self, y, r):
        self.seen.append({pool["num_threads"] for pool in threadpool_info()
                          if pool["user_api"] == "blas"})
        return np.zeros(1)


def test_simulate_runs_with_one_blas_thread_unless_told_otherwise():
    plant = ic.plants.make("linear-oscillator")
    with threadpool_limits(limits=2, user_api="blas"):
        outside = {pool["num_threads"] for pool in threadpool_info()
                   if pool["user_api"] == "blas"}
        if outside != {2}:
            pytest.skip(f"BLAS cannot run 2 threads here ({outside})")
        pinned, free, chosen = _BlasProbe(), _BlasProbe(), _BlasProbe()
        ic.simulate(plant, pinned, 0.0, steps=3)
        ic.simulate(plant, free, 0.0, steps=3, blas_threads=None)
        ic.simulate(plant, chosen, 0.0, steps=3, blas_threads=2)
        with ic.single_blas_thread():
            inside = {pool["num_threads"] for pool in threadpool_info()
                      if pool["user_api"] == "blas"}
        after = {pool["num_threads"] for pool in threadpool_info() if pool["user_api"] == "blas"}
    assert pinned.seen == [{1}] * 3
    assert free.seen == [{2}] * 3 and chosen.seen == [{2}] * 3
    assert inside == {1} and after == {2}
    with pytest.raises(ValueError, match="blas_threads"):
        ic.simulate(plant, _BlasProbe(), 0.0, steps=3, blas_threads=0)


class Shown:
    """A user's plant: ``x[k+1] = x[k] + step``, showing ``x[0]`` as ``kind`` makes it."""

    dt, name, time_varying = True, "shown", False
    n_y = n_u = 1

    def __init__(self, x0, step, kind=np.asarray, n_u=1):
        self.x0, self.step, self.kind = np.asarray(x0, float), step, kind
        self.n_x, self.n_u = self.x0.size, n_u
        self.scaling = ic.plants.Scaling.identity(1, n_u)

    def output(self, x):
        return self.kind([x[0]])

    def update(self, x, u):
        return x + self.step

    def saturate(self, u):
        return u


@pytest.mark.parametrize("step, status, tick", [
    ([0.0, np.nan], "invalid-measurement", 1),  # a NaN state the output does not show
    ([0.0, np.inf], "invalid-measurement", 1),
    ([0.0, 0.0], "finished", 6),  # finite states whose sum of squares overflows
    ([4e5, 0.0], "diverged", 3),  # |y| = 1.2e6 > 1e6 at tick 3
])
def test_the_fast_measurement_tests_end_a_run_exactly_where_numpys_do(step, status, tick):
    plant = Shown([0.0, 1e200], np.array(step))
    run = ic.simulate(plant, Echo(), 0.0, steps=6, record_states=True)
    assert (run.status, run.end_tick) == (status, tick)
    assert np.isfinite(run.y).all() and len(run.x) == tick


@pytest.mark.parametrize("kind", [list, lambda v: np.asarray(v, np.float32),
                                  lambda v: np.asarray(v).reshape(1, 1)])
def test_measurements_of_other_kinds_take_the_exact_tests(kind):
    plant = Shown([0.0], np.array([3e5]), kind=kind)
    run = ic.simulate(plant, Echo(gain=0.0), 0.0, steps=10)
    assert (run.status, run.end_tick) == ("diverged", 4)
    np.testing.assert_array_equal(run.y[:, 0], [0.0, 3e5, 6e5, 9e5])


def test_a_huge_but_finite_action_is_not_a_fault():
    class Huge(Echo):
        def step(self, y, r):
            return np.array([1e308, 1e308])  # their sum overflows: the exact test decides

    run = ic.simulate(Shown([0.0], np.array([0.0]), n_u=2), Huge(), 0.0, steps=3)
    assert run.status == "finished" and (run.u == 1e308).all()
    run = ic.simulate(Shown([0.0], np.array([0.0]), n_u=2), Huge(), 0.0, steps=3, scaled=False)
    assert run.status == "finished"
