"""The layout of the wheel drive's state table, which both drive paths fill.

Per robot one row of :data:`ROW` floats, (x, y, θ, ẋ, ẏ, θ̇, lateral slip, left wheel slip,
right wheel slip) (:mod:`hqp_env.world.drive_state` gives the maths); then, with a carried
body, its pose (x, y, ψ); then the pins' forces.
"""

__all__ = ["ROW"]

ROW = 9
"""Floats per robot in the state table."""
