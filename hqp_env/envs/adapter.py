"""What the Gymnasium and the PettingZoo environment classes share.

Both take the same constructor arguments, run one :class:`~hqp_env.envs.core.TransportCore`
and draw it with one :class:`~hqp_env.envs.rendering.EnvRenderer`; they differ only in how
they split actions and observations between agents.
"""

from __future__ import annotations

import os
from typing import Any, ClassVar

import numpy as np
from gymnasium.utils import EzPickle

from hqp_env.envs.config import split_options
from hqp_env.envs.core import TransportCore
from hqp_env.envs.rendering import EnvRenderer, instance_metadata
from hqp_env.scenarios import Scenario

__all__ = ["CoreAdapter"]


class CoreAdapter(EzPickle):
    """The keywords, episode core, renderer and metadata of an environment class.

    Put first among the bases (before ``gymnasium.Env`` or ``pettingzoo.ParallelEnv``), so
    that its :meth:`render` and :meth:`close` are the class's. Pickles through
    :class:`~gymnasium.utils.EzPickle`: an unpickled environment is rebuilt from the
    constructor arguments.

    Args:
        scenario: built-in name, ``"random"``, file path or :class:`Scenario`.
        action_mode: ``"residual"``, ``"gain_residual"``, ``"direct"`` or ``"safe_residual"``.
        render_mode: ``None``, ``"rgb_array"`` or ``"human"``.
        render_width: frame width [px].
        render_height: frame height [px].
        options: the episode, plant and reward keywords
            (:func:`~hqp_env.envs.config.split_options`).

    Attributes:
        metadata: the class's ``metadata`` with ``render_fps`` = 1 / dt of this instance.
        render_mode: as given.

    Raises:
        ValueError: for an unknown keyword, action mode or render mode, or a bad value.
    """

    metadata: ClassVar[dict[str, Any]]

    def __init__(
        self,
        scenario: str | os.PathLike[str] | Scenario,
        action_mode: str,
        render_mode: str | None,
        render_width: int,
        render_height: int,
        **options: Any,
    ) -> None:
        EzPickle.__init__(
            self, scenario, action_mode, render_mode, render_width, render_height, **options
        )
        episode, plant, weights = split_options(options)
        self._core = TransportCore(scenario, action_mode, episode, plant, weights)
        self._renderer = EnvRenderer(render_mode, 1.0 / episode.dt, render_width, render_height)
        self.metadata = instance_metadata(type(self).metadata, episode.dt)
        self.render_mode = render_mode

    @property
    def core(self) -> TransportCore:
        """The episode core (simulation, controller output, features)."""
        return self._core

    def render(self) -> np.ndarray | None:
        """The current frame, (render_height, render_width, 3) uint8, in ``rgb_array`` mode."""
        return self._renderer.render(self._core.simulation)

    def close(self) -> None:
        """Close the renderer's window, if any."""
        self._renderer.close()
