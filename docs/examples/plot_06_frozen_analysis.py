"""
Freezing a trained controller and analysing it with python-control
==================================================================

While it learns, the IDRNN is a nonlinear, time-varying system whose state holds its RLS
matrices: no linear tool applies.  Frozen (learning off: ``to_iosystem(form="frozen")``), it is
a fixed nonlinear system whose state is only the network's activity, 102 numbers here
(reservoir ``v_r``, perception ``v_p``, action ``v_a``), and python-control's tools apply.
The network here is the paper's, whose action reads the reservoir alone
(``motor_from_perception=False``; the package's default also reads the perception,
docs/learning-variants.rst), with Algorithm 1's line 1 all but off (``mu_a=1e-10``, the
default until ``mu_a = 1e-4`` was chosen to bound ``P_a``: docs/idrnn-defaults.md).  That
wound-up network is the case this page analyses; frozen with today's default, the same
network is stable on its own (run the page without ``mu_a`` to see it).

The steps:

1. train the IDRNN on ``rnn-oscillatory`` (docs/plants.rst section 1) along the paper's sine,
   then hold the reference at 0.5 for 1000 ticks, still learning, so the loop settles;
2. freeze it and check that the reached state is an equilibrium of the frozen closed loop
   (one tick of the loop's update moves it by almost nothing);
3. ``control.linearize`` the frozen controller and the plant there: the poles of each, and of
   the linearised closed loop;
4. margins.  The frozen controller has poles outside the unit circle, so the Bode margins of
   ``control.margin`` (which assume a stable open loop) do not say how robust the loop is; the
   closed-loop poles under a loop gain ``k`` do: the loop is stable for ``k`` between the two
   critical gains found below;
5. the linearisation checked: steps of load (added to the plant's input) of growing size,
   through the nonlinear frozen loop (``control.input_output_response``, less its run without
   load: the state reached is an equilibrium only to the drift of step 2) and through the
   linear one, each response divided by the step's size.

What to see: the frozen controller does not read the reference at all (its gain from ``r`` is
zero: in the IDRNN the reference enters only the motor *learning*, lines 8-9 of Algorithm 2,
so a frozen IDRNN keeps the behaviour it learned last); alone it is unstable; the frozen closed
loop is stable but close to the unit circle, and stays so only for a narrow range of loop gain;
it amplifies a load many times over (the printed largest change per unit of load), so the
linearisation holds only for the smallest load step, and at the largest the nonlinear frozen
loop leaves the equilibrium for good.  A
frozen IDRNN has no integral action and no reference: what keeps the learning one on target
is the learning.
"""

# %%
# Train, then hold the reference
# ------------------------------
import control
import matplotlib.pyplot as plt
import numpy as np

import ideomotor_ctrl as ic

TRAIN, HOLD, LEVEL = 3000, 1000, 0.5
LOADS = (1e-5, 1e-4, 1e-3)  # steps of load added to the plant's input
plant = ic.plants.make("rnn-oscillatory", seed=3)
ctrl = ic.IDRNN.for_plant(plant, seed=0, motor_from_perception=False,  # the paper's network,
                          integral_gain=0.0,  # without the default's integral action,
                          mu_a=1e-10)  # line 1 all but off: P_a winds up
reference = ic.targets.Target(
    lambda k: np.where(k < TRAIN, np.sin(2 * np.pi * k / 100), LEVEL), "sine, then 0.5")
run = ic.simulate(plant, ctrl, reference, steps=TRAIN + HOLD, record_states=True)
x_plant = plant.update(run.x[-1], run.u[-1])  # the plant's state after the last tick
y_eq, u_eq = float(plant.output(x_plant)[0]), float(run.u[-1, 0])
print(f"{run.status}; at the end of the hold y = {y_eq:.5f}, u = {u_eq:.5f}")

# %%
# Freeze: an equilibrium of the frozen loop
# -----------------------------------------
frozen = ctrl.to_iosystem(form="frozen", name="frozen")  # x0: the activity reached
loop = ic.closed_loop(plant, ctrl, form="frozen")
x_eq = np.concatenate([x_plant, frozen.x0])
moved = np.abs(loop.updfcn(0, x_eq, [LEVEL], loop.params) - x_eq).max()
print(f"frozen controller: {frozen.nstates} states {frozen.state_labels[:2]}..., inputs "
      f"{frozen.input_labels}; one tick of the frozen loop moves its state by {moved:.1e}")

# %%
# Linearise: poles of the controller, the plant and the loop
# ----------------------------------------------------------
C = control.linearize(frozen, frozen.x0, [y_eq, LEVEL])
P = control.linearize(plant.to_iosystem(name="plant"), x_plant, [u_eq])
CL = control.linearize(loop, x_eq, [LEVEL])
poles = {"frozen controller": np.linalg.eigvals(C.A), "plant": np.linalg.eigvals(P.A),
         "frozen closed loop": np.linalg.eigvals(CL.A)}
