"""
The IDRNN inside a python-control interconnection
=================================================

The IDRNN is a python-control ``NonlinearIOSystem`` like any other block, so it can be wired
into a loop with a sensor filter, an actuator saturation and a load disturbance, and it learns
online inside ``control.input_output_response``.

The loop (:func:`ideomotor_ctrl.closed_loop`, which calls ``control.interconnect``)::

    r --> [IDRNN] --u--> [saturation] --(+ d)--> [rnn-oscillatory] --y--+--> y
             ^                                                          |
             +-------- y_meas ------- [sensor 1/(s+1)] <----------------+

- plant: the random network ``rnn-oscillatory`` (docs/plants.rst section 1);
- sensor: a first-order filter ``1 / (s + 1)`` of one tick's time constant, sampled with
  ``control.sample_system``; the IDRNN sees only the filtered measurement ``y_meas``;
- actuator: :func:`ideomotor_ctrl.iosys.saturation`, ``|u| <= 3``;
- load disturbance: :func:`ideomotor_ctrl.iosys.step_signal`, 0.2 added to the plant's input
  from tick 2000 on.

Which IDRNN: the sampled sensor answers ``y[k]`` only at ``k + 1`` (``sample_system`` holds its
input over the tick), so an action moves the measurement two ticks on.  The delayed form with
``delay = 2`` (Algorithm 3) is the one meant for such a loop; Algorithm 2's one-step inverse
(set ``DELAY = 0`` to see it) loses this draw's loop while it learns, before the disturbance
comes (``plants.from_iosystem``, "Which IDRNN", says the same of a sampled lag of relative
degree two).

Memory: the learning form's state holds the RLS matrices (the loop's state count is printed
below), and ``input_output_response`` stores every state at every tick, so the response is
computed in chunks, each starting from the state the last one reached (a long run would use
``ic.simulate``).

After learning, the controller is frozen (learning off, state = network activity only) and
linearised with ``control.linearize`` around the mean of the trajectory it reached; the
poles of the frozen controller and of the linearised frozen closed loop are plotted.  The mean
of a periodic trajectory is no equilibrium: the poles describe the frozen loop's local dynamics
there, and a modulus a little above 1 says that, without learning, this operating point would
slowly drift away (the example on freezing a controller goes further).

What to see: the filtered measurement follows the reference within a few hundred ticks, the
step of load at tick 2000 (grey line) barely shows, and the action never reaches the
saturation.
"""

# %%
# Build the loop
# --------------
import control
import matplotlib.pyplot as plt
import numpy as np

import ideomotor_ctrl as ic
from ideomotor_ctrl.iosys import reference_input, saturation, step_signal

STEPS, CHUNK, DISTURBANCE_AT, DISTURBANCE, U_LIMIT = 3000, 500, 2000, 0.2, 3.0
DELAY = 2  # the sensor adds a tick: the delayed form (0 is Algorithm 2)

plant = ic.plants.make("rnn-oscillatory", seed=3)
ctrl = ic.IDRNN(seed=0, delay=DELAY)
sensor = control.ss(control.sample_system(control.tf([1.0], [1.0, 1.0]), 1.0))
actuator = saturation([-U_LIMIT], [U_LIMIT], name="actuator")
disturbance = step_signal([DISTURBANCE], at=DISTURBANCE_AT)
# an extra loop output: the filtered measurement the controller sees
loop = ic.closed_loop(plant, ctrl, sensor=sensor, actuator=actuator, disturbance=disturbance,
                      outlist=["sensor.y[0]"], outputs=["y[0]", "u[0]", "y_meas[0]"])
sizes = ", ".join(f"{k} {v.stop - v.start}" for k, v in loop.state_slices.items())
print(f"loop: inputs {loop.input_labels}, outputs {loop.output_labels}, "
      f"{loop.nstates} states ({sizes})")

# %%
# Learn inside ``input_output_response``
# --------------------------------------


def run_chunked(loop, T, R):
    """``input_output_response`` in chunks of CHUNK ticks; keeps only the outputs, and the
    states of the last chunk (the learning form stores every RLS matrix at every tick)."""
    x, outputs = loop.x0, []
    for start in range(0, len(T), CHUNK):
        stop = min(start + CHUNK, len(T))
        # one more tick than kept: its state is where the next chunk starts
        t = np.arange(start, stop + 1) * (T[1] - T[0])
        r = R[:, list(range(start, stop)) + [stop - 1]]
        resp = control.input_output_response(loop, t, r, X0=x)
        outputs.append(np.asarray(resp.outputs)[:, :-1])
        x, last_states = resp.states[:, -1], resp.states[:, :-1]
    return np.hstack(outputs), x, last_states


