"""The point-mass model's fixed-step integration over distance, compiled with numba.

The equation of motion is Martin et al. (1998)'s (``workbench.reduced.martin_pointmass``):

    m_eff dV/dt = E_c P / max(V, V_min) - R(V, x),
    R(V, x) = 1/2 rho (CdA + F_w) V_a |V_a| + Crr m g cos(atan G) + (0.091 + 0.0087 V)
              + m g sin(atan G),                       dx/dt = V cos(atan G).

Above ``FAST_SPEED`` the independent variable is the horizontal distance x, with one
classical Runge-Kutta (RK4) step per course sample (or per ``samples`` samples): gradient,
heading and so every course term are linear between samples, so the right-hand side is
smooth within a step (a step across a sample's kink loses RK4's order: on the Compton
half-pipe's virtual road a 10 m step over 5 m samples moved half-lap times by 0.1 %). With
E = 1/2 m_eff V^2 the work-energy balance gives dE/dx = (E_c P / V - R) / cos(atan G) and
dt/dx = 1 / (V cos(atan G)). For a power against time (constant or a trace) the drive's work
is E_c W(t), W(t) = integral of P from 0 to t, so the state is (t, Q) with Q = E - E_c W(t):

    dQ/dx = -R(V, x) / cos(atan G),    dt/dx = 1 / (V cos(atan G)),    E = Q + E_c W(t).

W is the exact integral of the linearly interpolated trace, continuous with a continuous
slope, so the trace's kink at every sample does not cost the step its order as P(t) itself
would. The trace's step to ``after`` at its end is a kink in W: the steps around it are taken
in time, one of them ending on it. For a power against distance (a profile) the state is
(t, E), the drive term E_c P(x) / V in dE/dx.

Below ``SLOW_SPEED`` (until the speed rises past ``FAST_SPEED`` again) 1/V makes distance a poor
variable: the state is (x, V) in time steps of ``SLOW_STEP_S`` by RK4, each ending on the
trace's next sample if that comes first (P is then linear within every step), with the drive
capped at E_c P / V_min (a step across V_min, the cap's kink, is redone in
``KINK_SUBSTEPS`` steps) and the stall rule of the adaptive reference (at rest with a net
force backwards, nothing moves). A rider at rest waits for the first moment of the trace at which
the power overcomes the resistance at rest, P >= V_min R(0, x) / E_c (found on the trace's
linear pieces, not by stepping); with a constant power or a profile, or a trace that never
gets there, the rider has stalled for good: the run ends at rest at ``max_time``.

The last step ends exactly on the course length (distance steps are cut to it; a time step
that passes it is interpolated linearly).
"""

from __future__ import annotations

import math

import numpy as np

from ..core.kernel_cache import njit

CONSTANT, TRACE, PROFILE = 0, 1, 2
"""Kinds of power input: a constant (W), a trace P(t), a profile P(x)."""
FINISHED, OUT_OF_TIME, STALLED = 0, 1, 2
"""How a run ended: at the course length, at ``max_time`` while moving, at rest for good."""
SLOW_SPEED = 2.0
"""Speed (m/s) below which the integration steps in time."""
FAST_SPEED = 3.0
"""Speed (m/s) above which it returns to distance steps."""
SLOW_STEP_S = 0.1
"""Time step (s) below ``SLOW_SPEED``."""
KINK_SUBSTEPS = 10
"""Steps into which a time step across V_min is cut."""


@njit(cache=True)
def _restart_time(xs, ys, after, t, need, i):
    """The first time >= t at which the trace's power reaches ``need`` W; -1 if never."""
    last = xs.size - 1
    if t < xs[last]:
        j = i
        while j > 0 and xs[j] > t:
            j -= 1
        while j < last:
            if xs[j + 1] > t:
                start = t if t > xs[j] else xs[j]
                p_start = ys[j] + (start - xs[j]) / (xs[j + 1] - xs[j]) * (ys[j + 1] - ys[j])
                if p_start >= need:
                    return start
                if ys[j + 1] >= need:
                    return xs[j] + (need - ys[j]) / (ys[j + 1] - ys[j]) * (xs[j + 1] - xs[j])
            j += 1
    if after >= need:
        return t if t > xs[last] else xs[last]
    return -1.0


