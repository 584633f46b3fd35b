"""
Your own plant: a pendulum written as a python-control system
=============================================================

A damped pendulum ``theta'' = -g sin(theta) - c theta' + torque`` (angle in rad, ``g = 9.81``,
damping ``c = 0.5`` 1/s, torque per unit inertia in rad/s^2) is written as a continuous-time
``control.nlsys``, sampled at 50 ms by ``ic.plants.discretize`` (Runge-Kutta 4, the torque held
over the tick), and made a plant by ``ic.plants.from_iosystem`` with torque limits of +-20.

The pendulum is second order: a torque shows in the angle only a few ticks later, so the
instantaneous IDRNN (Algorithm 2) is the wrong tool, and the delayed one (Algorithm 3,
``delay=10``, fed the reference 10 ticks ahead) is used.  The run goes through ``ic.simulate``;
its first 600 ticks are recomputed through ``control.input_output_response`` of
``ic.closed_loop`` and agree to round-off: the two are one implementation.

What to see: the uncontrolled pendulum swings down to rest from its initial 0.3 rad; under the
delayed IDRNN it follows the 10 s sine of 0.5 rad after its warm-up.
"""

# %%
# The plant, from a plain python-control system
# ---------------------------------------------
import control
import matplotlib.pyplot as plt
import numpy as np

import ideomotor_ctrl as ic
from ideomotor_ctrl.iosys import reference_input

G, DAMPING, DT = 9.81, 0.5, 0.05


def pendulum(t, x, u, params):
    """Continuous-time dynamics: state (theta, omega), input torque."""
    return [x[1], -G * np.sin(x[0]) - DAMPING * x[1] + u[0]]


ct = control.nlsys(pendulum, lambda t, x, u, params: x[:1], states=["theta", "omega"],
                   inputs=["torque"], outputs=["theta"], name="pendulum")
plant = ic.plants.from_iosystem(ic.plants.discretize(ct, DT, substeps=2),
                                u_min=-20, u_max=20, x0=[0.3, 0.0])

# %%
# The delayed IDRNN, and no control
# ---------------------------------
reference = ic.targets.sine(period=200, amplitude=0.5)  # 10 s period
run = ic.simulate(plant, ic.IDRNN(seed=0, delay=10), reference, steps=3000)
free = ic.simulate(plant, ic.IDRNN(seed=0, warmup=3000, babble_amplitude=0.0), reference,
                   steps=3000)
print(f"{plant.name}: dt={plant.dt}, inputs {plant.input_names}, status {run.status}")
print(f"MAE |theta - r| over the last 500 ticks: IDRNN(delay=10) {run.mae(last=500):.4f} "
      f"rad, no control {free.mae(last=500):.4f} rad")

# %%
# The same loop through python-control
# ------------------------------------
loop = ic.closed_loop(plant, ic.IDRNN(seed=0, delay=10))
T, R = reference_input(loop, reference, 600)
with ic.single_blas_thread():
    resp = control.input_output_response(loop, T, R, X0=loop.x0)
gap = float(np.abs(np.asarray(resp.outputs)[0] - run.y[:600, 0]).max())
print(f"closed_loop + input_output_response vs simulate, 600 ticks: max |dy| = {gap:.1e}")

# %%
# Figure
# ------
t = np.arange(len(run.y)) * DT
fig, ax = plt.subplots(2, 1, figsize=(8, 4.5), sharex=True)
ax[0].plot(t, run.r[:, 0], "k--", lw=1, label="reference r")
ax[0].plot(t, run.y[:, 0], lw=1, label="theta (IDRNN)")
ax[0].plot(t, free.y[:, 0], lw=0.8, alpha=0.6, label="theta (no control)")
ax[0].set(ylabel="angle theta (rad)", ylim=(-1.5, 1.5), title="user pendulum, delayed IDRNN")
ax[0].legend(loc="upper right", fontsize=8)
ax[1].plot(t, run.u[:, 0], lw=0.8)
ax[1].set(xlabel="time (s)", ylabel="torque (rad/s^2)")
fig.tight_layout()

# %%
# What the example says, checked
# ------------------------------
assert run.mae(last=500) < 0.05 * free.mae(last=500) and gap < 1e-10, (run.mae(last=500), gap)
