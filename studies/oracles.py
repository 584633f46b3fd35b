"""What any controller could do with a draw: facts of the plant, not of a controller setting.

- :func:`oracle_inverse`: the exact inverse with the plant's full state, one tick ahead or,
  behind an input delay, the first tick the action reaches (a Smith predictor with the true
  model).  Where it fails within the action limit, no one-step inverse can track the draw.
- :func:`predictability`: how well the output can be predicted from its own input-output
  history by a random-feature ridge regression, the kind of predictor the IDRNN's read-outs
  are.
- :func:`dead_time_growth`: how much a state error grows over the dead time on the path that
  tracks the target; above 1, a prediction through the dead time must beat that growth.
- :func:`off_target_share`: how much of the exact inverse's action is not a sine at the
  target's period; a large share is motion of the plant's own that the action must cancel
  while the output, held on the target, does not show it.
- :func:`nepsac_error`: the error of NEPSAC with the plant itself as its model, within an
  action limit: a multi-step controller that knows everything.

``docs/history/diagnosis.md`` (made at commit 8594a4d) put them beside the IDRNN's runs.
Built on the package's public API only; run from the repository's root, e.g.
``python -c "from studies.oracles import oracle_inverse"``.

Examples
--------
>>> import ideomotor_ctrl as ic
>>> plant = ic.plants.make("rnn-converging", seed=3)
>>> _, _, error = oracle_inverse(plant, 300, u_limit=1e6)
>>> error < 1e-9
True
"""

from __future__ import annotations

import math

import numpy as np

from ideomotor_ctrl.controllers.base import declared_dead_time


def oracle_inverse(plant, steps: int, u_limit: float, *, noise: float = 0.0, seed=0,
                   ahead: int = 1):
    """The exact inverse with the plant's full state: ``u[k]`` makes ``y[k + ahead]`` equal
    ``r[k + ahead]`` (the paper's sine), clipped to ``+-u_limit``, plus optional white noise
    of std ``noise`` (to excite the plant for :func:`predictability`).

    With ``ahead = 1`` it is what the instantaneous IDRNN learns to be, with nothing to learn:
    where this fails, no one-step inverse can track the draw within the limits.  With an input
    delay ``d``, ``ahead = d + 1`` is the first output ``u[k]`` moves, the inputs already on
    their way are the plant's own (its state holds them), and later inputs are taken as 0
    (they reach the output after ``y[k + ahead]``): a Smith predictor with the true model.
    For plants whose update is affine in the action entering it (the random networks), the
    gain is the difference of the outputs with ``u[k] = 1`` and ``0``.

    Returns ``(y, u, error)``: the signals and the mean ``|y - r|`` over the last 100 ticks
    (``inf`` if the state left the floats).
    """
    Y, U, _, error = _oracle_path(plant, steps, u_limit, noise=noise, seed=seed, ahead=ahead)
    return Y, U, error


def _oracle_path(plant, steps, u_limit, *, noise=0.0, seed=0, ahead=1):
    """:func:`oracle_inverse`'s run, with its states: ``(y, u, x, error)``."""
    rng = np.random.default_rng(seed)
    r = np.sin(2 * np.pi * np.arange(steps + ahead) / 100)
    x, Y, U = plant.x0.copy(), np.empty(steps), np.empty(steps)
    X = np.empty((steps, x.size))
    one, zero = np.ones(1), np.zeros(1)

    def reached(u):  # y[k + ahead] with u[k] = u and the later inputs 0
        z = plant.update(x, u)
        for _ in range(ahead - 1):
            z = plant.update(z, zero)
        return plant.output(z)[0]

    for k in range(steps):
        X[k], Y[k] = x, plant.output(x)[0]
        y0 = reached(zero)
        gain = reached(one) - y0
        u = (r[k + ahead] - y0) / gain if gain else 0.0
        U[k] = min(max(u, -u_limit), u_limit) + noise * rng.normal()
        x = plant.update(x, U[k : k + 1])
        if not np.isfinite(x).all():
            return Y[:k], U[:k], X[:k], math.inf
    return Y, U, X, float(np.mean(np.abs(Y[-100:] - r[steps - 100 : steps])))


