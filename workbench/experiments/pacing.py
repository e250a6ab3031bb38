"""Minimum-time pacing over a course under W' balance: direct collocation, CasADi and IPOPT.

The problem, over horizontal distance s from 0 to the course length L:

    minimise  t(L)
    subject to, along s (the point-mass model of ``workbench.reduced.martin_pointmass``, Martin et al. 1998):
        dt/ds  = 1 / (V cos(atan G))
        dV/ds  = [E_c P / V - 1/2 rho (CdA + F_w) V_a |V_a| - Crr m g cos(atan G)
                  - (0.091 + 0.0087 V) - m g sin(atan G)] / ((m + I/r^2) V cos(atan G))
        dW'/ds = (dW'/dt) / (V cos(atan G))       (Skiba 2015, ``workbench.reduced.wprime``)
        t(0) = 0, V(0) = start speed, W'(0) = W'0,   W'(s) >= 0,
        0 <= P(s) <= Pmax(V),   V >= MIN_DRIVE_SPEED,

with V_a = V + headwind(s). Gradient G and headwind are the course's at each node, as
``pointmass.simulate`` interpolates them.

Transcription: trapezoidal collocation on a uniform grid of ``resolution_m`` (states V and
W' and power at the nodes; each interval's dynamics the mean of its end values), i.e. power
linear in distance between nodes, which is what ``pointmass.PowerProfile`` rides, so the
plan re-simulates forward on the same footing. The time is not a state: t(L) is the
trapezoid sum of dt/ds, and t at the nodes its running sum after the solve (the same
numbers as a collocated time state, 4000 fewer unknowns and constraints on 40 km). CasADi's
``Opti`` builds the problem from vector expressions (a 40 km course at 10 m is 4001 nodes,
16 004 unknowns) and IPOPT (with MUMPS, bundled in CasADi's wheels) solves it with exact
Hessians, the field's standard for direct collocation of such problems.

Long courses (over TWO_LEVEL_MIN_NODES nodes) are solved in two levels: first on a grid
COARSE_FACTOR times coarser (40 m), from the constant-power ride, to a loose tolerance; then
on the fine grid from that plan ridden forward (``_ridden_guess``), with a monotone barrier
started small (WARM_OPTIONS). On the Atkinson windy 40 km that is about 30 iterations on
1001 nodes and 20 on 4001, against 51 on 4001 from the constant-power ride: 40 % less CPU
(benchmarks/pace_speed.py, docs/pacing.md). The two ends are different local optima of the
same problem: 3536.548 s against 3536.540 s there. Not a gain everywhere: on the rolling
40 km of benchmarks/pacing_speed.py the fine level takes 29 iterations where a cold single
solve takes 23 (15 % more CPU, for a plan 0.13 s faster).

Skiba's two branches meet at P = CP with a kink in dW'/dt (slope -1 above, -(W'0 - W')/W'0
below); a Newton-type solver stalls on such a kink. So power is split into two controls,
P = CP + p_up - p_down with p_up, p_down >= 0, and

    dW'/dt = -p_up + p_down (W'0 - W') / W'0,

which is smooth. It equals Skiba's model when at most one of the two is positive
(complementarity). That is not imposed: the objective enforces it. Raising both by the same
amount leaves P unchanged and changes dW'/dt by -(1 - (W'0 - W')/W'0) = -W'/W'0 <= 0 per
watt, so any overlap wastes W' that could have bought speed somewhere; a minimum-time
solution spends all of W' usefully and has no overlap. Only where W' is empty does an
overlap cost nothing (it then gives Skiba's rate exactly), and a small penalty in the
objective picks the split without one there (``optimal_plan``). ``PacingPlan.overlap_w``
reports the largest overlap; the tests integrate Skiba's non-smooth model along the plan.

Pmax: a constant, and optionally a fall-off above the speed at which the top gear turns the
cranks at the optimal cadence (``PowerLimit``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.errors import ModelError
from ..course.course import Course
from ..reduced.martin_pointmass import (
    MIN_DRIVE_SPEED,
    PointMassResult,
    PowerProfile,
    RiderBike,
    SteadyWind,
    simulate,
)
from ..reduced.wprime import CriticalPower, wprime_balance

DEFAULT_RESOLUTION_M = 10.0
"""Collocation grid spacing along the course (m)."""
MAX_SPEED = 40.0
"""Upper bound on speed in the problem (m/s): a bound IPOPT needs, never reached."""
SMOOTHING_WEIGHT = 1e-3
"""Weight of the power-smoothing term, relative to the finish time (see ``optimal_plan``)."""
COMPLEMENTARITY_WEIGHT = 1e-2
"""Weight of the p_up p_down term, relative to the finish time (see ``optimal_plan``)."""
IPOPT_OPTIONS = {"print_level": 0, "sb": "yes", "max_iter": 3000, "tol": 1e-8,
                 "mu_strategy": "adaptive"}
"""IPOPT's settings: on a 20 km climb and descent the adaptive barrier update converges in
22 iterations, the monotone default in 80 (500 without the complementarity term: it shrank
the barrier parameter to 1e-9 far from the optimum and crawled)."""
TWO_LEVEL_MIN_NODES = 2000
"""Fine grids of more nodes than this (courses over 20 km at 10 m) are solved in two levels
(module docstring); shorter ones in one solve, which takes seconds there."""
COARSE_FACTOR = 4
"""The first level's spacing, in fine spacings (40 m at 10 m; 8 cost more CPU on the windy
40 km, 2.8 s against 2.3 s, measured once)."""
COARSE_OPTIONS = dict(IPOPT_OPTIONS, tol=1e-5)
"""The first level only seeds the second: a loose tolerance (a quarter less CPU on the windy
40 km than 1e-8, the same fine plan to 1 ms)."""
WARM_OPTIONS = dict(IPOPT_OPTIONS, mu_strategy="monotone", mu_init=1e-8,
                    warm_start_init_point="yes", bound_push=1e-8, bound_frac=1e-8)
"""The second level starts next to its optimum: a small monotone barrier, the start kept
off the bounds by 1e-8 only (the adaptive update, or mu_init 1e-6, took 40 iterations
there, about twice)."""
WARM_COMPLEMENTARITY_WEIGHT = 1.0
"""COMPLEMENTARITY_WEIGHT in the second level: at the small barrier the 1e-2 term left
overlaps of 3-6 W where W' is empty (harmless to the plan, as the term moves no optimum,
but over ``PacingPlan.overlap_w``'s 2 W); 1 clears them (0.55 W on the windy 40 km)."""
GUESS_RTOL = 1e-6
"""Relative tolerance of the forward ride that seeds the second level."""


