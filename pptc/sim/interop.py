"""The PPTC closed loop as python-control input/output systems.

This module wraps a :class:`pptc.controller.PPTC` instance into
:class:`control.NonlinearIOSystem` objects so that the closed loop (plant (1) + law (24)-(26))
can be simulated, linearised, interconnected with other blocks or plotted with the tools of
the python-control package (``control``, version >= 0.10):

* :func:`closed_loop_iosys` -- the whole closed loop as one system with no inputs, states
  ``[x_1..x_n, Theta_hat_1..Theta_hat_n]`` and outputs ``[y, u]``;
* :func:`plant_iosys` and :func:`controller_iosys` -- the plant (input u, states and outputs x)
  and the controller (inputs x, states Theta_hat, output u) as separate blocks, which
  :func:`control.interconnect` joins into the same closed loop through their signal names::

      plant, ctrl = plant_iosys(controller.system), controller_iosys(controller)
      loop = control.interconnect([plant, ctrl], inplist=[], outlist=["x[0]", "u"],
                                  outputs=["y", "u"])

* :func:`simulate_iosys` -- the closed loop simulated by :func:`control.input_output_response`.

Every right-hand side is evaluated by the library's own ``controller.law(t, x, theta)`` and
``controller.system.rhs(x, u)``; nothing of the law is re-implemented here.

Limits: unlike :func:`pptc.simulate.simulate`, these systems have no restarts (at T, at the
ends of the constraint intervals or at the kinks of y_d, which the solver then crosses by
shrinking its steps) and no terminal boundary event. A trajectory that reaches a stretched
boundary makes the law's gain infinite: :func:`simulate_iosys` raises RuntimeError, quickly,
through the guards that :func:`pptc.simulate.simulate` has too: an evaluation budget
(``max_nfev``), stall detection (``stall_nfev`` evaluations without advancing), and a check,
whenever a trial state lies outside the bounds, of the furthest state reached (a margin below
``near_boundary``: the boundary is reached). A user function (f_i, g_i, y_d, a boundary) that
raises or returns NaN/inf raises RuntimeError naming it, in :func:`closed_loop_iosys`'s systems
as well. They are meant for runs that stay inside their constraints; use
:func:`pptc.simulate.simulate` for runs that may leave them.
"""
from __future__ import annotations

import math

import numpy as np

import control

from ..core.controller import PPTC
from ..core.functions import integer, real
from .simulate import METHODS, _culprit, _depends_on_state, _inside, default_tolerances, sample_grid, validate_x0
from ..core.systems import HighOrderSystem

__all__ = ["closed_loop_iosys", "plant_iosys", "controller_iosys", "simulate_iosys"]

# Right-hand side returned for a trial state outside the stretched bounds (where the law is
# undefined), the convention of pptc.simulate: a huge finite derivative makes the solvers reject
# the trial step and shorten it, where a NaN would poison their step-size control.
_OUTSIDE = 1e150


class IOSimulationError(RuntimeError):
    """Raised from inside the right-hand side of the closed loop; simulate_iosys re-raises it as
    RuntimeError with the run's context."""


class _Guard:
    """Evaluation budget, stall detection and the furthest state reached, for simulate_iosys."""

    def __init__(self, controller, max_nfev, stall_nfev, near_boundary):
        self.controller, self.max_nfev, self.stall_nfev, self.near = controller, max_nfev, stall_nfev, near_boundary
        self.nfev, self.n_best, self.t_best, self.x_best = 0, 0, -math.inf, None

    def count(self, t):
        self.nfev += 1
        if self.nfev > self.max_nfev:
            raise IOSimulationError(
                f"more than max_nfev = {self.max_nfev} right-hand-side evaluations (reached t = {self.t_best:.6g} s): "
                "a run that creeps toward a boundary or an extremely stiff one")
        if self.nfev - self.n_best > self.stall_nfev:
            raise IOSimulationError(
                f"the solver stalled near t = {self.t_best:.6g} s ({self.stall_nfev} evaluations without advancing)")

    def good(self, t, x):
        if t > self.t_best + 1e-9:
            self.t_best, self.n_best, self.x_best = t, self.nfev, [float(v) for v in x]

    def near_boundary(self):
        """A sentence when the furthest state reached lies within near_boundary of a stretched bound."""
        if self.x_best is None:
            return None
        with np.errstate(all="ignore"):
            try:
                hm = self.controller.margins(self.t_best, self.x_best)
            except Exception:
                return None
        i = int(np.argmin(hm))
        if hm[i] < self.near:
            name = "e_1" if i == 0 else f"x_{i + 1}"
            return (f"state {i + 1} ({name}) reached its stretched boundary near t = {self.t_best:.6g} s (mapping "
                    f"margin Hm_{i + 1} = {hm[i]:.3g} < near_boundary = {self.near:g})")
        return None