def dead_time_growth(plant, steps: int = 2000, u_limit: float = 10.0, *, tail: int = 500,
                     every: int = 5) -> float:
    """How much a state error grows while an action is on its way to the output, on the path
    that tracks the paper's sine: the 2-norm of the product of the state Jacobians over the
    dead time + 1 ticks, along the exact inverse's run through the dead time
    (:func:`oracle_inverse`, ``ahead`` = dead time + 1, ``|u| <= u_limit``), the median over
    its last ``tail`` ticks (every ``every``-th tick).

    A property of the draw and the target, not of a controller: above 1, an error in the
    prediction of the state grows before the action that corrects it can act, so a controller
    that predicts through the dead time from a learned model (the delayed IDRNN's future
    read-out) must be that much more accurate than the error it may leave.  For an
    :class:`~ideomotor_ctrl.plants.base.InputDelay` plant the Jacobian is that of its inner
    plant's state (the actions on their way are only shifted); central differences of
    ``plant.update``, so any plant will do.  ``inf`` if the exact inverse's run did not finish.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> shrinks = ic.plants.make("rnn-delayed", seed=1)  # an error shrinks 7-fold
    >>> round(dead_time_growth(shrinks, steps=400, tail=100), 2)
    0.13
    >>> round(dead_time_growth(ic.plants.make("rnn-delayed", seed=4), steps=400, tail=100), 1)
    1.4
    """
    span = declared_dead_time(plant) + 1
    n = getattr(plant, "inner", plant).n_x
    _, U, X, error = _oracle_path(plant, steps, u_limit, ahead=span)
    if not math.isfinite(error):
        return math.inf
    eye, h = np.eye(X.shape[1]), 1e-6

    def jacobian(k):  # d x_inner[k + 1] / d x_inner[k]
        u = U[k : k + 1]
        return np.column_stack([(plant.update(X[k] + h * e, u)[:n]
                                 - plant.update(X[k] - h * e, u)[:n]) / (2 * h)
                                for e in eye[:n]])

    first = steps - tail - span
    J = [jacobian(k) for k in range(first, steps - 1)]  # once each: the windows overlap
    growth = []
    for start in range(0, tail, every):
        P = np.eye(n)
        for Jk in J[start : start + span]:
            P = Jk @ P
        growth.append(np.linalg.norm(P, 2))
    return float(np.median(growth))


def off_target_share(plant, steps: int = 3000, u_limit: float = 10.0, *, tail: int = 1000,
                     period: int = 100) -> float:
    """The share of the exact inverse's action that is not a sine at the target's period: the
    variance of the action over the last ``tail`` ticks of :func:`oracle_inverse`'s run (one
    tick ahead, ``|u| <= u_limit``) left after a least-squares fit of a constant and a sine
    and cosine of period ``period`` (the paper's target), over its variance.

    A property of the draw and the target, not of a controller.  The exact inverse holds the
    output on the target, so what the plant does beyond it (its zero dynamics) shows in the
    action alone: near 0, tracking needs a sine like the target's; near 1, an action that
    cancels a motion of the plant's own, often at a period of its own, which the output does
    not show when tracking is exact.  A learner that sees the output must then infer that
    motion from its own past actions.  ``inf`` where the exact inverse itself misses the
    target by 0.01 or more within the limit (or its run did not finish): no action in the
    limit tracks the draw, whatever its shape.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> sine = ic.plants.make("rnn-oscillatory", seed=1)  # tracking needs a sine
    >>> float(off_target_share(sine)) < 1e-3
    True
    >>> round(off_target_share(ic.plants.make("rnn-oscillatory", seed=4)), 2)  # a motion of its own
    0.94
    """
    if tail > steps:
        raise ValueError(f"tail={tail} must be at most steps={steps}")
    _, U, error = oracle_inverse(plant, steps, u_limit)
    if not error < 0.01:
        return math.inf
    k = np.arange(steps - tail, steps)
    u = U[k]
    phase = 2 * np.pi * k / period
    A = np.column_stack([np.ones(tail), np.sin(phase), np.cos(phase)])
    rest = u - A @ np.linalg.lstsq(A, u, rcond=None)[0]
    total = float(np.var(u))
    return float(np.var(rest)) / total if total > 0.0 else 0.0


