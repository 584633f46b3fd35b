"""
What line 8 sees at a long horizon, with and without future_moves
=================================================================

Where the plant answers late (a dead time, an inverse response, a slow lag), the IDRNN runs
Algorithm 3: line 8 aims the future read-out's prediction of ``y[k + delay]`` at the reference
shown ``delay`` ticks ahead.  That read-out, [15], is fit in closed loop, where the actions
after an activity are the controller's own answers to what the output did, and the loop has
always brought the output back to the set point.  So it learns to predict the set point, and
in a hold line 8 sees little of an error that lasts (``studies/control_tasks/future_read_out.md``).

So beyond a horizon of 10 ticks the default learns the read-out open loop (``future_moves``,
docs/learning-variants.rst): from the activity *and* the changes of the actions after it, and
line 8 predicts with the moves the reference drives (learned from the reference's changes) and
the others left out; in a long hold it also feeds back the model's error at the horizon, the
output disturbance of dynamic matrix control.  ``docs/idrnn-defaults.md`` says where it wins
and where it loses.

This page runs the default and the same IDRNN with ``future_moves=False`` (the paper's [15],
fit in closed loop) on the first-order plus dead time plant (docs/plants.rst), whose lag the
default reads as a horizon of 15 ticks, on set-point steps every 30 s, and draws, for each, the
error line 8 sees (the reference less its prediction of ``y[k + delay]``) beside the error that
came (the reference less ``y[k + delay]``).

What to see: in a hold the closed-loop read-out's line 8 sees no error (the dashed line flat at
zero) while the error that came drifts away from zero; the default's line 8 sees one (what the
action, held, would leave undone), answers it, and the error that came stays nearer zero.  The
printed means say the same over the holds of the second half, and the default's error over the
second half is lower.
"""

# %%
# The two controllers on the same steps
# -------------------------------------
import matplotlib.pyplot as plt
import numpy as np

import ideomotor_ctrl as ic

STEPS = 2000
reference = ic.targets.random_steps(duration=300, amplitude=1.0, seed=3)
runs, delays = {}, {}
for label, params in {"future_moves=False": {"future_moves": False}, "default": {}}.items():
    plant = ic.plants.make("fopdt", seed=11)
    ctrl = ic.controllers.make("idrnn", seed=12, plant=plant, **params)
    runs[label] = ic.simulate(plant, ctrl, reference, STEPS, record=["future"])
    delays[label] = ctrl.delay
    print(f"{label}: delay {ctrl.delay}, {runs[label].status}, mean |r - y| over the last "
          f"{STEPS // 2} ticks {runs[label].mae(last=STEPS // 2):.4f}")

# %%
# The error line 8 sees, and the error that came
# ----------------------------------------------
# ``run.signals["future"][k]`` is the prediction of ``y[k + delay]`` made at tick ``k``
# (``simulate`` gives it in the plant's units).  Line 8 sees the reference less that prediction;
# the error that came is the reference less ``y[k + delay]``.  Both are drawn at ``k + delay``,
# over three set-point steps of the second half.
seconds = np.arange(STEPS) * 0.1
fig, ax = plt.subplots(2, 1, figsize=(9, 6), sharex=True, sharey=True)
for a, (label, run) in zip(ax, runs.items(), strict=True):
    d = delays[label]
    r = run.r[:, 0]
    a.plot(seconds[d:], r[d:] - run.y[d:, 0], lw=1.0, label="error that came, r - y[k + d]")
    a.plot(seconds[d:], r[d:] - run.signals["future"][:-d, 0], "--", lw=1.0,
           label="error line 8 sees, r - its prediction")
    a.axhline(0.0, color="k", lw=0.5)
    a.set(ylabel="error (V)", title=f"{label} (d = {d})", xlim=(100, 200), ylim=(-0.3, 0.3))
    a.legend(loc="lower right", fontsize=7)
ax[-1].set(xlabel="time (s)")
fig.tight_layout()
plt.show()

# %%
# The same in the holds, averaged
# -------------------------------
# On the ticks more than ``2 delay`` after the last change of the reference, in the second
# half.  The closed-loop read-out's prediction is the loop's usual answer; the default's is the
# output with the action held (the reference does not move in a hold), so it shows what the
# held action would leave undone, which line 8 then corrects.
holds = {}
for label, run in runs.items():
    d = delays[label]
    r = run.r[:, 0]
    changed = np.r_[0, np.flatnonzero(np.diff(r)) + 1]
    since = np.arange(STEPS) - changed[np.searchsorted(changed, np.arange(STEPS), "right") - 1]
    ticks = np.arange(STEPS // 2, STEPS - d)
    ticks = ticks[since[ticks] > 2 * d]
    seen = np.abs(r[ticks + d] - run.signals["future"][ticks, 0]).mean()
    came = np.abs(r[ticks + d] - run.y[ticks + d, 0]).mean()
    holds[label] = seen, came
    print(f"{label}: in the holds, the mean error line 8 sees {seen:.4f}, the mean error that "
          f"came {came:.4f}")

# %%
# The page's claims, checked
# --------------------------
seen, came = holds["future_moves=False"]
assert seen < came  # the closed-loop read-out's line 8 sees less of the hold's error than came
assert runs["default"].mae(last=STEPS // 2) < runs["future_moves=False"].mae(last=STEPS // 2)
assert holds["default"][1] < came  # and the default's error in the holds is smaller
