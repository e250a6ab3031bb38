"""docs/ride_validation.md and the figures docs/validation.md quotes from it are what
``workbench validate-rides`` computes now: the table is regenerated here and compared with the
file line by line, every number to the last digit printed (one unit of it, for rounding)."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
import pytest
from shared_rides import SHARED_RIDES, needs_rides

from workbench.recordings.ride_files import read_ride
from workbench.rides.dart_comparison import DART_CASES, dart_comparison_rows
from workbench.rides.validation import report_markdown, validate

DOCS = Path(__file__).resolve().parents[2] / "docs"
TABLE = DOCS / "ride_validation.md"
NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?")


def same_to_the_printed_digit(expected: str, got: str) -> bool:
    """The lines read alike, and each number in ``got`` lies within one unit of the last
    digit printed of its counterpart in ``expected`` (a value on a rounding edge may print
    either way)."""
    if NUMBER.sub("#", expected) != NUMBER.sub("#", got):
        return False
    for a, b in zip(NUMBER.findall(expected), NUMBER.findall(got)):
        unit = 10.0 ** -(len(a.split(".")[1]) if "." in a else 0)
        if abs(float(a) - float(b)) > unit * 1.0001:
            return False
    return True


def assert_lines_match(expected: list[str], got: list[str]) -> None:
    assert len(expected) == len(got), (len(expected), len(got))
    for a, b in zip(expected, got):
        assert same_to_the_printed_digit(a, b), f"\ndocs: {a}\nnow:  {b}"


def documented() -> list[str]:
    return TABLE.read_text(encoding="utf-8").splitlines()


def is_3d(line: str) -> bool:
    return line.startswith("| 3D vs point-mass") or line.startswith("3D plant predictions:")


def test_the_comparison_ignores_only_rounding():
    """The comparison is strict: a figure off by more than its last printed digit, or a
    changed word, fails."""
    line = "| lap 4 2nd half | 225 | 236.8 | - | +5.26 | 0.2471 |"
    assert same_to_the_printed_digit(line, line.replace("+5.26", "+5.27"))
    assert not same_to_the_printed_digit(line, line.replace("+5.26", "+5.28"))
    assert not same_to_the_printed_digit(line, line.replace("236.8", "237.0"))
    assert not same_to_the_printed_digit(line, line.replace("2nd", "1st"))


@pytest.fixture(scope="module")
def rows():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return validate(SHARED_RIDES, progress=False)


@needs_rides
@pytest.mark.slow
def test_validation_table_is_what_the_rides_give_now(rows):
    """Every point-mass row of docs/ride_validation.md and its summary (the controlled rides'
    1.52 % over 20 parts, the Compton CdA within 0.0151 m^2 of the analyst, bare bike
    lowest) equal a fresh ``validate`` run on ../shared/rides."""
    now = report_markdown(rows).splitlines()
    assert_lines_match([line for line in documented() if not is_3d(line)],
                       [line for line in now if not is_3d(line)])


@needs_rides
@pytest.mark.slow
def test_validation_page_quotes_the_table(rows):
    """docs/validation.md's figures: held-out controlled rides 1.52 % over 20 parts (Compton
    1.62 %, velodrome 1.75 %, helmet 0.92 %), counted with the braking pairs 6.6 % over 24;
    helmet legs 6.0 %; the helmet trips' own closed-loop CdA 0.205, 0.214, 0.237, 0.237 m^2;
    the open-road halves within 3.2-3.7 % (XDATA) and 0.3-8.1 % (Edge 810), 6/29 and 2/20
    parts of 2 km within 3 %."""
    page = (DOCS / "validation.md").read_text(encoding="utf-8")

    def mean_error(kind: str, ride: str | None = None) -> float:
        return float(np.mean([abs(r.error_percent) for r in rows if r.kind == kind
                              and (ride is None or r.ride == ride)]))

    controlled = [r for r in rows if r.kind == "controlled"]
    assert len(controlled) == 20
    assert mean_error("controlled") == pytest.approx(1.52, abs=0.01)
    assert "1.52 % mean absolute error over 20 parts" in page
    for ride, figure in (("Compton challenge", 1.62), ("velodrome", 1.75),
                         ("helmet test", 0.92)):
        assert mean_error("controlled", ride) == pytest.approx(figure, abs=0.01)
        assert f"{figure:.2f} %" in page
    braking = [abs(r.error_percent) for r in rows if r.kind in ("controlled", "braking")]
    assert len(braking) == 24 and np.mean(braking) == pytest.approx(6.6, abs=0.1)
    assert mean_error("leg") == pytest.approx(6.0, abs=0.1)
    halves = {ride: sorted(abs(r.error_percent) for r in rows
                           if r.ride == ride and r.kind == "open road"
                           and r.error_percent is not None)
              for ride in ("XDATA road ride", "Edge 810 road ride")}
    assert halves["XDATA road ride"] == pytest.approx([3.2, 3.7], abs=0.1)
    assert halves["Edge 810 road ride"] == pytest.approx([0.3, 8.1], abs=0.1)
    assert "3.2-3.7 %" in page and "0.3-8.1 %" in page
    table = TABLE.read_text(encoding="utf-8")
    for prose, in_table in (("0.47-0.53 m^2", ("0.4655", "0.5337")),
                            ("6/29 and 2/20 parts", ("6/29 parts", "2/20 parts")),
                            ("(median error -1.6 %)", ("flat/rolling: 5/16 within 3 %, "
                                                         "median error -1.6 %",)),
                            ("descents (-9.1 %", ("descents: 0/6 within 3 %, median error "
                                                  "-9.1 %",)),
                            ("1.5-1.9 m rms", ("1.5 m rms", "1.9 m rms")),
                            ("(15 % error)", ("recorded altitude: mean |error| 14.73 %",)),
                            ("0.0151 m^2 of the analyst", ("analyst 0.0151 m²",))):
        assert prose in " ".join(page.split()), prose
        assert all(snippet in table for snippet in in_table), in_table


def test_courses_page_quotes_the_xdata_fit_of_the_table():
    """docs/courses_and_time_trials.md: the XDATA first half gives both CdA 0.317 and Crr
    0.0065, the table's fit for its second-half row."""
    page = " ".join((DOCS / "courses_and_time_trials.md").read_text(encoding="utf-8").split())
    assert "(XDATA first half: CdA 0.317, Crr 0.0065)" in page
    row = next(line for line in documented() if line.startswith("| XDATA road ride | 2nd half"))
    assert "| 0.3169 |  | 0.00649 |" in row


