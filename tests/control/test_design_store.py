"""The turn follower's designs on disk (``control.design_store``): a later follower of the
same bicycle loads a node's design instead of designing it, and what it loads is the
design to the bit (gain, trim, torque, preview gains, the steady turn); a partial file is
designed again, and another bicycle (here softer tyres) has its own folder."""

from __future__ import annotations

import dataclasses

from workbench.control import turn_follower as tf
from workbench.course.builders import bends_course
from workbench.control.controllers import BalanceController, Track
from workbench.control.design_store import MISSING, DesignStore
from workbench.loads.tyres import TyreContactLoad
from workbench.model.files import load_model

NODE = (6, 6)
"""8 m/s, 0.2 g."""


def _follower(pair) -> tf.TurnFollower:
    model = load_model("benchmark")
    return tf.TurnFollower(model, pair, Track(bends_course()), None,
                           BalanceController(model.benchmark))


def _fields(design: tf.TurnDesign) -> list:
    turn = design.turn
    return [design.gain.tolist(), design.trim.tolist(), design.torque,
            design.preview.tolist(), turn.state.tolist(), turn.speed, turn.curvature,
            turn.steer_torque, turn.hub_torque, turn.yaw_rate, turn.heading_error]


def test_a_later_follower_loads_the_design_to_the_bit(tmp_path, monkeypatch) -> None:
    """Node (8 m/s, 0.2 g) designed by one follower; a store of the same key loads it equal
    to the bit; a follower of a new run (the process's table emptied) takes what is on disk
    (a design stored with twice the gain comes back so); a truncated file is missing; softer
    tyres have another folder."""
    monkeypatch.setenv("WORKBENCH_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(tf, "_DESIGN_CACHE", {})
    parameters = TyreContactLoad(load_model("benchmark")).parameters
    pair = (parameters["rear"], parameters["front"])
    made = _follower(pair).design(*NODE)
    assert made is not None
    (path,) = tmp_path.rglob(f"{NODE[0]}-{NODE[1]}.npz")
    store = DesignStore(None)
    store.folder = path.parent
    loaded = store.load(*NODE)
    assert _fields(tf.TurnDesign(**loaded)) == _fields(made)
    store.save(*NODE, dataclasses.replace(made, gain=2.0 * made.gain))
    monkeypatch.setattr(tf, "_DESIGN_CACHE", {})
    again = _follower(pair)
    assert again.design(*NODE).gain.tolist() == (2.0 * made.gain).tolist()
    path.write_bytes(path.read_bytes()[:100])
    assert store.load(*NODE) is MISSING
    softer = (dataclasses.replace(pair[0], relaxation_length=1.5 * pair[0].relaxation_length),
              pair[1])
    _follower(softer)
    assert len([p for p in (tmp_path / "turn_designs").iterdir() if p.is_dir()]) == 2