def _rare(controller, t, z, n, exc, guard):
    """The closed loop's right-hand side was not finite or raised: raise IOSimulationError when a
    user function is to blame or the boundary is reached; otherwise return (exc None) or re-raise exc."""
    x = [float(v) for v in z[:n]]
    with np.errstate(all="ignore"):
        found = _culprit(controller, float(t), x)
    if found is not None and (not _depends_on_state(found) or _inside(controller, float(t), x, math.inf)):
        raise IOSimulationError(found.sentence)
    if guard is not None:
        why = guard.near_boundary()
        if why:
            raise IOSimulationError(why)
    if exc is not None:
        raise exc


def _check_controller(controller):
    if not isinstance(controller, PPTC):
        raise TypeError(f"`controller` must be a pptc.controller.PPTC instance; got controller={controller!r}.")


def _check_name(name):
    if name is not None and not isinstance(name, str):
        raise TypeError(f"`name` must be a string or None; got name={name!r}.")


def _state_names(n):
    return [f"x[{i}]" for i in range(n)]


def _theta_names(n):
    return [f"theta_hat[{i}]" for i in range(n)]


def closed_loop_iosys(controller: PPTC, name: str | None = None) -> control.NonlinearIOSystem:
    """The closed loop of ``controller`` (plant + PPTC law) as one nonlinear I/O system.

    Parameters
    ----------
    controller : pptc.controller.PPTC
        The controller; its ``system``, ``constraints`` and ``reference`` define the loop.
    name : str, optional
        Name of the returned system (default ``"pptc_closed_loop"``).

    Returns
    -------
    control.NonlinearIOSystem
        Continuous-time system with no inputs, 2n states ``x[0..n-1]``, ``theta_hat[0..n-1]``
        (the plant state, then the adaptive estimates Theta_hat_i of (26)) and two outputs,
        ``y`` (= x_1) and ``u`` (the control (24)). Its initial state is
        ``np.concatenate([x0, controller.theta0])``.

    Raises
    ------
    TypeError
        If ``controller`` is not a :class:`~pptc.controller.PPTC` or ``name`` is not a string.

    Notes
    -----
    Where the law's control is not finite (a trial state on or beyond its stretched boundary)
    the right-hand side is a huge finite vector (1e150 in every entry), the convention of
    :func:`pptc.simulate.simulate`, so the solver rejects the trial step. There is no boundary
    event and no restart at the kinks: see the module docstring.
    """
    _check_controller(controller)
    _check_name(name)
    return _closed_loop(controller, name, None)


def _closed_loop(controller, name, guard):
    n = controller.n
    law, rhs = controller.law, controller.system.rhs

    def updfcn(t, z, u_in, params):
        if guard is not None:
            guard.count(t)
        x = z[:n]
        try:
            u, dth = law(t, x, z[n:])
        except OverflowError:
            _rare(controller, t, z, n, None, guard)
            return np.full(2 * n, _OUTSIDE)
        except Exception as exc:
            _rare(controller, t, z, n, exc, guard)
        if not math.isfinite(u):
            _rare(controller, t, z, n, None, guard)
            return np.full(2 * n, _OUTSIDE)
        try:
            d = rhs(x, u) + dth
            if all(map(math.isfinite, d)):
                if guard is not None:
                    guard.good(t, x)
                return np.array(d)
        except Exception as exc:
            _rare(controller, t, z, n, exc, guard)
        _rare(controller, t, z, n, None, guard)
        return np.full(2 * n, _OUTSIDE)

    def outfcn(t, z, u_in, params):
        try:
            u, _ = law(t, z[:n], z[n:])
        except OverflowError:
            u = math.nan
        except Exception as exc:
            _rare(controller, t, z, n, exc, None)
        return np.array([z[0], u])

    return control.nlsys(
        updfcn, outfcn, inputs=0, outputs=["y", "u"], states=_state_names(n) + _theta_names(n),
        name=name if name is not None else "pptc_closed_loop", dt=0,
    )


