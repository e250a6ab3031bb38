"""Headwind and crosswind on the rider's heading (``workbench.components.relative_wind``),
in the workbench's world axes (x east = forward at heading 0, y north = left; the wind's
bearing is where it blows from, clockwise from north, as ``wind_vector``)."""

from __future__ import annotations

import math

import pytest

from workbench.components.relative_wind import wind_components


def test_a_wind_from_the_east_is_a_headwind_riding_east():
    """The issue's surprise: "from 90 deg" riding along +x (east) is a pure headwind."""
    c = wind_components(5.0, 90.0, 0.0)
    assert c.headwind == pytest.approx(5.0) and c.crosswind == pytest.approx(0.0, abs=1e-12)
    assert c.describe() == "headwind 5.0 m/s, no crosswind"


def test_a_wind_from_the_west_is_a_tailwind_and_from_the_north_comes_from_the_left():
    assert wind_components(4.0, 270.0, 0.0).headwind == pytest.approx(-4.0)
    north = wind_components(3.0, 0.0, 0.0)  # north is the rider's left heading east
    assert north.crosswind == pytest.approx(-3.0) and north.describe().endswith("from the left")


def test_turning_round_swaps_head_and_tailwind():
    """Heading west (pi) the east wind pushes from behind; heading north (pi/2) it comes from
    the right."""
    assert wind_components(5.0, 90.0, math.pi).headwind == pytest.approx(-5.0)
    side = wind_components(5.0, 90.0, math.pi / 2)
    assert side.crosswind == pytest.approx(5.0) and side.headwind == pytest.approx(0.0, abs=1e-9)
