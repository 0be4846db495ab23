"""A trained RLlib policy as a function of the team's local observations.

:func:`load_rllib_policy` reads a checkpoint folder of :mod:`agents.train_rllib` (``OUT/
checkpoint``): its ``config.json`` (the env id and the keywords of ``pettingzoo.make``,
``action_mode`` among them) and the shared RLModule alone, from
``learner_group/learner/rl_module/shared`` (:data:`MODULE_PATH`), with
``RLModule.from_checkpoint``: no Algorithm, no env runner and no ``ray.init``.
:meth:`RllibPolicy.act` maps the observations of the n robots, one row each, to their
deterministic actions: the RLModule's ``forward_inference``, the Gaussian's mean, clipped to
the action box [-1, 1]. A checkpoint unpickles: load only checkpoints you trust.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from ray.rllib.core.columns import Columns
from ray.rllib.core.rl_module.rl_module import RLModule

from agents.rllib_config import read_checkpoint_config
from agents.rllib_module import MODULE_ID

__all__ = ["MODULE_PATH", "RllibPolicy", "load_rllib_policy"]

MODULE_PATH = Path("learner_group", "learner", "rl_module", MODULE_ID)
"""Where ``Algorithm.save_to_path`` puts the shared RLModule, inside the checkpoint."""


@dataclass(frozen=True)
class RllibPolicy:
    """The shared policy of an RLlib checkpoint, and the env it was trained on.

    Attributes:
        env_id: the registered env id.
        env_kwargs: the keywords given to ``pettingzoo.make("parallel", env_id, ...)`` in
            training, ``action_mode`` among them (the id's own are beneath them).
        module: the RLModule (torch, in eval mode).
    """

    env_id: str
    env_kwargs: dict[str, Any]
    module: Any = field(repr=False, compare=False)

    @property
    def observation_size(self) -> int:
        """The length d of one robot's observation."""
        return int(self.module.observation_space.shape[0])

    def act(self, observations: np.ndarray) -> np.ndarray:
        """The deterministic actions of the team.

        Args:
            observations: shape (n, d), one row per robot (robot order), float32.

        Returns:
            Shape (n, 2), float32: each robot's (a_v, a_ω), in [-1, 1].

        Raises:
            ValueError: for another shape or a non-finite entry.
        """
        values = np.asarray(observations, dtype=np.float32)
        if values.ndim != 2 or values.shape[1] != self.observation_size:
            raise ValueError(
                f"observations must have shape (n, {self.observation_size}), one row per "
                f"robot, got {values.shape}"
            )
        if not np.all(np.isfinite(values)):
            raise ValueError("observations must be finite")
        with torch.no_grad():
            out = self.module.forward_inference({Columns.OBS: torch.from_numpy(values)})
            distribution = self.module.get_inference_action_dist_cls().from_logits(
                out[Columns.ACTION_DIST_INPUTS]
            )
            actions = distribution.to_deterministic().sample().numpy()
        space = self.module.action_space
        return np.clip(actions, space.low, space.high).astype(np.float32)


def load_rllib_policy(checkpoint_dir: str | Path) -> RllibPolicy:
    """The policy and env settings of a checkpoint folder written by agents.train_rllib.

    Raises:
        FileNotFoundError: for a missing folder, a folder that is not an RLlib checkpoint,
            or one without ``config.json`` or the shared module.
        ValueError: for a config.json that is not an RLlib run's.
    """
    folder = Path(checkpoint_dir)
    record = read_checkpoint_config(folder)
    module_dir = folder / MODULE_PATH
    if not (module_dir / "module_state.pkl").is_file():
        raise FileNotFoundError(
            f"no shared RLModule in {folder} (expected {MODULE_PATH}/module_state.pkl); "
            "is it a checkpoint of agents.train_rllib?"
        )
    module = RLModule.from_checkpoint(str(module_dir.resolve()))
    module.eval()
    return RllibPolicy(record["env_id"], dict(record["env_kwargs"]), module)
