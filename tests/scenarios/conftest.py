import copy

import pytest

SQUARE = [[1.0, 1.0], [1.0, -1.0], [-1.0, -1.0], [-1.0, 1.0]]
# Robot centres 0.2 m (the default offset length) behind the square's corners, heading +x.
SQUARE_ROBOTS = [[0.8, 1.0, 0.0], [0.8, -1.0, 0.0], [-1.2, -1.0, 0.0], [-1.2, 1.0, 0.0]]

VALID = {
    "robots": SQUARE_ROBOTS,
    "shape": SQUARE,
    "heading_weights": [0.5, 0.5, 0.0, 0.0],
    "goals": [[10.0, 0.0, 0.0]],
    "obstacles": [{"circle": {"center": [5.0, 5.0], "radius": 0.5}}],
}


@pytest.fixture
def valid_data() -> dict:
    """A small valid scenario in file form; each test gets its own copy."""
    return copy.deepcopy(VALID)
