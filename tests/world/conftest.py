import numpy as np
import pytest

from hqp_env.common.params import ControllerParams


@pytest.fixture
def params() -> ControllerParams:
    return ControllerParams()


@pytest.fixture
def square_poses(params: ControllerParams) -> np.ndarray:
    """Four robots heading +x whose offset points are the corners of a 2 m square at 0."""
    corners = np.array([(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)])
    return np.column_stack((corners[:, 0] - params.offset_length, corners[:, 1], np.zeros(4)))