def predictability(y, u, *, lags: int = 6, features: int = 300, seed=0, ahead: int = 1,
                   u_lags: int | None = None) -> float:
    """How well ``y`` can be predicted from its own past: held-out mean absolute error of a
    ridge regression of ``y[k + ahead - 1]`` on the last ``lags`` values of ``y`` and
    ``u_lags`` (default ``lags``) of ``u`` before ``k`` and ``features`` random ``tanh``
    features of them (fitted on the first 60 %, judged on the rest).

    A property of the draw and its excitation, not of any controller: the IDRNN's perception
    is such a predictor (a random nonlinear expansion of the history, a linear read-out), and
    the delayed IDRNN's future read-out one with ``ahead = delay + 1``.
    """
    rng = np.random.default_rng(seed)
    u_lags = lags if u_lags is None else u_lags
    first = max(lags, u_lags)
    ks = range(first, len(y) - ahead + 1)
    X = np.array([np.r_[y[k - lags : k][::-1], u[k - u_lags : k][::-1]] for k in ks])
    X = np.hstack([X, np.tanh(X @ rng.normal(0.0, 0.5, (X.shape[1], features)))])
    target, n = y[first + ahead - 1 :], int(0.6 * len(ks))
    w = _ridge(X[:n], target[:n])
    return float(np.mean(np.abs(X[n:] @ w - target[n:])))


def hindsight_error(X, target) -> float:
    """The best a linear read-out of the features ``X`` (rows: ticks) could have done on
    ``target`` over the same ticks, knowing them: the in-sample mean absolute error of a
    ridge regression with a constant.

    Where even this is large, the signal was not predictable from those features on that
    stretch, whatever a learning rule does.

    Examples
    --------
    >>> t = np.arange(200.0)
    >>> bool(hindsight_error(np.c_[np.sin(t)], 2 * np.sin(t) + 1) < 1e-5)
    True
    """
    X = np.c_[np.ones(len(X)), X]
    return float(np.mean(np.abs(X @ _ridge(X, target) - target)))


def _ridge(A, b, lam: float = 1e-6):
    """The ridge regression weights of ``b`` on ``A`` with penalty ``lam``."""
    return np.linalg.solve(A.T @ A + lam * np.eye(A.shape[1]), A.T @ b)


def nepsac_error(plant, steps: int, u_limit: float | None, *, horizon: int = 30) -> tuple:
    """NEPSAC with ``plant`` as its model following the paper's sine known ahead
    (:meth:`~ideomotor_ctrl.controllers.nmpc.NEPSAC.for_tracking` with ``horizon`` and
    ``lam = 0.01``, as in ``reproduce random-networks``), with ``|u| <= u_limit`` (``None``:
    unconstrained).

    Returns ``(error, largest |u|)``: the mean ``|y - r|`` over the last 100 ticks (``inf``
    if the run did not finish) and the largest action it used.
    """
    from threadpoolctl import threadpool_limits

    from ideomotor_ctrl.controllers.nmpc import NEPSAC
    from ideomotor_ctrl.simulate import simulate
    from ideomotor_ctrl.targets import sine

    lo, hi = (None, None) if u_limit is None else (-u_limit, u_limit)
    ctrl = NEPSAC.for_tracking(plant, horizon=horizon, u_min=lo, u_max=hi)
    with threadpool_limits(limits=1):
        run = simulate(plant, ctrl, sine(period=100), steps)
    return run.mae(last=100), float(np.abs(run.u).max())


if __name__ == "__main__":
    from studies.command import library_help

    library_help(__doc__, "studies.oracles")
