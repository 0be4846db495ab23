"""The peer benchmark's own parts: the peer's stack, the violation measure, the clear errors."""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from hqp_env.hqp import Level

_BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
_PATH = _BENCHMARKS / "peer_hqp.py"
sys.path.insert(0, str(_BENCHMARKS))  # it imports control_step's mission, as when run
_SPEC = importlib.util.spec_from_file_location("peer_hqp", _PATH)
peer_hqp = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(peer_hqp)


def test_the_peer_gets_the_hard_rows_as_its_first_level():
    G, h = np.eye(2), np.ones(2)
    top = Level(np.array([[1.0, 0.0]]), np.array([0.5]))
    low = Level(np.array([[0.0, 1.0]]), np.array([2.0]), np.array([[0.0, 1.0]]), np.array([1.0]))
    A, b, C, d = peer_hqp.peer_stack((top, low), G, h)
    assert [list(v) for v in b] == [[], [0.5], [2.0]]
    assert [a.shape for a in A] == [(0, 2), (1, 2), (1, 2)]
    assert C[0] is G and d[0] is h and C[1].shape == (0, 2) and C[2] is low.C


def test_the_violation_counts_the_hard_and_the_levels_rows():
    G, h = np.eye(2), np.ones(2)
    low = Level(None, None, np.array([[0.0, 1.0]]), np.array([1.5]))
    assert peer_hqp.largest_violation((low,), G, h, np.array([0.5, 0.5])) == 0.0
    assert peer_hqp.largest_violation((low,), G, h, np.array([1.25, 0.0])) == pytest.approx(0.25)
    assert peer_hqp.largest_violation((low,), G, h, np.array([0.0, 2.0])) == pytest.approx(1.0)


def test_a_missing_peer_says_how_to_install_it(tmp_path, monkeypatch):
    with pytest.raises(SystemExit, match="no hierarchical_qp/ folder"):
        peer_hqp.peer_class(tmp_path)
    monkeypatch.setitem(sys.modules, "hierarchical_qp", None)  # not importable
    with pytest.raises(SystemExit, match="pip install quadprog"):
        peer_hqp.peer_class(None)
