"""W' balance: the anaerobic work capacity above critical power (Skiba's differential model).

Critical power CP (W) is the highest power a rider sustains in a quasi steady state; above it
the rider spends a finite capacity W' (J), and below it W' is recovered. Skiba, Fulford,
Clarke & Skiba (2015, Eur J Appl Physiol; the differential form of Skiba et al. 2012, Med Sci
Sports Exerc 44:1526) write the balance W'bal as

    dW'/dt = -(P - CP)                    for P > CP (spent at the excess power),
    dW'/dt = (CP - P) (W'0 - W') / W'0    for P <= CP (recovered, faster when more is spent
                                           and the power lower),

with W'bal = W'0 at the start. The rider is exhausted when W'bal reaches zero; a pacing plan
must keep it at or above zero. The recovery branch has the time constant W'0 / (CP - P): a
rider with W'0 = 20 kJ soft-pedalling 100 W under CP recovers 63 % of the deficit in 200 s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.errors import ModelError

DEFAULT_WPRIME_J = 20000.0
"""W' (J) assumed when none is given (``worth``'s pacing line): a round, assumed value for a
trained cyclist, not a measured one; give the rider's own with ``--wprime``."""


@dataclass(frozen=True)
class CriticalPower:
    """A rider's critical power ``cp`` (W) and anaerobic work capacity ``wprime`` (J)."""

    cp: float
    wprime: float

    def __post_init__(self) -> None:
        for name, value, low, high in (("cp", self.cp, 1.0, 2500.0),
                                       ("wprime", self.wprime, 0.0, 200000.0)):
            if not (isinstance(value, (int, float)) and math.isfinite(value)
                    and low <= value <= high):
                raise ModelError(f"must be a number within {low:g}..{high:g}", field=name,
                                 value=value)


def wprime_rate(power: ArrayLike, balance: ArrayLike, rider: CriticalPower
                ) -> NDArray[np.float64]:
    """dW'/dt (W) of Skiba's differential model (2015; module docstring) at ``power`` (W)
    and balance ``balance`` (J): -(P - CP) above CP, (CP - P)(W'0 - W')/W'0 below."""
    p = np.asarray(power, dtype=float)
    w = np.asarray(balance, dtype=float)
    if rider.wprime == 0.0:
        return np.where(p > rider.cp, rider.cp - p, 0.0)
    return np.where(p > rider.cp, rider.cp - p,
                    (rider.cp - p) * (rider.wprime - w) / rider.wprime)


def wprime_balance(time: ArrayLike, power: ArrayLike, rider: CriticalPower, *,
                   initial: float | None = None) -> NDArray[np.float64]:
    """W'bal (J) at each of ``time`` (s) for ``power`` (W) at those times (Skiba 2015),
    starting from ``initial`` (J; None: full, ``rider.wprime``), so that a live ride can
    carry the balance on from one interval to the next.

    Each interval is ridden at the mean of its two end powers P and integrated exactly:
    W'_{k+1} = W'_k - (P - CP) dt above CP, and
    W'0 - W'_{k+1} = (W'0 - W'_k) exp(-(CP - P) dt / W'0) below (the recovery ODE is linear
    in W'0 - W'). The balance is not clipped: a value below zero means the power asks more
    than the rider has.
    """
    t = np.asarray(time, dtype=float)
    p = np.asarray(power, dtype=float)
    if t.size != p.size or t.size < 1 or np.any(np.diff(t) < 0.0):
        raise ModelError("W' balance needs one power per time, at non-decreasing times",
                         field="power", value=int(p.size))
    mean_power = 0.5 * (p[1:] + p[:-1])
    dt = np.diff(t)
    out = np.empty(t.size)
    out[0] = balance = rider.wprime if initial is None else float(initial)
    cp, w0 = rider.cp, rider.wprime
    for k, (pk, dtk) in enumerate(zip(mean_power.tolist(), dt.tolist()), start=1):
        if pk > cp:
            balance -= (pk - cp) * dtk
        elif w0 > 0.0:
            balance = w0 - (w0 - balance) * math.exp(-(cp - pk) * dtk / w0)
        out[k] = balance
    return out
