"""SAC policies whose critics can normalise their hidden layers (``layer_norm=True``, as sbx's SAC and DroQ).

With demonstrations in half of every batch (RLPD's symmetric sampling), a plain MLP critic can extrapolate its
Q-values far beyond the data, and the learned α or the next critic target then runs away with them. LayerNorm after
each hidden Linear bounds the features the last layer sees, which bounds Q (Ball et al. 2023, RLPD). Only the critics
change: the actor, its distribution and every saved key of a ``layer_norm=False`` policy are SB3's.
"""

from __future__ import annotations

from typing import Any

from gymnasium import spaces
from stable_baselines3.common.policies import ContinuousCritic
from stable_baselines3.common.preprocessing import get_action_dim
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor, create_mlp
from stable_baselines3.sac.policies import SACPolicy
from torch import nn


class LayerNormContinuousCritic(ContinuousCritic):
    """SB3's ``ContinuousCritic`` with ``nn.LayerNorm`` after every hidden Linear (before its activation).

    Takes ``ContinuousCritic``'s arguments; the Q-networks keep their names (``qf0``, ``qf1``, ...).
    """

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Box,
        net_arch: list[int],
        features_extractor: BaseFeaturesExtractor,
        features_dim: int,
        activation_fn: type[nn.Module] = nn.ReLU,
        normalize_images: bool = True,
        n_critics: int = 2,
        share_features_extractor: bool = True,
    ) -> None:
        super().__init__(
            observation_space,
            action_space,
            net_arch,
            features_extractor,
            features_dim,
            activation_fn=activation_fn,
            normalize_images=normalize_images,
            n_critics=n_critics,
            share_features_extractor=share_features_extractor,
        )
        in_dim = features_dim + get_action_dim(action_space)
        self.q_networks = []
        for idx in range(n_critics):
            q_net = nn.Sequential(*create_mlp(in_dim, 1, net_arch, activation_fn, post_linear_modules=[nn.LayerNorm]))
            self.add_module(f"qf{idx}", q_net)  # replaces the plain network of the same name
            self.q_networks.append(q_net)


class LayerNormSACPolicy(SACPolicy):
    """SB3's ``SACPolicy`` with an optional LayerNorm in its critics.

    ``SAC(LayerNormSACPolicy, env, policy_kwargs=dict(layer_norm=True))``; ``sb3-hier train --algo sac`` picks it when
    a config's ``policy_kwargs`` holds ``layer_norm``. With ``layer_norm=False`` it is ``SACPolicy``.

    :param layer_norm: add ``nn.LayerNorm`` after each hidden layer of the critic and its target.
    :param args: ``SACPolicy``'s arguments.
    :param kwargs: ``SACPolicy``'s keyword arguments.
    """

    def __init__(self, *args: Any, layer_norm: bool = False, **kwargs: Any) -> None:
        if not isinstance(layer_norm, bool):
            raise TypeError(f"layer_norm={layer_norm!r}: must be True or False")
        # read by make_critic, which SACPolicy's constructor calls
        self.layer_norm = layer_norm
        super().__init__(*args, **kwargs)

    def make_critic(self, features_extractor: BaseFeaturesExtractor | None = None) -> ContinuousCritic:
        if not self.layer_norm:
            return super().make_critic(features_extractor)
        critic_kwargs = self._update_features_extractor(self.critic_kwargs, features_extractor)
        return LayerNormContinuousCritic(**critic_kwargs).to(self.device)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data["layer_norm"] = self.layer_norm
        return data