@needs_rides
def test_helmet_trips_own_closed_loop_cda():
    """docs/validation.md: each helmet round trip, fitted alone (Crr 0.004, 73.8 kg), is a
    closed loop by its own GPS (its end within 2.2 m of its start), and its CdA is 0.205 and
    0.214 m^2, then 0.237 and 0.237 m^2: a 13 % step between the pairs, the 95 % intervals of
    trips 2 and 3 apart, against 4 % and 0.2 % within them."""
    from workbench.experiments.time_trial import fit_ride_aero, ride_rho
    from workbench.rides.validation import round_trips

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ride = read_ride(SHARED_RIDES / "gc_aerolab_helmet_2018-10-03-07-45-28.fit")
    fits = [fit_ride_aero(ride, mass=65.8 + 8.0, segments=[trip], rho=ride_rho(ride),
                          crr=0.004) for trip in round_trips(ride)]
    assert all(fit.closed_loop and fit.windows[0].evidence == "gps" for fit in fits)
    cda = [fit.cda for fit in fits]
    assert cda == pytest.approx([0.205, 0.214, 0.237, 0.237], abs=0.001)
    assert fits[1].cda_ci[1] < fits[2].cda_ci[0]
    assert 100.0 * (np.mean(cda[2:]) / np.mean(cda[:2]) - 1.0) == pytest.approx(13.0, abs=1.0)
    assert 100.0 * (cda[1] / cda[0] - 1.0) == pytest.approx(4.0, abs=0.5)
    assert 100.0 * abs(cda[3] / cda[2] - 1.0) == pytest.approx(0.2, abs=0.1)


@pytest.mark.slow
def test_3d_plant_on_the_straight_rows_of_the_table():
    """The 3D plant against the point-mass model with the plant's physics on the shipped
    500 m flat straight (no rides needed), at 250 W and 150 W: 0.00 % and -0.05 %, Martin's
    full model 1.06 % and 1.27 % slower, as docs/ride_validation.md's 3D rows give them. (The
    bends and velodrome 3D rows take minutes more; the command writes them,
    ``workbench validate-rides --dart``, and the test below holds the text to them.)"""
    rows = [row for case in DART_CASES[::2] for row in dart_comparison_rows(case, progress=False)]
    table = [line for line in documented() if line.startswith("| 3D vs point-mass")]
    now = [line for line in report_markdown(rows).splitlines()
           if line.startswith("| 3D vs point-mass")]
    assert_lines_match([table[0], table[2]], now)
    assert [r.extra["difference_percent"] for r in rows] == pytest.approx([0.00, -0.05],
                                                                          abs=0.01)


def test_the_3d_figures_in_the_text_are_the_tables():
    """docs/validation.md and docs/courses_and_time_trials.md quote the 3D rows of
    docs/ride_validation.md: 0.00 % and -0.05 % on the straight, +0.10 % and +0.03 % through
    the bends, Martin's full model 1.1-1.5 % slower, and on the held-out velodrome half the
    3D plant 1.45 % quicker than the point-mass model and 0.33 % slower than the ride (one
    figure for it everywhere)."""
    rows = [line for line in documented() if line.startswith("| 3D vs point-mass")]
    notes = [line.split("|")[-2] for line in rows]
    plant = [float(re.search(r"3D ([-+]\d+\.\d+) % against the point-mass", n).group(1))
             for n in notes]
    assert plant == [0.00, 0.10, -0.05, 0.03, -1.45]
    martin = [float(m.group(1)) for n in notes
              if (m := re.search(r"\(([-+]\d+\.\d+) % against Martin", n))]
    assert (min(martin), max(martin)) == pytest.approx((-1.46, -1.06))
    assert "+0.33 % against the ride" in notes[4]
    validation = (DOCS / "validation.md").read_text(encoding="utf-8")
    for figure in ("**0.00 %**", "**-0.05 %**", "+0.10 % and +0.03 %", "1.1-1.5 % quicker"):
        assert figure in " ".join(validation.split()), figure
    for page in ("validation.md", "courses_and_time_trials.md"):
        text = " ".join((DOCS / page).read_text(encoding="utf-8").split())
        assert "1.45 % quicker than the point-mass model and 0.33 % slower than the ride" in \
            text, page