@dataclass(frozen=True)
class PowerLimit:
    """The most power the rider can give, ``max_power`` (W), at any speed; with
    ``top_gear_speed`` (m/s, the speed at which the top gear turns the cranks at the optimal
    cadence) it falls above that speed as the maximal power-cadence relation does, a
    parabola through zero at zero and at twice the optimal cadence (the shape a linear
    force-velocity relation of the legs gives; assumed here for the sustainable maximum):

        Pmax(V) = max_power                              for V <= V_top,
        Pmax(V) = max_power max(0, 2 x - x^2), x = V / V_top   above (smooth at V_top).
    """

    max_power: float
    top_gear_speed: float | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.max_power) and 0.0 < self.max_power <= 3000.0):
            raise ModelError("must be within 0..3000 W", field="pmax", value=self.max_power)
        if self.top_gear_speed is not None and not (
                math.isfinite(self.top_gear_speed) and 2.0 <= self.top_gear_speed <= 40.0):
            raise ModelError("must be within 2..40 m/s", field="top_gear_speed",
                             value=self.top_gear_speed)

    def at(self, speed: ArrayLike) -> NDArray[np.float64]:
        """Pmax (W) at ``speed`` (m/s), the class docstring's relation."""
        v = np.asarray(speed, dtype=float)
        if self.top_gear_speed is None:
            return np.full_like(v, self.max_power)
        x = np.maximum(v / self.top_gear_speed, 1.0)
        return self.max_power * np.maximum(2.0 * x - x * x, 0.0)

    def symbolic(self, speed: ca.MX) -> ca.MX:
        """The same relation as a CasADi expression of the speed."""
        if self.top_gear_speed is None:
            return self.max_power + 0.0 * speed
        x = ca.fmax(speed / self.top_gear_speed, 1.0)
        return self.max_power * ca.fmax(2.0 * x - x * x, 0.0)


