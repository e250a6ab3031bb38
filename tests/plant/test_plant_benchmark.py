"""The plant speed benchmark measures what it says (its timings are measured on demand with
``python benchmarks/plant_step.py``, not asserted: on the shared machine they are noise)."""

from __future__ import annotations

import importlib.util
import time
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "plant_step.py"


@pytest.fixture(scope="module")
def plant_step_script():
    spec = importlib.util.spec_from_file_location("plant_step", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_interleaved_is_microseconds_per_call_the_least_disturbed_repeat(plant_step_script):
    """``interleaved`` reports, for the plant's steps and the bare steps alike, the mean wall
    time of one call in microseconds, the minimum over the repeats: a step that sleeps 2 ms
    gives at least 2000 us (a bare one of 1 ms, 1000 us), and a repeat slowed by 20 ms more
    does not count; ``prepare`` runs before each repeat."""
    calls, bare_calls, prepared = [], [], []

    def step(count: int) -> None:
        for _ in range(count):
            time.sleep(0.002 + (0.02 if not calls else 0.0))
            calls.append(1)

    def bare(count: int) -> None:
        for _ in range(count):
            time.sleep(0.001 + (0.02 if not bare_calls else 0.0))
            bare_calls.append(1)

    measured, measured_bare = plant_step_script.interleaved(step, bare, 5, 3,
                                                            lambda: prepared.append(1))
    assert len(calls) == 15 and len(bare_calls) == 15 and len(prepared) == 3
    assert 2000.0 <= measured < 2000.0 + 0.02e6 / 5
    assert 1000.0 <= measured_bare < 1000.0 + 0.02e6 / 5


@pytest.mark.parametrize("model, jointed, nodes, dofs", [
    ("benchmark", False, 4, 9), ("road59", False, 5, 10), ("road59", True, 16, 29)])
def test_plant_step_benchmark_measures_the_skeletons_the_docs_name(plant_step_script, model,
                                                                   jointed, nodes, dofs):
    """benchmarks/plant_step.py measures the skeletons docs/plant.md and docs/rider.md quote:
    the benchmark (4 nodes, 9 dofs), road59 with its rider fused (5 nodes, 10 dofs: the crank
    has its own joint) and with the jointed rider (16 nodes, 29 dofs); the plant keeps running
    through the measured steps."""
    _, _, got_nodes, got_dofs = plant_step_script.measure(model, 20, 1, jointed)
    assert (got_nodes, got_dofs) == (nodes, dofs)
