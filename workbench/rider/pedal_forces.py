"""Pedal forces against crank angle and power: a 2D lookup table (paper §4.2).

The paper drove its pedals with vertical and horizontal forces from a 2D table of crank angle
and power, measured in its authors' laboratory at 130, 200, 270, 340 and 410 W (Bailey, Nesi,
Passfield & Carter 2006), extrapolated to 700 W by cubic spline, the left pedal half a turn
behind the right. Those measurements are not published as numbers, so this table is built with
the shape of published pedal-force profiles (Hull & Davis 1981; Kautz et al. 1991):

- vertical (downward) force: the leg's weight W all round plus a smooth push
  D sin^2(theta - 10 deg) over crank 10-190 deg, peaking at 100 deg, where effective force
  is greatest (60-90 deg in isometric efforts, Onasch & Herzog 2024);
- horizontal force H cos(theta - 30 deg): forward over the top, pulled back through the
  bottom, H = 0.25 D;
- the upstroke's share of the work (leg weight against a small pull) set so the downstroke
  does 98.6 % of the work at 130 W and 96.3 % at 410 W (Kautz et al. 1991, low and race load),
  linear in power between;
- D sized so each tabled row gives its power at ``TABLE_CADENCE_RPM`` with
  ``TABLE_CRANK_LENGTH_M`` cranks.

Crank torque of one pedal (world axes, x forward, z up; torque about the left-pointing y axis,
positive driving): with the pedal at r = L (sin theta, cos theta) from the bottom bracket and
force (Fx, Fz) on it, tau = r_z Fx - r_x Fz = L (cos theta Fx - sin theta Fz).

Normalisation (so the mean power holds at any cadence and crank length): mean power over a
revolution is (1/T) integral tau dtheta = omega_mean tau_bar, with tau_bar the crank-angle
average of the torque. ``PedalForces.at`` scales the tabled forces at power P by
P / (omega_mean tau_bar(P)), tau_bar computed exactly from the table's first Fourier harmonics.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicSpline

from ..core.checks import check_finite
from ..core.errors import ModelError

TABLE_POWERS_W: tuple[float, ...] = (130.0, 200.0, 270.0, 340.0, 410.0)
"""Powers of the tabled rows (paper §4.2)."""

MAX_POWER_W = 700.0
"""Upper limit of the cubic-spline extrapolation (paper §4.2)."""

TABLE_CADENCE_RPM = 90.0
"""Cadence at which the rows deliver their power (the table's reference)."""

TABLE_CRANK_LENGTH_M = 0.1725
"""Crank length at which the rows deliver their power."""

TABLE_CRANK_DEG: NDArray[np.float64] = np.arange(0.0, 360.0, 10.0)
"""Crank angles of the table, deg from top dead centre (right crank up)."""


def _downstroke_share(power: float) -> float:
    """Kautz et al. (1991): 98.6 % of the work in the downstroke at low load (taken as 130 W)
    and 96.3 % at race load (taken as 410 W), linear between."""
    return 0.986 + (0.963 - 0.986) * (power - 130.0) / (410.0 - 130.0)


def _row(power: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(vertical, horizontal) force on the right pedal (N, world z up and x forward) at the
    table angles for one tabled power (module docstring)."""
    theta = np.radians(TABLE_CRANK_DEG)
    fine = np.radians(np.arange(0.0, 360.0, 0.01))
    push = lambda t: np.where((t >= np.radians(10.0)) & (t <= np.radians(190.0)),
                              np.sin(t - np.radians(10.0)) ** 2, 0.0)
    pull = lambda t: 0.25 * np.cos(t - np.radians(30.0))

    def torque(t: NDArray[np.float64], weight: float) -> NDArray[np.float64]:
        return np.cos(t) * pull(t) + np.sin(t) * (push(t) + weight)  # per unit D and L

    # Leg weight (per unit D) giving the Kautz downstroke share, by bisection.
    low, high = 0.0, 1.0
    down = fine < math.pi
    for _ in range(60):
        weight = 0.5 * (low + high)
        work = torque(fine, weight)
        share = work[down].sum() / work.sum()
        low, high = (weight, high) if share < _downstroke_share(power) else (low, weight)
    mean_torque_per_d = TABLE_CRANK_LENGTH_M * torque(fine, weight).mean()
    omega = TABLE_CADENCE_RPM * 2.0 * math.pi / 60.0
    d = power / omega / 2.0 / mean_torque_per_d
    vertical = -d * (push(theta) + weight)
    horizontal = d * pull(theta)
    return np.round(vertical, 1), np.round(horizontal, 1)


@functools.cache
def pedal_table() -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(vertical, horizontal) force on the right pedal, N: vertical in world z up (pushing
    down is negative), horizontal in world x forward; rows at ``TABLE_POWERS_W``, columns at
    ``TABLE_CRANK_DEG``. Built on first use (about a second of bisection), then kept."""
    rows = [_row(p) for p in TABLE_POWERS_W]
    vertical = np.array([v for v, _ in rows])
    horizontal = np.array([h for _, h in rows])
    vertical.setflags(write=False)
    horizontal.setflags(write=False)
    return vertical, horizontal


def __getattr__(name: str) -> NDArray[np.float64]:
    """``TABLE_VERTICAL_N`` and ``TABLE_HORIZONTAL_N``: the two halves of ``pedal_table()``,
    computed when first asked for (PEP 562), not at import."""
    if name == "TABLE_VERTICAL_N":
        return pedal_table()[0]
    if name == "TABLE_HORIZONTAL_N":
        return pedal_table()[1]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@dataclass(frozen=True)
class PedalLoad:
    """Forces on the two pedals (N, world x and z) and the crank torque they make (N m)."""

    right: NDArray[np.float64]
    left: NDArray[np.float64]
    torque: float


class PedalForces:
    """The 2D table as a function of crank angle and power.

    Along the angle axis the table is interpolated trigonometrically (its discrete Fourier
    series, exact at the nodes and periodic); along the power axis by a natural cubic spline
    through the five rows, which also extrapolates to 700 W (paper §4.2).
    """

    def __init__(self, vertical: NDArray[np.float64] | None = None,
                 horizontal: NDArray[np.float64] | None = None,
                 powers: tuple[float, ...] = TABLE_POWERS_W) -> None:
        if vertical is None or horizontal is None:
            table_vertical, table_horizontal = pedal_table()
            vertical = table_vertical if vertical is None else vertical
            horizontal = table_horizontal if horizontal is None else horizontal
        count = vertical.shape[1]
        self._harmonics = np.arange(count // 2 + 1)
        spectrum_z = np.fft.rfft(vertical, axis=1) / count
        spectrum_x = np.fft.rfft(horizontal, axis=1) / count
        weights = np.where((self._harmonics == 0) | (2 * self._harmonics == count), 1.0, 2.0)
        # F(theta) = sum_k a_k cos(k theta) + b_k sin(k theta), per row.
        coefficients = np.concatenate([weights * spectrum_z.real, -weights * spectrum_z.imag,
                                       weights * spectrum_x.real, -weights * spectrum_x.imag],
                                      axis=1)
        self._spline = CubicSpline(np.asarray(powers), coefficients, axis=0,
                                   bc_type="natural", extrapolate=True)
        self._n = len(self._harmonics)
        self._alternating = (-1.0) ** self._harmonics
        self._cached_power: float | None = None
        self._cached = np.zeros(0)

    def coefficients(self, power: float) -> NDArray[np.float64]:
        """The Fourier coefficients at a tabled power (W): (a_z, b_z, a_x, b_x), each over
        the harmonics k = 0..n-1, with F(theta) = sum_k a_k cos(k theta) + b_k sin(k theta)
        for the right pedal (cached for the last power; do not modify)."""
        if power != self._cached_power:
            self._cached_power, self._cached = power, self._spline(power)
        return self._cached

    def tabled(self, crank_angle: float, power: float) -> tuple[NDArray[np.float64],
                                                                 NDArray[np.float64]]:
        """Un-normalised (Fx, Fz) on the right and left pedal from the table (N). The left
        pedal is half a turn later: harmonic k changes sign by (-1)^k."""
        c = self.coefficients(power)
        n = self._n
        phase = np.exp(1j * crank_angle * self._harmonics)
        cos_k, sin_k = phase.real, phase.imag
        cos_left, sin_left = cos_k * self._alternating, sin_k * self._alternating
        right = np.array([c[2 * n:3 * n] @ cos_k + c[3 * n:] @ sin_k,
                          c[:n] @ cos_k + c[n:2 * n] @ sin_k])
        left = np.array([c[2 * n:3 * n] @ cos_left + c[3 * n:] @ sin_left,
                         c[:n] @ cos_left + c[n:2 * n] @ sin_left])
        return right, left

    def mean_tabled_torque(self, power: float, crank_length: float) -> float:
        """Crank-angle average of the tabled torque of both pedals (N m): per pedal
        L (mean(cos theta Fx) - mean(sin theta Fz)) = L (a1x - b1z) / 2."""
        c = self.coefficients(power)
        n = self._n
        a1x, b1z = c[2 * n + 1], c[n + 1]
        return 2.0 * crank_length * 0.5 * (a1x - b1z)

    def at(self, crank_angle: float, power: float, mean_cadence_rad_s: float,
           crank_length: float) -> PedalLoad:
        """Pedal forces at a crank angle (rad, right crank up = 0) for a requested power (W)
        at a mean crank rate (rad/s), normalised so the revolution's mean power is ``power``
        (module docstring). Raises ModelError for power outside 0-700 W or a non-positive
        cadence."""
        table_power, scale = self.normalisation(power, mean_cadence_rad_s, crank_length)
        if scale == 0.0:
            zero = np.zeros(2)
            return PedalLoad(right=zero, left=zero.copy(), torque=0.0)
        right, left = self.tabled(crank_angle, table_power)
        right, left = scale * right, scale * left
        return PedalLoad(right=right, left=left,
                         torque=pedal_torque(right, crank_angle, crank_length)
                         + pedal_torque(left, crank_angle + math.pi, crank_length))


    def normalisation(self, power: float, mean_cadence_rad_s: float, crank_length: float
                      ) -> tuple[float, float]:
        """(tabled power, scale s) of ``at``: the row the forces come from (the power, at
        least the lowest tabled one) and s = P / (omega_mean tau_bar) by which its forces are
        multiplied (module docstring; s = 0 at zero power). Raises ModelError for power
        outside 0-700 W or a non-positive cadence."""
        if type(power) is not float or not 0.0 <= power <= MAX_POWER_W:
            power = check_finite(power, source=None, field="power")  # the full checks
        if not 0.0 <= power <= MAX_POWER_W:
            raise ModelError(f"pedal forces are tabled for 0-{MAX_POWER_W:.0f} W",
                             field="power", value=power)
        if not mean_cadence_rad_s > 0.0:
            raise ModelError("cadence must be positive to deliver power", field="cadence",
                             value=mean_cadence_rad_s)
        if power == 0.0:
            return TABLE_POWERS_W[0], 0.0
        table_power = max(power, TABLE_POWERS_W[0])
        return table_power, power / (mean_cadence_rad_s
                                     * self.mean_tabled_torque(table_power, crank_length))


def pedal_torque(force_xz: NDArray[np.float64], crank_angle: float, crank_length: float
                 ) -> float:
    """Crank torque (N m, positive driving) of a force (Fx, Fz) on a pedal at ``crank_angle``:
    tau = L (cos theta Fx - sin theta Fz)."""
    return crank_length * (math.cos(crank_angle) * force_xz[0]
                           - math.sin(crank_angle) * force_xz[1])