@dataclass(frozen=True, eq=False)
class PacingPlan:
    """An optimal plan: power (W), speed (m/s), time (s) and W' balance (J) at each node."""

    distance: NDArray[np.float64]
    gradient: NDArray[np.float64]
    """The course's gradient at the nodes (rise over run), as the optimiser saw it."""
    power: NDArray[np.float64]
    speed: NDArray[np.float64]
    time: NDArray[np.float64]
    wprime: NDArray[np.float64]
    overlap_w: float
    """Largest min(p_up, p_down) over the nodes (W): 0 when the split is complementary."""
    iterations: int
    """IPOPT's iterations, both levels' when the course was solved in two."""
    solve_seconds: float
    """Wall time of the solve (s): both levels, their set-up and the ride between them."""

    @property
    def time_s(self) -> float:
        """Finish time of the plan (s)."""
        return float(self.time[-1])


def course_nodes(course: Course, resolution_m: float) -> NDArray[np.float64]:
    """Uniform collocation nodes from 0 to the course length, ``resolution_m`` apart or less."""
    if not (math.isfinite(resolution_m) and 0.5 <= resolution_m <= 1000.0):
        raise ModelError("must be within 0.5..1000 m", field="resolution", value=resolution_m)
    count = max(int(math.ceil(course.length / resolution_m - 1e-9)), 2)
    return np.linspace(0.0, course.length, count + 1)


def optimal_plan(course: Course, rider: RiderBike, physiology: CriticalPower,
                 limit: PowerLimit, guess: PointMassResult, *, wind: SteadyWind | None = None,
                 start_speed: float = 8.0,
                 resolution_m: float = DEFAULT_RESOLUTION_M,
                 coarse_factor: int = COARSE_FACTOR) -> PacingPlan:
    """The minimum-time power plan over ``course`` (module docstring), from the ``guess``
    run's speed and time (a constant-power run of ``pointmass.simulate``); in two levels
    when the grid has over TWO_LEVEL_MIN_NODES nodes and ``coarse_factor`` > 1 (1: always
    one solve on the fine grid, the baseline of benchmarks/pace_speed.py).

    Two small terms join the finish time in the objective, both scaled per node:

    - SMOOTHING_WEIGHT times the mean squared change of P/CP from node to node. On a
      singular arc (de Jong et al. 2016), or riding at CP with W' empty, the time is flat in
      the power's detail and an unregularised collocation rings from node to node (+-150 W
      at alternate nodes on the undulating course); the term stops the ringing and
      lengthens the plan by a few 1e-6 of its time (0.001 s there).
    - COMPLEMENTARITY_WEIGHT times the mean of p_up p_down. Where W' is empty,
      (W'0 - W')/W'0 = 1 and the split is degenerate (any overlap gives the same dW'/dt as
      Skiba's model), a flat direction that slows IPOPT; the term picks the split with no
      overlap. It is zero at a complementary split, so it moves no optimum (the finish
      times with and without it agree to 1e-6), and it halved the iterations on 40 km.
    """
    if limit.max_power < physiology.cp:
        raise ModelError(f"must be at least the critical power ({physiology.cp:g} W)",
                         field="pmax", value=limit.max_power)
    wind = wind or SteadyWind()
    fine = course_nodes(course, resolution_m)
    time_ref = max(guess.time_s, 1.0)
    guess_power = float(np.clip(np.median(guess.power), 0.0, limit.max_power))
    guess_t = np.interp(fine, guess.distance, guess.time)
    start_guess = {
        "v": np.maximum(np.interp(fine, guess.distance, guess.speed), MIN_DRIVE_SPEED),
        "up": np.full(fine.size, max(guess_power - physiology.cp, 0.0) / physiology.cp),
        "down": np.full(fine.size, max(physiology.cp - guess_power, 0.0) / physiology.cp),
        "omega": (np.clip(1.0 - guess_t * max(guess_power - physiology.cp, 0.0)
                          / physiology.wprime, 0.0, 1.0) if physiology.wprime > 0.0
                  else np.zeros(fine.size)),
    }
    started = time.perf_counter()
    iterations = 0
    coarse_step = min(coarse_factor * resolution_m, 1000.0)
    if coarse_factor > 1 and fine.size > TWO_LEVEL_MIN_NODES:
        coarse = course_nodes(course, coarse_step)
        values, count = _solve(course, rider, physiology, limit, wind, start_speed, coarse,
                               {k: np.interp(coarse, fine, x) for k, x in start_guess.items()},
                               time_ref, COARSE_OPTIONS, COMPLEMENTARITY_WEIGHT)
        iterations += count
        start_guess = _ridden_guess(course, rider, physiology, wind, start_speed, coarse,
                                    values, fine)
        options, complementarity = WARM_OPTIONS, WARM_COMPLEMENTARITY_WEIGHT
    else:
        options, complementarity = IPOPT_OPTIONS, COMPLEMENTARITY_WEIGHT
    values, count = _solve(course, rider, physiology, limit, wind, start_speed, fine,
                           start_guess, time_ref, options, complementarity)
    iterations += count
    elapsed = time.perf_counter() - started
    cp, w0 = physiology.cp, physiology.wprime
    point = course.at(fine)
    per_metre = 1.0 / (values["v"] * np.cos(np.arctan(np.asarray(point.gradient))))
    h = np.diff(fine)
    elapsed_t = np.concatenate([[0.0], np.cumsum(0.5 * h * (per_metre[1:] + per_metre[:-1]))])
    up_w, down_w = cp * values["up"], cp * values["down"]
    return PacingPlan(
        distance=fine, gradient=np.asarray(point.gradient, dtype=float),
        power=np.clip(cp + up_w - down_w, 0.0, None), speed=values["v"], time=elapsed_t,
        wprime=w0 * values["omega"] if w0 > 0.0 else np.zeros(fine.size),
        overlap_w=float(np.max(np.minimum(up_w, down_w))),
        iterations=iterations, solve_seconds=elapsed)


