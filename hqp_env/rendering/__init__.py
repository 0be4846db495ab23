"""Layer 6: the pygame renderer, :class:`hqp_env.rendering.render.TransportRenderer`, and its parts.

May import: every layer below it (up to :mod:`hqp_env.sim`); never the environments.

- :mod:`~hqp_env.rendering.render`: the renderer, which assembles the parts below;
- :mod:`~hqp_env.rendering.viewport`: world metres to pixels, fitted to a scenario;
- :mod:`~hqp_env.rendering.canvas`: the offscreen surface and its pixels as an array;
- :mod:`~hqp_env.rendering.palette`: colours and the formation-error colour scale;
- :mod:`~hqp_env.rendering.scene`: drawing primitives in world coordinates;
- :mod:`~hqp_env.rendering.trails`: the paths of the offset points;
- :mod:`~hqp_env.rendering.panel`: the status text and the legend;
- :mod:`~hqp_env.rendering.window`: the ``human`` window.

Importing this package keeps pygame's greeting off standard output
(``PYGAME_HIDE_SUPPORT_PROMPT``, unless already set).
"""

import os

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