for label, p in poles.items():
    print(f"{label}: {len(p)} poles, {int(np.sum(np.abs(p) > 1))} outside the unit circle, "
          f"largest modulus {np.abs(p).max():.4f}")

# %%
# Margins, from the loop gain
# ---------------------------
# ``u = C_y y + C_r r``: with ``y = P u`` the loop, cut at the plant's input, is
# ``L = -C_y P`` in the negative-feedback convention of ``control.feedback``.
L = -C[0, 0] * P


def radius(k: float) -> float:
    """Spectral radius of the closed loop with loop gain ``k L``."""
    return float(np.abs(np.linalg.eigvals(control.feedback(k * L, 1).A)).max())


def critical_gain(low: float, high: float) -> float:
    """The gain between ``low`` and ``high`` where the loop's stability changes (bisection)."""
    stable_low = radius(low) < 1
    for _ in range(40):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if (radius(middle) < 1) == stable_low else (low, middle)
    return 0.5 * (low + high)


gains = np.linspace(0.0, 1.3, 131)
radii = np.array([radius(k) for k in gains])
k_low, k_high = critical_gain(0.0, 1.0), critical_gain(1.0, 1.3)
gm, pm, _, _ = control.margin(L)
print(f"stable for loop gains {k_low:.3f} < k < {k_high:.3f} (k = 1: spectral radius "
      f"{radius(1.0):.4f}); control.margin, not meaningful here: gm {gm:.3f}, pm {pm:.2f} deg")

# %%
# The linearisation checked on a small load step
# ----------------------------------------------
print(f"gain of the frozen controller from r: {np.abs(C.B[:, 1]).max():.1e} (B), "
      f"{np.abs(C.D[:, 1]).max():.1e} (D); from y: {np.abs(C.B[:, 0]).max():.3f} (B)")
loaded = ic.closed_loop(plant, ctrl, form="frozen", disturbance="input")  # inputs r[0], d[0]
N = 200
t = np.arange(N)
linear = control.forced_response(control.linearize(loaded, x_eq, [LEVEL, 0.0]), t,
                                 np.vstack([np.zeros(N), np.ones(N)]))
per_load_linear = np.asarray(linear.outputs)[0]  # output change per unit of load


def output_under(load: float) -> np.ndarray:
    """The frozen loop's output from the equilibrium under a constant load."""
    return np.asarray(control.input_output_response(
        loaded, t, np.vstack([np.full(N, LEVEL), np.full(N, load)]), X0=x_eq).outputs)[0]


# less the unloaded run: the reached state is an equilibrium only to the drift measured above
unloaded = output_under(0.0)
per_load = {load: (output_under(load) - unloaded) / load for load in LOADS}
gaps = {load: float(np.abs(v - per_load_linear).max() / np.abs(per_load_linear).max())
        for load, v in per_load.items()}
largest = np.abs(per_load_linear).max()
print(f"linearised loop: largest output change per unit of load {largest:.0f}")
for load, gap in gaps.items():
    print(f"load step {load:.0e}: largest |nonlinear - linear| / largest linear change {gap:.3f}")

# %%
# Figure
# ------
fig, ax = plt.subplots(1, 3, figsize=(13, 4))
circle = np.exp(1j * np.linspace(0, 2 * np.pi, 200))
ax[0].plot(circle.real, circle.imag, "k", lw=0.6)
for (label, p), marker in zip(poles.items(), ["x", "s", "o"], strict=True):
    ax[0].plot(p.real, p.imag, marker, mfc="none", ms=4, label=label)
ax[0].set(aspect="equal", xlabel="Re z (1)", ylabel="Im z (1)", title="poles at the equilibrium")
ax[0].legend(fontsize=7, loc="lower left")
ax[1].plot(gains, radii)
ax[1].axhline(1.0, color="k", lw=0.6)
for k in (k_low, k_high):
    ax[1].axvline(k, color="grey", lw=0.8, ls="--")
ax[1].set(xlabel="loop gain k (1), multiplying L = -C_y P",
          ylabel="closed-loop spectral radius (1)",
          title="stability against the loop gain")
ax[2].plot(t, per_load_linear, "k", lw=1.5, label="linearised loop")
for load, values in per_load.items():
    ax[2].plot(t, values, "--", lw=1, label=f"nonlinear, load {load:.0e}")
ax[2].set(xlabel="time after the load step (ticks)",
          ylabel="output change per unit of load (1)",
          title="load steps, frozen loop", ylim=(-3 * np.abs(per_load_linear).max(),
                                                   3 * np.abs(per_load_linear).max()))
ax[2].legend(fontsize=7)
fig.tight_layout()

# %%
# What the example says, checked
# ------------------------------
assert moved < 1e-5 and frozen.nstates == 102 and not C.B[:, 1].any(), moved
assert np.abs(poles["frozen controller"]).max() > 1 > np.abs(poles["frozen closed loop"]).max()
assert 0 < k_low < 1 < k_high
assert gaps[LOADS[0]] < 0.05 < gaps[LOADS[1]] < 1 < gaps[LOADS[2]], gaps