@njit(cache=True)
def _grown(a, n):
    """``a`` copied into an array twice as long (its first n values kept)."""
    b = np.empty(2 * a.size)
    b[:n] = a[:n]
    return b


@njit(cache=True)
def integrate(gradient, heading, h, samples, rolling_weight, bearing, k_air, k_bearing,
              efficiency, m_eff, weight, v_min, wind_speed, wind_from, kind, value, xs, ys,
              after, start_speed, max_time, length):
    """Ride the course (``gradient`` and ``heading`` every ``h`` m, ``length`` m) from
    ``start_speed``; steps of ``samples`` course samples (module docstring).

    Rider: ``rolling_weight`` = Crr m g, ``bearing`` (N) and ``k_bearing`` (N s/m),
    ``k_air`` = 1/2 rho (CdA + F_w), ``efficiency`` E_c, ``m_eff`` = m + I/r^2,
    ``weight`` = m g; wind ``wind_speed`` (m/s) from ``wind_from`` (rad). Power: ``kind``
    with ``value`` (constant) or ``xs``, ``ys`` (time or distance, W) and ``after``.
    Returns (time, distance, speed, power, how it ended, distance where it stalled or -1).
    """
    n_course = gradient.size
    f0 = np.empty(n_course)
    secant = np.empty(n_course)
    hw = np.zeros(n_course)
    for j in range(n_course):
        g = gradient[j]
        secant[j] = math.sqrt(1.0 + g * g)
        f0[j] = (rolling_weight + weight * g) / secant[j] + bearing
    if wind_speed != 0.0:
        for j in range(n_course):
            hw[j] = wind_speed * math.sin(wind_from + heading[j])
    last_sample = xs.size - 1
    rate = np.zeros(xs.size)  # dP/dt or dP/dx of each piece
    cumulative = np.zeros(xs.size)  # W at each sample of a trace (trapezoids)
    for j in range(last_sample):
        rate[j] = (ys[j + 1] - ys[j]) / (xs[j + 1] - xs[j])
        cumulative[j + 1] = cumulative[j] + 0.5 * (ys[j] + ys[j + 1]) * (xs[j + 1] - xs[j])
    last_course = n_course - 1
    inverse_h = 1.0 / h

    # inner functions: numba inlines them into this loop (helpers taking the arrays as
    # arguments cost a reference count per array and call, more than the arithmetic)
    def piece(q, i):
        """The piece xs[i] <= q < xs[i + 1] of the samples (q within them), searched from
        index i."""
        while i + 1 < last_sample and xs[i + 1] <= q:
            i += 1
        while i > 0 and xs[i] > q:
            i -= 1
        return i

    def power_at(t, x, i, right=False):
        """P (W) at time t and distance x, as ``PowerTrace.function`` and
        ``PowerProfile.function`` (a trace holds ``after`` past its end); ``right``: the
        limit from the right, ``after`` at the trace's last sample itself, for the first
        stage of a step that starts there."""
        if kind == CONSTANT:
            return value, i
        q = t if kind == TRACE else x
        if q >= xs[last_sample]:
            past = q > xs[last_sample] or right
            return (after if kind == TRACE and past else ys[last_sample]), i
        if q < xs[0]:
            return ys[0], i
        i = piece(q, i)
        return ys[i] + (q - xs[i]) * rate[i], i

    def work_at(t, i):
        """W(t), the integral of P from 0 to t (J), of a constant or a trace: exact for the
        linear interpolation (cumulative trapezoids and the part of the current piece)."""
        if kind == CONSTANT:
            return value * t, i
        if t >= xs[last_sample]:
            return cumulative[last_sample] + after * (t - xs[last_sample]), i
        if t <= 0.0:
            return ys[0] * t, i
        i = piece(t, i)
        tau = t - xs[i]
        return cumulative[i] + tau * (ys[i] + 0.5 * rate[i] * tau), i

    def course_at(x):
        """Speed-independent resistance (N), headwind (m/s) and 1/cos(atan G) at distance
        x, linear between the samples (the last interval extended)."""
        u = x * inverse_h
        j = int(u)
        if j < 0:
            j, w = 0, 0.0
        elif j >= last_course:
            j, w = last_course - 1, 1.0
        else:
            w = u - j
        return (f0[j] + w * (f0[j + 1] - f0[j]), hw[j] + w * (hw[j + 1] - hw[j]),
                secant[j] + w * (secant[j + 1] - secant[j]))

    step = samples * h
    two_over_m = 2.0 / m_eff
    e_slow = 0.5 * m_eff * SLOW_SPEED * SLOW_SPEED
    e_floor = 0.25 * e_slow
    capacity = int(length / step) + 64
    out_t = np.empty(capacity)
    out_x = np.empty(capacity)
    out_v = np.empty(capacity)
    out_p = np.empty(capacity)
    i = 0
    t, x, v = 0.0, 0.0, start_speed
    p, i = power_at(t, x, i)
    out_t[0], out_x[0], out_v[0], out_p[0] = t, x, v, p
    n = 1
    ending = OUT_OF_TIME
    stall = -1.0
    timed = v < FAST_SPEED
    work = work_now = 0.0
    work_known = False  # work_now holds W(t) of a constant or trace
    bridged = False  # the trace's end (its step to ``after``) crossed in time steps
    while x < length and t < max_time and ending != STALLED:
        if n + 2 > out_t.size:  # a step writes at most two points
            out_t, out_x = _grown(out_t, n), _grown(out_x, n)
            out_v, out_p = _grown(out_v, n), _grown(out_p, n)
        while x < length and t < max_time and n + 2 <= out_t.size:
            if not timed:
                target = (math.floor(x / step + 1e-9) + 1.0) * step
                if target - x < 0.25 * step:
                    target += step
                if target > length or length - target < 1e-9 * step:
                    target = length
                dx = target - x
                if (kind == TRACE and not bridged and t < xs[last_sample]
                        and t + 2.0 * dx * course_at(x)[2] / v >= xs[last_sample]):
                    # the trace's step to ``after`` at its end would fall inside this
                    # step (a kink in W): cross it in time steps, which end on it
                    timed = True
                    continue
                # RK4 over distance on (t, y), y = Q = E - E_c W(t), or E for a profile
                e_start = 0.5 * m_eff * v * v
                if kind == PROFILE:
                    y = e_start
                else:
                    if not work_known:
                        work_now, i = work_at(t, i)
                    y = e_start - efficiency * work_now
                k_t = k_y = sum_t = sum_y = 0.0
                too_slow = False
                for stage in range(4):
                    frac = 0.0 if stage == 0 else (0.5 if stage < 3 else 1.0)
                    x_s, t_s, y_s = x + frac * dx, t + frac * dx * k_t, y + frac * dx * k_y
                    if stage == 0 or kind == PROFILE:
                        e = e_start if stage == 0 else y_s
                    else:
                        work, i = work_at(t_s, i)
                        e = y_s + efficiency * work
                    if e < e_floor:
                        too_slow = True
                        break
                    v_s = math.sqrt(two_over_m * e)
                    force, headwind, secant_slope = course_at(x_s)
                    air = v_s + headwind
                    k_y = -(k_air * air * abs(air) + force + k_bearing * v_s)
                    if kind == PROFILE:
                        p, i = power_at(t_s, x_s, i)
                        k_y += efficiency * p / v_s
                    k_y *= secant_slope
                    k_t = secant_slope / v_s
                    weight = 1.0 if stage == 0 or stage == 3 else 2.0
                    sum_t += weight * k_t
                    sum_y += weight * k_y
                t_new = t + dx * sum_t / 6.0
                e_new = y + dx * sum_y / 6.0
                if kind != PROFILE:
                    work, i = work_at(t_new, i)
                    e_new += efficiency * work
                if too_slow or e_new < e_slow:
                    timed = True  # too slow for a distance step: take it in time
                    work_known = False
                    continue
                v_new = math.sqrt(two_over_m * e_new)
                x_new = target
                work_now, work_known = work, True  # W at the step's end, the next's start
            else:
                work_known = False
                force, headwind, _ = course_at(x)
                p, i = power_at(t, x, i)
                need = v_min * (k_air * headwind * abs(headwind) + force) / efficiency
                if v <= 0.0 and p < need:
                    restart = _restart_time(xs, ys, after, t, need, i) if kind == TRACE else -1.0
                    if restart < 0.0 or restart >= max_time:
                        ending, stall = STALLED, x
                        t = max_time
                    elif restart > t:
                        t = restart
                    p, i = power_at(t, x, i)
                    out_t[n], out_x[n], out_v[n], out_p[n] = t, x, 0.0, p
                    n += 1
                    if ending == STALLED:
                        break
                dt = min(SLOW_STEP_S, max_time - t)
                t_end = t + dt
                if kind == TRACE and xs[0] <= t < xs[last_sample]:
                    # end the step on the trace's next sample: P is linear within it
                    i = piece(t, i)
                    if xs[i + 1] < t_end:
                        t_end = xs[i + 1]
                        dt = t_end - t
                # RK4 in time on (x, V); a step across V_min, where the drive's cap puts a
                # kink in dV/dt, is taken again in KINK_SUBSTEPS steps
                substeps = 1
                while True:
                    sub_dt = dt / substeps
                    x_new, v_new = x, v
                    for sub in range(substeps):
                        t_sub = t + sub * sub_dt
                        k_x = k_v = sum_x = sum_v = 0.0
                        for stage in range(4):
                            frac = 0.0 if stage == 0 else (0.5 if stage < 3 else 1.0)
                            t_s = t_sub + frac * sub_dt
                            x_s = x_new + frac * sub_dt * k_x
                            v_s = v_new + frac * sub_dt * k_v
                            force, headwind, secant_slope = course_at(x_s)
                            p, i = power_at(t_s, x_s, i, stage == 0)
                            air = v_s + headwind
                            net = (efficiency * p / (v_s if v_s > v_min else v_min)
                                   - k_air * air * abs(air) - force - k_bearing * v_s)
                            if v_s <= 0.0 and net < 0.0:
                                k_x = k_v = 0.0  # at rest, pushed backwards: stays at rest
                            else:
                                k_x, k_v = v_s / secant_slope, net / m_eff
                            weight = 1.0 if stage == 0 or stage == 3 else 2.0
                            sum_x += weight * k_x
                            sum_v += weight * k_v
                        x_new = max(x_new + sub_dt * sum_x / 6.0, x_new)
                        v_new = max(v_new + sub_dt * sum_v / 6.0, 0.0)
                    if substeps > 1 or (v - v_min) * (v_new - v_min) >= 0.0:
                        break
                    substeps = KINK_SUBSTEPS
                t_new = t_end
                if x_new >= length:
                    w = (length - x) / (x_new - x)
                    t_new = t + w * dt
                    v_new = v + w * (v_new - v)
                    x_new = length
                if kind == TRACE and not bridged and t_new > xs[last_sample]:
                    bridged = True
                    timed = v_new < SLOW_SPEED
                elif v_new > FAST_SPEED and v_new > v and (bridged or kind != TRACE
                                                            or t_new < xs[last_sample] - 2.0):
                    timed = False
            if t_new > max_time:
                work_known = False
                w = (max_time - t) / (t_new - t)
                x_new = x + w * (x_new - x)
                v_new = v + w * (v_new - v)
                t_new = max_time
            t, x, v = t_new, x_new, v_new
            p, i = power_at(t, x, i)
            out_t[n], out_x[n], out_v[n], out_p[n] = t, x, v, p
            n += 1
    if x >= length:
        ending = FINISHED
    return out_t[:n], out_x[:n], out_v[:n], out_p[:n], ending, stall
