"""The public-API path of the wheel drive gives the compiled path's bits, and is chosen when
pymunk's internals do not match or when HQP_ENV_PHYSICS asks for it."""

import dataclasses

import numpy as np
import pytest

from hqp_env.scenarios import builtin_scenario
from hqp_env.sim.simulation import TransportSimulation
from hqp_env.world import drive_paths
from hqp_env.world.disturbances import Disturbances


def records(monkeypatch, physics, periods=160, **scenario_changes):
    """Every period's readout of sim2 (forming, mounting, carrying) on one physics path."""
    monkeypatch.setenv(drive_paths.PHYSICS_VARIABLE, physics)
    scenario = dataclasses.replace(builtin_scenario("sim2"), **scenario_changes)
    simulation = TransportSimulation(scenario)
    assert simulation.world.physics == physics
    return [simulation.advance().readout for _ in range(periods)]


@pytest.mark.skipif(drive_paths.compiled_path_error() is not None, reason="no compiled path")
@pytest.mark.parametrize(
    "changes",
    [{}, {"disturbances": Disturbances(0.1, (1.05, 0.95, 1.1, 0.9, 1.0, 1.02), 0.7)}],
    ids=["nominal", "disturbed"],
)
def test_the_public_path_gives_the_compiled_paths_bits(monkeypatch, changes):
    compiled = records(monkeypatch, "compiled", **changes)
    public = records(monkeypatch, "public", **changes)
    assert compiled[0].pin_forces is None and compiled[-1].pin_forces is not None  # mounted
    for ours, theirs in zip(public, compiled, strict=True):
        for name in ("poses", "velocities", "lateral_slip", "wheel_slip", "wheel_speeds_achieved"):
            np.testing.assert_array_equal(getattr(ours, name), getattr(theirs, name), err_msg=name)
        for name in ("payload_pose", "pin_forces"):
            a, b = getattr(ours, name), getattr(theirs, name)
            assert (a is None and b is None) or np.array_equal(a, b), name


def test_the_public_path_is_chosen_when_the_internals_do_not_match(monkeypatch):
    monkeypatch.delenv(drive_paths.PHYSICS_VARIABLE, raising=False)
    expected = "compiled" if drive_paths.compiled_path_error() is None else "public"
    assert drive_paths.physics_path() == expected
    monkeypatch.setattr(drive_paths, "compiled_path_error", lambda: "pymunk.batch moved")
    assert drive_paths.physics_path() == "public"
    monkeypatch.setenv(drive_paths.PHYSICS_VARIABLE, "compiled")
    with pytest.raises(ValueError, match=r"internals the compiled path calls \(pymunk.batch moved"):
        drive_paths.physics_path()


def test_a_bad_physics_variable_is_a_clear_error(monkeypatch):
    monkeypatch.setenv(drive_paths.PHYSICS_VARIABLE, "fast")
    with pytest.raises(ValueError, match="HQP_ENV_PHYSICS must be 'compiled' or 'public'"):
        TransportSimulation(builtin_scenario("sim1"))