def _ridden_guess(course: Course, rider: RiderBike, physiology: CriticalPower,
                  wind: SteadyWind, start_speed: float, coarse: NDArray[np.float64],
                  values: dict[str, NDArray[np.float64]],
                  fine: NDArray[np.float64]) -> dict[str, NDArray[np.float64]]:
    """A start for the fine grid from the coarse plan ``values``: its power (linear between
    the coarse nodes) ridden forward by the point-mass model, whose speed and Skiba W'
    balance at the fine nodes satisfy the fine grid's dynamics to its discretisation error.
    (Interpolating the coarse states instead leaves them off the fine dynamics where the
    wind or gradient jumps inside a coarse interval, and IPOPT spends iterations there.)"""
    cp = physiology.cp
    coarse_power = cp * (1.0 + values["up"] - values["down"])
    ridden = simulate(course, rider, PowerProfile(coarse, coarse_power), start_speed=start_speed,
                      wind=wind, rtol=GUESS_RTOL)
    power = np.interp(fine, coarse, coarse_power)
    if not ridden.finished:
        return {k: np.interp(fine, coarse, x) for k, x in values.items()}
    elapsed = np.interp(fine, ridden.distance, ridden.time)
    omega = (np.clip(wprime_balance(elapsed, power, physiology) / physiology.wprime, 0.0, 1.0)
             if physiology.wprime > 0.0 else np.zeros(fine.size))
    return {"v": np.maximum(np.interp(fine, ridden.distance, ridden.speed), MIN_DRIVE_SPEED),
            "up": np.maximum(power - cp, 0.0) / cp, "down": np.maximum(cp - power, 0.0) / cp,
            "omega": omega}


