"""The modules' former paths still import, and pickles saved before the layout load."""

import importlib
import pickle
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from hqp_env import Stage
from hqp_env.common.params import ControllerParams
from hqp_env.control.controller import ControlOutput
from hqp_env.legacy_paths import MOVED, new_path
from hqp_env.scenarios import Scenario
from hqp_env.sim.simulation import PeriodRecord

# Pickled by the layout before this one: a built-in scenario, the default parameters and the
# record of the third period of sim2, which hold objects of hqp_env.params, .controller,
# .simulation, .tasks.obstacles, .hqp, .world and .scenarios.
PICKLE = Path(__file__).parent / "data" / "pickled_before_the_layout_move.pkl"


def test_a_pickle_of_the_former_layout_loads_into_the_current_classes(monkeypatch):
    for old in MOVED:
        monkeypatch.delitem(sys.modules, old, raising=False)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        objects = pickle.loads(PICKLE.read_bytes())
    moved = {str(w.message).split()[0] for w in caught if w.category is DeprecationWarning}
    assert {"hqp_env.params", "hqp_env.controller", "hqp_env.simulation"} <= moved
    assert type(objects["scenario"]) is Scenario and objects["scenario"].name == "sim2"
    assert objects["params"] == ControllerParams()
    record = objects["record"]
    assert type(record) is PeriodRecord and type(record.output) is ControlOutput
    assert record.output.stage is Stage.FORMING  # the current enum member, not a copy
    assert record.output.commands.shape == (objects["scenario"].n, 2)
    assert np.isfinite(record.readout.poses).all()


@pytest.mark.parametrize("old", sorted(MOVED))
def test_each_former_path_is_the_current_module(old, monkeypatch):
    monkeypatch.delitem(sys.modules, old, raising=False)  # imported before: import it again
    with pytest.warns(DeprecationWarning, match=f"{old} is now {MOVED[old]}"):
        module = importlib.import_module(old)
    assert module is importlib.import_module(MOVED[old])


def test_a_moved_packages_submodules_follow_it(monkeypatch):
    monkeypatch.delitem(sys.modules, "hqp_env.tasks", raising=False)
    monkeypatch.delitem(sys.modules, "hqp_env.tasks.formation", raising=False)
    assert new_path("hqp_env.tasks.formation") == "hqp_env.control.tasks.formation"
    assert new_path("hqp_env.taskset") is None and new_path("hqp_env.world") is None
    with pytest.warns(DeprecationWarning):
        from hqp_env.tasks.formation import FormationTask
    from hqp_env.control.tasks.formation import FormationTask as Current

    assert FormationTask is Current
