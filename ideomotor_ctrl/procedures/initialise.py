"""The paper's initialisation of the IDRNN from any recorded controller (section "Short comparison
with the double reservoir architecture").

"The initialization procedure consists in recording both perceptions and actions [...] of
another control scheme (here I took the DRA) during a long time (here I took 3000 time steps).
Then a simple ESN procedure can be used to reproduce the recorded trajectories by learning the
appropriate feedback connections W_p and W_a."  Afterwards "I also reset the matrix P_a to
0.002 I_d at the end of the initialization to slow learning down to stay close to
initialization at first" and online learning (Algorithm 3) takes over.

:func:`initialise_from` does that with any controller of the package as the teacher (DRA, PID,
NMPC, another IDRNN):

1. run the teacher on the plant for ``ticks`` ticks (:func:`~ideomotor_ctrl.simulate.simulate`)
   and record the measurements ``y`` and the applied actions ``u``, normalised as the IDRNN sees
   them;
2. drive the IDRNN's own reservoir with them, teacher forcing equation (1):
   ``v_r[k] = (1 - l tau) v_r[k-1] + tau (W_rr s(v_r[k-1]) + W_rp y[k-1] + W_ra u[k-1])`` (the
   perception replaced by the recorded measurement it should reproduce, the action by the
   recorded one; zero before the first tick, as the IDRNN starts);
3. fit the read-outs by ridge regression on ``v_r[k]`` (after a washout): ``W_pr`` to ``y[k]``,
   ``W_ar`` to ``u[k]``, and for the delayed form ``W_fr`` to ``y[k + delta]``, the same
   targets and observations as the IDRNN's online rules (Algorithm 3 lines 14, 15, 19);
4. write them into the IDRNN's state with the reservoir activity, its history, its clock, and
   the RLS matrices from which online learning continues: ``P_a = p_a I`` (paper: 0.002 I);
   ``P_p`` and ``P_f`` the inverse of the regularised correlation matrix of the fit, so that
   perceptive learning continues from the batch solution as if RLS had run on the recording
   (ours: the paper does not say what it did with ``P_p`` and ``P_f``; ``p_data=False`` keeps
   ``eta I`` instead).

The fit weighs every sample alike (the usual ESN ridge regression), so the written read-out and
``P`` are what RLS without forgetting or regularisation would have reached from ``W = 0``,
``P_0 = I / ridge``.  ``forgetting=True`` weighs sample ``k`` of ``N`` by ``lambda^(N - 1 - k)``
(``lambda_p``, ``lambda_a``, ``lambda_f``) instead: exactly what RLS with ``mu = 0`` and that
forgetting factor would have reached from ``P_0 = lambda^N / ridge I`` (tested); with a small
``lambda`` (the IDRNN's default ``lambda_a = 0.9``) that fits only the last few ticks.

The IDRNN's reservoir never sees the reference: a read-out fitted to reproduce the teacher
cannot reproduce the teacher's reactions to the reference (the DRA's bursts at set-point steps,
say) once the loop is closed; only motor learning brings the reference in.  The paper saw the
same ("at the end of initialization the system had a behavior which was very different from
the DRA").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..controllers.idrnn.controller import IDRNN
from ..controllers.idrnn.steps import perception
from ..simulate import SimulationResult, simulate
from ..validation import check_int, check_plant, check_real


@dataclass
class Initialisation:
    """What :func:`initialise_from` returns.

    Attributes
    ----------
    controller : IDRNN
        The initialised IDRNN (the one passed in), ready to continue online.
    recording : SimulationResult
        The teacher's run (physical units), with the plant states.
    x_end : ndarray
        Plant state after the recording: where the IDRNN takes over (``simulate(..., x0=x_end)``
        with the reference from tick ``ticks`` on).
    fit_error : dict of str to float
        Root mean square residual of each fitted read-out on the recording (normalised units).
    """

    controller: object
    recording: SimulationResult
    x_end: np.ndarray
    fit_error: dict


def teacher_forced_states(idrnn, y: np.ndarray, u: np.ndarray, noise: float = 0.0,
                          seed=None) -> np.ndarray:
    """The IDRNN's reservoir states ``v_r[k]`` driven by recorded ``y`` and ``u`` (step 2).

    ``y`` and ``u`` are normalised, shapes ``(N, n_y)`` and ``(N, n_u)``; returns ``(N, n_r)``.
    ``noise > 0`` adds white noise of that std to the forced inputs (the usual ESN remedy for
    read-outs that feed back into their own reservoir: the fit then learns to correct small
    deviations instead of amplifying them).
    """
    res = idrnn.reservoir
    n = len(y)
    forced = np.hstack([y, u])
    if noise:
        forced = forced + np.random.default_rng(seed).normal(0.0, noise, forced.shape)
    V = np.empty((n, res.n_r))
    v = np.zeros(res.n_r)
    inputs = np.zeros(res.n_in)
    for k in range(n):
        res.step(v, inputs, out=v)
        V[k] = v
        inputs[...] = forced[k]
    return V


def ridge_fit(V: np.ndarray, targets: np.ndarray, ridge: float, lam: float = 1.0):
    """Weighted ridge regression ``W = T' D V (V' D V + ridge I)^-1``, ``D = diag(lam^(N-1-k))``.

    Returns ``(W, R)`` with ``R = V' D V + ridge I`` (whose inverse continues RLS).
    """
    w = lam ** np.arange(len(V) - 1, -1, -1.0)
    Vw = V * w[:, None]
    R = V.T @ Vw
    R.flat[:: R.shape[0] + 1] += ridge
    W = np.linalg.solve(R, Vw.T @ targets).T
    return W, R


def _spd_inverse(R: np.ndarray) -> np.ndarray:
    P = np.linalg.inv(R)
    return 0.5 * (P + P.T)


def initialise_from(teacher, plant, reference, idrnn, ticks: int = 3000, *, ridge: float = 1e-4,
                    washout: int = 100, p_a: float = 0.002, p_data: bool = True,
                    forcing_noise: float = 0.0, forgetting: bool = False, seed=None,
                    x0=None) -> Initialisation:
    """Initialise ``idrnn`` from ``ticks`` ticks of ``teacher`` controlling ``plant``.

    Parameters
    ----------
    teacher : controller
        Any controller (``step(y, r) -> u``, optional ``preview``), run as it is (not reset).
    plant : Plant
        The plant, with the scaling both controllers see.
    reference : Target, callable or array
        The teacher's reference, as :func:`~ideomotor_ctrl.simulate.simulate` takes it.
    idrnn : IDRNN
        A learning IDRNN with ``warmup <= ticks`` (it continues at tick ``ticks``); its
        signal counts must be the plant's.  Modified in place.
    ticks : int
        Length of the recording (paper: 3000).
    ridge : float
        Ridge parameter of the fits (``> 0``), on the unit-weight sum over the samples.
    washout : int
        First ticks left out of the fits (the reservoir forgetting its zero start).
    p_a : float
        ``P_a <- p_a I`` at the end (paper: 0.002).
    p_data : bool
        ``P_p`` (and ``P_f``) from the fit's correlation matrix (default); else ``eta I``.
    forcing_noise : float
        Std of the noise added to the forced inputs (:func:`teacher_forced_states`).
    forgetting : bool
        Weigh the samples like the online rules' forgetting factors (module docstring).
    seed : int, SeedSequence or Generator, optional
        Fixes that noise.
    x0 : array_like, optional
        Initial plant state (default ``plant.x0``).

    Returns
    -------
    Initialisation

    Raises
    ------
    ValueError
        When a parameter is out of range, the IDRNN cannot continue at tick ``ticks``, is not
        the paper's network (RLS, the action read from the reservoir alone), or the teacher's
        run did not finish.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> from ideomotor_ctrl.controllers.dra import DRA
    >>> from ideomotor_ctrl.controllers.idrnn.presets import PAPER_NETWORK
    >>> plant = ic.plants.make("heating-tank")
    >>> idrnn = ic.IDRNN(seed=1, delay=20, warmup=0, u_min=-1, u_max=1, **PAPER_NETWORK)
    >>> init = initialise_from(DRA.for_plant(plant, seed=0), plant,
    ...                        ic.targets.heating_tank_profile(), idrnn, ticks=400)
    >>> init.controller.tick, sorted(init.fit_error)
    (400, ['W_ar', 'W_fr', 'W_pr'])
    """
    ticks = check_int("ticks", ticks, low=1)
    washout = check_int("washout", washout, low=0)
    ridge = check_real("ridge", ridge, low=0.0, low_open=True)
    p_a = check_real("p_a", p_a, low=0.0, low_open=True)
    check_plant("plant", plant)
    if not callable(getattr(teacher, "step", None)):
        raise TypeError(f"teacher={teacher!r} has no step(y, r): the teacher is the controller "
                        "whose run the IDRNN is fitted to, such as ideomotor_ctrl.controllers."
                        "make('pid-relay', plant=plant)")
    if not isinstance(idrnn, IDRNN):
        raise TypeError(f"idrnn={idrnn!r} is a {type(idrnn).__name__}, not an IDRNN: the fit "
                        "initialises an ideomotor_ctrl.IDRNN (the teacher may be any "
                        "controller)")
    d = idrnn.delay
    if washout + d >= ticks:
        raise ValueError(f"ticks={ticks} leaves nothing to fit after washout={washout} and "
                         f"the IDRNN's delay={d}")
    if not idrnn.learn:
        raise ValueError("idrnn is a frozen form (learn=False): initialise a learning IDRNN")
    if (idrnn.motor_from_perception or idrnn.learning != "rls"
            or (idrnn.delay and (idrnn.future_from_perception or idrnn.future_moves))):
        raise ValueError(f"idrnn has motor_from_perception={idrnn.motor_from_perception}, "
                         f"future_from_perception={idrnn.future_from_perception}, "
                         f"future_moves={idrnn.future_moves}, "
                         f"learning={idrnn.learning!r}: the fit initialises the paper's network "
                         "(RLS, the action and the future read from the reservoir alone); make "
                         "it with motor_from_perception=False, future_from_perception=False, "
                         "future_moves=False, learning='rls'")
    if idrnn.warmup > ticks:
        raise ValueError(f"idrnn has warmup={idrnn.warmup} > ticks={ticks}: it would babble "
                         "after the initialisation; make it with warmup=0")
    if (idrnn.n_y, idrnn.n_u) != (plant.n_y, plant.n_u):
        raise ValueError(f"idrnn has n_y={idrnn.n_y}, n_u={idrnn.n_u}; plant {plant.name!r} "
                         f"has {plant.n_y} and {plant.n_u}")

    run = simulate(plant, teacher, reference, ticks, x0=x0, record_states=True)
    if not run.finished:
        raise ValueError(f"the teacher's run did not finish: {run.status} ({run.message})")
    y = plant.scaling.normalise_y(run.y)
    u = plant.scaling.normalise_u(run.u)
    forcing_noise = check_real("forcing_noise", forcing_noise, low=0.0)
    V = teacher_forced_states(idrnn, y, u, forcing_noise, seed)
    rows = slice(washout, ticks)
    c = idrnn.controlled
    fits = {"W_pr": (V[rows], y[rows], idrnn.lambda_p),
            "W_ar": (V[rows], u[rows], idrnn.lambda_a)}
    if d:
        fits["W_fr"] = (V[washout : ticks - d], y[washout + d :, c], idrnn.lambda_f)
    if not forgetting:
        fits = {name: (obs, target, 1.0) for name, (obs, target, _) in fits.items()}

    idrnn.reset()
    s = idrnn.state
    errors = {}
    for name, (obs, target, lam) in fits.items():
        W, R = ridge_fit(obs, target, ridge, lam)
        getattr(s, name)[...] = W
        errors[name] = float(np.sqrt(np.mean((obs @ W.T - target) ** 2)))
        P = {"W_pr": "P_p", "W_fr": "P_f"}.get(name)
        if P and p_data:
            getattr(s, P)[...] = _spd_inverse(R)
    s.P_a[...] = 0.0
    np.fill_diagonal(s.P_a, p_a)
    # Activity and clock as if the IDRNN had been running: Algorithm 3 lines 17 and 19 of the
    # last recorded tick, the action being the one actually applied.
    s.v_r[...] = V[-1]
    perception(np.dot(s.W_pr, V[-1]), y[-1], alpha=idrnn.alpha, out=s.v_p)
    s.v_a[...] = u[-1]
    if d:
        for k in range(ticks - d - 1, ticks):
            s.history[k % (d + 1)] = V[k]
    s.set("tick", ticks)
    x_end = plant.update(run.x[-1], run.u[-1])
    return Initialisation(controller=idrnn, recording=run, x_end=x_end, fit_error=errors)