def _solve(course: Course, rider: RiderBike, physiology: CriticalPower, limit: PowerLimit,
           wind: SteadyWind, start_speed: float, s: NDArray[np.float64],
           initial: dict[str, NDArray[np.float64]], time_ref: float,
           options: dict,
           complementarity: float) -> tuple[dict[str, NDArray[np.float64]], int]:
    """One IPOPT solve of the transcription on the nodes ``s`` from ``initial`` (v, up, down,
    omega at the nodes): the values at the optimum and IPOPT's iterations."""
    n = s.size - 1
    h = float(s[1] - s[0])
    point = course.at(s)
    slope = np.arctan(np.asarray(point.gradient))
    cos_slope = ca.DM(np.cos(slope))
    weight = rider.mass * rider.g
    resist_0 = ca.DM(rider.crr * weight * np.cos(slope) + rider.bearing_force[0]
                     + weight * np.sin(slope))
    headwind = ca.DM(wind.headwind(point.heading))
    k_air = 0.5 * rider.rho * (rider.cda + rider.wheel_drag_area)
    cp, w0 = physiology.cp, physiology.wprime

    opti = ca.Opti()
    v = opti.variable(n + 1)
    up = opti.variable(n + 1)         # p_up / CP
    down = opti.variable(n + 1)       # p_down / CP
    power = cp * (1.0 + up - down)
    per_metre = 1.0 / (v * cos_slope)  # dt/ds
    force = (rider.drivetrain_efficiency * power / v
             - k_air * (v + headwind) * ca.fabs(v + headwind) - resist_0
             - rider.bearing_force[1] * v)
    dv_ds = force * per_metre / rider.effective_mass

    def trapezoid(state: ca.MX, rate: ca.MX) -> ca.MX:
        return state[1:] - state[:-1] - 0.5 * h * (rate[1:] + rate[:-1])

    opti.subject_to(trapezoid(v, dv_ds) == 0)
    opti.subject_to(v[0] == start_speed)
    opti.subject_to(opti.bounded(MIN_DRIVE_SPEED, v, MAX_SPEED))
    opti.subject_to(opti.bounded(0.0, down, 1.0))
    if w0 > 0.0:
        omega = opti.variable(n + 1)  # W' / W'0
        dw_ds = cp * (-up + down * (1.0 - omega)) * per_metre / w0
        opti.subject_to(trapezoid(omega, dw_ds) == 0)
        opti.subject_to(omega[0] == 1.0)
        opti.subject_to(opti.bounded(0.0, omega, 1.0))
        opti.subject_to(up >= 0)
        opti.set_initial(omega, initial["omega"])
    else:
        omega = ca.MX.zeros(n + 1)
        opti.subject_to(up == 0)
    if limit.top_gear_speed is None:
        opti.subject_to(up <= (limit.max_power - cp) / cp)
    else:
        opti.subject_to(power <= limit.symbolic(v))
    finish = h * (ca.sum1(per_metre) - 0.5 * (per_metre[0] + per_metre[-1]))  # trapezoid
    change = up[1:] - up[:-1] - down[1:] + down[:-1]
    opti.minimize(finish / time_ref + SMOOTHING_WEIGHT * ca.sumsqr(change) / n
                  + complementarity * ca.dot(up, down) / n)
    opti.set_initial(v, initial["v"])
    opti.set_initial(up, initial["up"])
    opti.set_initial(down, initial["down"])
    # MX kept (no "expand"): the expressions are whole vectors, cheap to evaluate as they are,
    # and expanding them to scalar SX cost 15 s on a 40 km course; bounds on single
    # variables go to IPOPT as bounds, not as constraints with slacks
    opti.solver("ipopt", {"expand": False, "detect_simple_bounds": True, "print_time": False},
                options)
    try:
        solution = opti.solve()
    except RuntimeError:
        status = opti.stats().get("return_status", "failed")
        raise ModelError(f"the optimiser found no plan ({status}): the course may be too steep"
                         " for this power at the lowest speed the model rides "
                         f"({MIN_DRIVE_SPEED:g} m/s), or the limits contradict",
                         field="pace", value=course.name) from None
    values = {"v": np.asarray(solution.value(v)).ravel(),
              "up": np.asarray(solution.value(up)).ravel(),
              "down": np.asarray(solution.value(down)).ravel(),
              "omega": (np.asarray(solution.value(omega)).ravel() if w0 > 0.0
                        else np.zeros(n + 1))}
    return values, int(opti.stats()["iter_count"])