reference = ic.targets.sine(period=100)
T, R = reference_input(loop, reference, STEPS)  # r[k + preview] at tick k, fed to the loop
with ic.single_blas_thread():
    Y, x_end, states = run_chunked(loop, T, R)
y, u, y_meas = Y
r = reference_input(None, reference, STEPS)[1][0]  # r[k]: what y[k] should be


def mae(a, b, signal=y_meas):
    """Mean ``|signal - r|`` over ticks ``a`` to ``b``."""
    return float(np.mean(np.abs(signal[a:b] - r[a:b])))


mae_start = mae(0, 500)
before, after = mae(DISTURBANCE_AT - 500, DISTURBANCE_AT), mae(STEPS - 500, STEPS)
print(f"MAE |y_meas - r| (what the IDRNN controls): ticks 0-500 {mae_start:.4f}, "
      f"before the disturbance {before:.4f}, last 500 ticks (disturbance on) {after:.4f}")
print(f"MAE |y - r| of the plant's own output, last 500 ticks: "
      f"{mae(STEPS - 500, STEPS, y):.4f} (the filter's lag)")
print(f"largest |u| after the warm-up: {np.abs(u[600:]).max():.3f} (saturation at {U_LIMIT})")

# %%
# Freeze, linearise, look at the poles
# ------------------------------------
cs = loop.state_slices["controller"]
ctrl.state.copy_from(x_end[cs])
frozen_sys = ctrl.to_iosystem(form="frozen", name="frozen")
n_act = frozen_sys.nstates  # v_r, v_p, v_a: the first entries of the learning state too
assert frozen_sys.state_labels == ctrl.to_iosystem().state_labels[:n_act]
x_mean = states[cs][:n_act].mean(axis=1)
seen = float(R[0, -CHUNK:].mean())  # the reference it was fed
u_op = [float(y_meas[-CHUNK:].mean()), seen]
lin_ctrl = control.linearize(frozen_sys, x_mean, u_op)
p_ctrl = np.linalg.eigvals(lin_ctrl.A)

frozen_loop = ic.closed_loop(plant, ctrl, sensor=sensor, form="frozen")
x_loop = np.concatenate([states[loop.state_slices["plant"]].mean(axis=1), x_mean,
                         states[loop.state_slices["sensor"]].mean(axis=1)])
lin_loop = control.linearize(frozen_loop, x_loop, [seen])
p_loop = np.linalg.eigvals(lin_loop.A)
top = np.sort(np.abs(p_ctrl))[::-1][:5]
radius = np.abs(p_loop).max()
print(f"frozen controller: {len(p_ctrl)} poles, largest moduli {np.round(top, 4)}")
print(f"frozen closed loop: {len(p_loop)} poles, spectral radius {radius:.4f} "
      f"({'stable' if radius < 1 else 'unstable'} around the operating point)")

# %%
# Figure
# ------
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4), gridspec_kw={"width_ratios": [2, 1]})
ax1.plot(T, r, "k--", lw=1, label="reference r")
ax1.plot(T, y, lw=1, label="plant output y")
ax1.plot(T, y_meas, lw=0.8, label="filtered measurement y_meas")
ax1.plot(T, u, lw=0.6, alpha=0.6, label="action u")
ax1.axvline(DISTURBANCE_AT, color="grey", lw=0.8)
ax1.set(xlabel="time k (ticks)", ylabel="signal (a.u.)",
        title="IDRNN learning inside control.interconnect", ylim=(-3.2, 3.2))
ax1.legend(loc="upper right", fontsize=8)
circle = np.exp(1j * np.linspace(0, 2 * np.pi, 200))
ax2.plot(circle.real, circle.imag, "k", lw=0.6)
ax2.plot(p_ctrl.real, p_ctrl.imag, "x", ms=4, label="frozen controller")
ax2.plot(p_loop.real, p_loop.imag, "o", mfc="none", ms=4, label="frozen closed loop")
ax2.set(aspect="equal", title="poles (linearised at the mean)", xlabel="Re z (1)",
        ylabel="Im z (1)")
ax2.legend(fontsize=8)
fig.tight_layout()

# %%
# What the example says, checked: it learned, and kept control under the disturbance
assert before < 0.5 * mae_start and after < 0.5 * mae_start, (mae_start, before, after)
assert np.abs(u[600:]).max() < U_LIMIT
