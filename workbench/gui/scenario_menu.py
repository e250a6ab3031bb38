"""The scenario menu: the library's four scenarios and, when ``workbench.serve`` was handed
one, the user's own ("Your scenario"), with the settings each one models.

Scenarios are listed only when the physics they need is modelled, so the menu never offers
something that is not.
"""

from __future__ import annotations

SELF_STABILITY = "Self-stability"
FREE_RIDE = "Free ride"
STEP_STEER = "Step steer"
TIME_TRIAL = "Time trial"
USER_SCENARIO = "Your scenario"
"""The menu entry of the scenario handed to ``workbench.serve`` (listed first when there is
one)."""

SCENARIOS: tuple[str, ...] = (SELF_STABILITY, STEP_STEER, TIME_TRIAL, FREE_RIDE)
"""The library's scenarios on the menu: only scenarios whose physics is modelled."""

GEOMETRY_FIELDS = ("trail", "head_angle_deg", "launch_speed")
AIR_AND_POWER_FIELDS = ("wind_speed", "wind_from_deg", "power", "cda")

LIVE_FIELDS: dict[str, tuple[str, ...]] = {
    SELF_STABILITY: GEOMETRY_FIELDS,
    FREE_RIDE: GEOMETRY_FIELDS + AIR_AND_POWER_FIELDS,
    STEP_STEER: GEOMETRY_FIELDS + AIR_AND_POWER_FIELDS,
    TIME_TRIAL: GEOMETRY_FIELDS + AIR_AND_POWER_FIELDS,
}
"""Settings each library scenario models (the others are shown disabled). The user's
scenario models the geometry, and the air and power when its rider rides the crank power
(``workbench.gui.scenario_choice.user_live_fields``)."""

TYRE_SCENARIOS = (FREE_RIDE, STEP_STEER, TIME_TRIAL)
"""Library scenarios on the tyre plant (slip-based tyre forces, paper §6) rather than
rolling."""