def plant_iosys(system: HighOrderSystem, name: str | None = None) -> control.NonlinearIOSystem:
    """The plant (1) as a nonlinear I/O system: input ``u``, states and outputs ``x[0..n-1]``.

    Parameters
    ----------
    system : pptc.systems.HighOrderSystem
        The plant; its right-hand side is ``system.rhs(x, u)``.
    name : str, optional
        Name of the returned system (default ``"pptc_plant"``).

    Returns
    -------
    control.NonlinearIOSystem
        Continuous-time system with one input ``u``, n states ``x[0..n-1]`` and the same n
        signals as outputs (full-state measurement, as the PPTC law needs).

    Raises
    ------
    TypeError
        If ``system`` is not a :class:`~pptc.systems.HighOrderSystem` or ``name`` is not a string.
    """
    if not isinstance(system, HighOrderSystem):
        raise TypeError(f"`system` must be a pptc.systems.HighOrderSystem; got system={system!r}.")
    _check_name(name)
    n = system.n
    rhs = system.rhs

    def updfcn(t, x, u, params):
        return np.array(rhs(x, float(u[0])))

    def outfcn(t, x, u, params):
        return np.array(x, dtype=float)

    names = _state_names(n)
    return control.nlsys(updfcn, outfcn, inputs=["u"], outputs=names, states=names,
                         name=name if name is not None else "pptc_plant", dt=0)


def controller_iosys(controller: PPTC, name: str | None = None) -> control.NonlinearIOSystem:
    """The PPTC law (24)-(26) as a nonlinear I/O system: inputs ``x``, states Theta_hat, output ``u``.

    Parameters
    ----------
    controller : pptc.controller.PPTC
        The controller; ``controller.law(t, x, theta)`` gives both the output u and the
        state derivative dTheta_hat/dt.
    name : str, optional
        Name of the returned system (default ``"pptc_controller"``).

    Returns
    -------
    control.NonlinearIOSystem
        Continuous-time system with n inputs ``x[0..n-1]`` (the measured plant state), n states
        ``theta_hat[0..n-1]`` and one output ``u`` with direct feedthrough from x. The signal
        names match :func:`plant_iosys`, so :func:`control.interconnect` connects the two
        blocks by name; the interconnection's states are then ordered as the list of systems.

    Raises
    ------
    TypeError
        If ``controller`` is not a :class:`~pptc.controller.PPTC` or ``name`` is not a string.
    """
    _check_controller(controller)
    _check_name(name)
    n = controller.n
    law = controller.law

    def updfcn(t, theta, x, params):
        return np.array(law(t, x, theta)[1])

    def outfcn(t, theta, x, params):
        return np.array([law(t, x, theta)[0]])

    return control.nlsys(updfcn, outfcn, inputs=_state_names(n), outputs=["u"], states=_theta_names(n),
                         name=name if name is not None else "pptc_controller", dt=0)


