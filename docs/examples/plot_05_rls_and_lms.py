"""
RLS against LMS: two ways to learn a read-out
=============================================

The IDRNN's perception learns a linear read-out ``W`` from the reservoir's activity to the
next measurement; the paper gives two rules for it (docs/concepts.rst):

- LMS, a gradient step on the last error, ``W <- W + rate (x - W s) s'``
  (:func:`ideomotor_ctrl.rls.lms_step`);
- recursive least squares, which keeps the inverse correlation matrix ``P`` of the activity
  and jumps to the least-squares solution of all the data seen so far, forgotten at the rate
  ``lambda`` (Algorithm 1, :func:`ideomotor_ctrl.rls.rls_step`).

The same task for both: a reservoir of 100 neurons (:class:`ideomotor_ctrl.reservoir.Reservoir`)
is driven by the action and the output of the random network ``rnn-converging``
(docs/plants.rst section 1) while a random, babbling action excites the plant, and each rule
learns online to predict the plant's next output from the reservoir's activity.  The batch
least-squares fit of the whole record is the floor no online rule can beat on these data.

The babbling is a controller written here, a class with ``reset()`` and ``step(y, r)``, which is
all :func:`ideomotor_ctrl.simulate` asks of a controller.

What to see: RLS comes within a factor of three of the floor; LMS, whose rate must stay below
``2 / |s|^2`` for the rule to be stable, follows the slow directions of the reservoir's badly
conditioned activity slowly, and ends several times above RLS at every rate tried.  The price
of RLS is ``P``: ``n_r^2`` numbers and ``O(n_r^2)`` operations a tick, against ``O(n_r)`` for
LMS.
"""

# %%
# Data: the plant excited by a babbling controller
# ------------------------------------------------
import matplotlib.pyplot as plt
import numpy as np

import ideomotor_ctrl as ic
from ideomotor_ctrl.reservoir import Reservoir
from ideomotor_ctrl.rls import lms_step, rls_step


class Babbling:
    """A controller that ignores ``y`` and ``r``: an AR(1) random action of std ``amplitude``."""

    def __init__(self, seed: int, amplitude: float = 1.0, coefficient: float = 0.9):
        self.seed, self.amplitude, self.coefficient = seed, amplitude, coefficient
        self.reset()

    def reset(self) -> None:
        self.rng, self.u = np.random.default_rng(self.seed), np.zeros(1)

    def step(self, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        noise = self.rng.normal(0.0, self.amplitude * np.sqrt(1 - self.coefficient ** 2), 1)
        self.u = self.coefficient * self.u + noise
        return self.u.copy()


STEPS = 3000
plant = ic.plants.make("rnn-converging", seed=1)
data = ic.simulate(plant, Babbling(seed=0, amplitude=0.05), 0.0, steps=STEPS)
y, u = data.y[:, 0], data.u[:, 0]

# the reservoir's activity s[k], driven by y[k - 1] and u[k - 1]: it must predict y[k]
reservoir = Reservoir.random(100, [1, 1], input_std=[0.3, 0.3], sigma=1.0, seed=1, tau=0.5)
v = np.zeros(reservoir.n_r)
S = np.empty((STEPS, reservoir.n_r))
for k in range(STEPS):
    S[k] = reservoir.activation(v)
    v = reservoir.step(v, np.array([y[k], u[k]]))
features, targets = S[1:], y[1:]  # s after seeing tick k - 1, and y[k]

# %%
# Learn online with each rule
# ---------------------------


def learn_online(rule) -> np.ndarray:
    """Prediction errors ``|y[k] - W s[k]|`` (before learning on tick k) of an online rule."""
    W, errors = np.zeros(reservoir.n_r), np.empty(len(targets))
    for k, (s, x) in enumerate(zip(features, targets, strict=True)):
        errors[k] = abs(x - W @ s)
        rule(W, x, s)
    return errors


P = np.eye(reservoir.n_r)
results = {"RLS, lambda = 0.999": learn_online(
    lambda W, x, s: rls_step(P, W, x, s, mu=0.0, lam=0.999))}
# LMS is stable for rate < 2 / |s|^2: the rates are fractions of 1 / (mean |s|^2)
energy = float(np.mean(np.sum(features ** 2, axis=1)))
print(f"mean |s|^2 = {energy:.1f}: LMS rates below {2 / energy:.3g} are stable on average")
for fraction in (0.1, 0.3, 1.0):
    rate = fraction / energy
    errors = learn_online(lambda W, x, s, rate=rate: lms_step(W, np.array([x]), s, rate=rate))
    results[f"LMS, rate = {fraction} / mean |s|^2"] = errors

fit, *_ = np.linalg.lstsq(features, targets, rcond=None)
floor = float(np.mean(np.abs(targets - features @ fit)))
final = {label: float(errors[-500:].mean()) for label, errors in results.items()}
print(f"batch least squares on all {len(targets)} ticks: mean |error| {floor:.2e}")
for label, value in final.items():
    print(f"{label}: mean |error| over the last 500 ticks {value:.2e}")

# %%
# Figure
# ------
width = 25
kernel = np.ones(width) / width
ticks = np.arange(1, STEPS)
fig, ax = plt.subplots(figsize=(8, 4))
for label, errors in results.items():
    ax.semilogy(ticks[width - 1:], np.convolve(errors, kernel, mode="valid"), lw=0.8,
                label=label)
ax.axhline(floor, color="k", ls="--", lw=0.8, label="batch least squares (floor)")
ax.set(xlabel="time k (ticks)", ylabel=f"prediction error |y - W s| (a.u., {width}-tick mean)",
       title="learning the perception of rnn-converging online")
ax.legend(fontsize=8)
fig.tight_layout()

# %%
# What the example says, checked
# ------------------------------
rls = final.pop("RLS, lambda = 0.999")
assert rls < 3 * floor, (rls, floor)
assert all(value > 3 * rls for value in final.values()), final