def simulate_iosys(controller: PPTC, x0, t_final: float, dt: float = 0.01, *, max_nfev: int = 200_000,
                   stall_nfev: int = 20_000, near_boundary: float = 1e-3, **solve_ivp_kwargs):
    """Simulate :func:`closed_loop_iosys` with :func:`control.input_output_response`.

    Parameters
    ----------
    controller : pptc.controller.PPTC
        The controller whose closed loop is simulated.
    x0 : array_like, shape (n,)
        Initial plant state; the estimates start at ``controller.theta0``.
    t_final : float
        Final time (s), positive and finite; the run covers [0, t_final].
    dt : float, optional
        Spacing of the output samples (s), default 0.01 (the samples are the grid of
        :func:`pptc.simulate.simulate`: :func:`pptc.simulate.sample_grid`).
    max_nfev : int, optional
        Budget of right-hand-side evaluations (default 200000, some seconds): beyond it the call
        raises RuntimeError. The runs of the paper need about 15000.
    stall_nfev : int, optional
        Evaluations without advancing in time after which the call raises (default 20000).
    near_boundary : float, optional
        Mapping margin Hm_i in (0, 1) below which the furthest state reached counts as on its
        boundary when a trial state lands outside the bounds (default 1e-3, as simulate).
    **solve_ivp_kwargs
        Passed to :func:`scipy.integrate.solve_ivp` through ``input_output_response``.
        ``method`` (default ``"LSODA"``, as :func:`pptc.simulate.simulate`; python-control's
        own default would be ``"RK45"``), ``rtol``, ``atol`` (default: simulate's, 1e-6 and 1e-8 times $PPTC_TOL_SCALE),
        ``max_step``, ``first_step``, ...; ``t_eval`` and ``events`` are not accepted.

    Returns
    -------
    t : ndarray, shape (N,)
        Sample times.
    y : ndarray, shape (2, N)
        Outputs: ``y[0]`` = x_1, ``y[1]`` = u.
    x : ndarray, shape (2n, N)
        States ``[x_1..x_n, Theta_hat_1..Theta_hat_n]``.

    Raises
    ------
    TypeError
        If ``controller`` is not a PPTC instance.
    ValueError
        If ``x0``, ``t_final``, ``dt`` or a solver keyword is invalid.
    RuntimeError
        If the solver fails, or returns a sample that is non-finite or on or outside a
        stretched bound (typically because the trajectory reached a stretched boundary: this
        closed loop has no boundary event; use :func:`pptc.simulate.simulate` then); if the
        evaluation budget is spent or the solver stalls; if a user function raises or returns
        NaN/inf (the message names it, with t and x).

    Notes
    -----
    Every returned sample is checked against the stretched bounds (``controller.margins``),
    because LSODA can step past a barrier and still report success; RK45, DOP853 and Radau
    stop with a step-size failure instead. Either way the call raises RuntimeError.
    """
    _check_controller(controller)
    n = controller.n
    x0 = validate_x0(x0, n)
    t_final, dt = real(t_final, "t_final"), real(dt, "dt")
    if not (math.isfinite(t_final) and t_final > 0):
        raise ValueError(f"`t_final` must be positive and finite; got t_final={t_final!r}.")
    if not (math.isfinite(dt) and 0 < dt <= t_final):
        raise ValueError(f"`dt` must be positive, finite and at most t_final={t_final!r}; got dt={dt!r}.")
    max_nfev, stall_nfev = integer(max_nfev, "max_nfev"), integer(stall_nfev, "stall_nfev")
    near_boundary = real(near_boundary, "near_boundary")
    if not (0 < near_boundary < 1):
        raise ValueError(f"`near_boundary` must lie in (0, 1); got near_boundary={near_boundary!r}.")
    for bad in ("t_eval", "events", "vectorized"):
        if bad in solve_ivp_kwargs:
            raise ValueError(f"`{bad}` cannot be passed to simulate_iosys; got {bad}={solve_ivp_kwargs[bad]!r}.")
    rtol0, atol0 = default_tolerances()  # simulate()'s, so that $PPTC_TOL_SCALE scales both paths
    kw = {"rtol": rtol0, "atol": atol0}
    kw.update(solve_ivp_kwargs)
    method = kw.pop("method", "LSODA")
    if not isinstance(method, str) or method not in METHODS:
        raise ValueError(f"`method` must be one of {', '.join(METHODS)}; got method={method!r}.")
    for k in ("rtol", "atol"):
        v = real(kw[k], k)
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"`{k}` must be positive and finite; got {k}={kw[k]!r}.")
    grid = sample_grid(float(t_final), dt)
    z0 = np.concatenate([x0, np.asarray(controller.theta0, dtype=float)])
    guard = _Guard(controller, max_nfev, stall_nfev, near_boundary)
    sys = _closed_loop(controller, "pptc_closed_loop", guard)
    with np.errstate(all="ignore"):
        try:
            resp = control.input_output_response(
                sys, timepts=grid, inputs=0.0, initial_state=z0, return_states=True,
                solve_ivp_method=method, solve_ivp_kwargs=kw, squeeze=False,
            )
        except IOSimulationError as exc:
            raise RuntimeError(
                f"simulate_iosys: {exc} (solver {method}, [0, {t_final!r}], {guard.nfev} evaluations); this closed loop "
                "has no boundary event: use pptc.simulate.simulate for a run that may leave its constraints or fail."
            ) from None
        except RuntimeError as exc:
            raise RuntimeError(
                f"simulate_iosys: the solver ({method}) failed on [0, {t_final!r}] ({exc}); this closed loop "
                "has no boundary event, so a run that reaches a stretched boundary fails here: use "
                "pptc.simulate.simulate for it."
            ) from exc
        except Exception as exc:  # an exception of the law itself at a wild trial state, say
            raise RuntimeError(
                f"simulate_iosys: the right-hand side raised {type(exc).__name__}: {exc} (solver {method}, "
                f"[0, {t_final!r}], furthest t = {guard.t_best:.6g} s); use pptc.simulate.simulate for this run."
            ) from exc
    t, y, x = np.asarray(resp.time), np.asarray(resp.outputs), np.asarray(resp.states)
    # A solver may step past a barrier and still report success (LSODA does): accept only
    # samples that are finite and strictly inside every stretched bound.
    bad = ~(np.all(np.isfinite(x), axis=0) & np.isfinite(y[1]))
    if not bad.any():
        bad = np.array([min(controller.margins(float(tk), x[:n, k])) <= 0.0 for k, tk in enumerate(t)])
    if bad.any():
        raise RuntimeError(
            f"simulate_iosys: the solver ({method}) returned a state outside the stretched bounds or non-finite "
            f"from t = {t[bad.argmax()]:.6g} s on [0, {t_final!r}]; this closed loop has no boundary event, so a "
            "run that reaches a stretched boundary fails here: use pptc.simulate.simulate for it."
        )
    return t, y, x
