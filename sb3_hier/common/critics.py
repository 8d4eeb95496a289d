"""Twin Q-networks evaluated as one batched ensemble: the same function as SB3's critics, in fewer, larger matmuls.

SB3's ``ContinuousCritic`` runs its ``n_critics`` MLPs one after the other. :class:`EnsembleCritic` stacks their
weights, layer by layer, into ``(n_critics, fan_in, fan_out)`` tensors and evaluates all members with one
``baddbmm`` per layer, forward and backward. Each member is initialised exactly like an ``nn.Linear`` (the same
distribution as SB3's), and ``tests/test_critics.py`` pins that, given the same weights, outputs and gradients
equal ``ContinuousCritic``'s. The SAC/TD3 update code is unchanged: ``forward`` still returns one tensor per critic.
"""

from __future__ import annotations

import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BaseModel, ContinuousCritic
from stable_baselines3.common.preprocessing import get_action_dim
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.sac.policies import SACPolicy
from stable_baselines3.td3.policies import TD3Policy
from torch import nn


class EnsembleCritic(BaseModel):
    """Drop-in replacement of SB3's ``ContinuousCritic`` (same constructor, ``forward`` and ``q1_forward``).

    :param observation_space: observation space.
    :param action_space: action space.
    :param net_arch: hidden layer sizes of every member.
    :param features_extractor: the features extractor (a flatten layer for vector observations).
    :param features_dim: its output size.
    :param activation_fn: hidden activation.
    :param normalize_images: as in SB3.
    :param n_critics: number of Q-networks.
    :param share_features_extractor: whether the extractor is shared with the actor (then it gets no critic gradient).
    """

    features_extractor: BaseFeaturesExtractor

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
            observation_space, action_space, features_extractor=features_extractor, normalize_images=normalize_images
        )
        self.share_features_extractor = share_features_extractor
        self.n_critics = n_critics
        sizes = [features_dim + get_action_dim(self.action_space), *net_arch, 1]
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for fan_in, fan_out in zip(sizes[:-1], sizes[1:]):
            layers = [nn.Linear(fan_in, fan_out) for _ in range(n_critics)]  # nn.Linear's init, member by member
            self.weights.append(nn.Parameter(th.stack([layer.weight.detach().T for layer in layers])))
            self.biases.append(nn.Parameter(th.stack([layer.bias.detach()[None, :] for layer in layers])))
        self.activation = activation_fn()

    def _members(self, x: th.Tensor, members: slice) -> th.Tensor:
        # x: (batch, in) shared by all members → (n, batch, 1)
        n = len(range(*members.indices(self.n_critics)))
        h = x.unsqueeze(0).expand(n, *x.shape)
        last = len(self.weights) - 1
        for i, (w, b) in enumerate(zip(self.weights, self.biases)):
            h = th.baddbmm(b[members], h, w[members])
            if i < last:
                h = self.activation(h)
        return h

    def q_values(self, obs: th.Tensor, actions: th.Tensor) -> th.Tensor:
        """All members' Q(s, a) as one tensor ``(n_critics, batch, 1)``.

        :param obs: observations.
        :param actions: actions (scaled).
        """
        with th.set_grad_enabled(not self.share_features_extractor and th.is_grad_enabled()):
            features = self.extract_features(obs, self.features_extractor)
        return self._members(th.cat([features, actions], dim=1), slice(None))

    def forward(self, obs: th.Tensor, actions: th.Tensor) -> tuple[th.Tensor, ...]:
        return tuple(self.q_values(obs, actions).unbind(0))

    def q1_forward(self, obs: th.Tensor, actions: th.Tensor) -> th.Tensor:
        with th.no_grad():
            features = self.extract_features(obs, self.features_extractor)
        return self._members(th.cat([features, actions], dim=1), slice(0, 1))[0]

    @classmethod
    def from_continuous_critic(
        cls, critic: ContinuousCritic, net_arch: list[int], features_dim: int, activation_fn: type[nn.Module] = nn.ReLU
    ) -> EnsembleCritic:
        """An ensemble holding exactly the weights of an SB3 ``ContinuousCritic`` (used by the equivalence tests).

        :param critic: the SB3 critic to copy.
        :param net_arch: its hidden layer sizes.
        :param features_dim: its features size.
        :param activation_fn: its activation.
        """
        assert isinstance(critic.action_space, spaces.Box)
        ensemble = cls(
            critic.observation_space,
            critic.action_space,
            net_arch,
            critic.features_extractor,
            features_dim,
            activation_fn,
            n_critics=critic.n_critics,
            share_features_extractor=critic.share_features_extractor,
        )
        with th.no_grad():
            for i in range(len(ensemble.weights)):
                linears = [[m for m in q.modules() if isinstance(m, nn.Linear)][i] for q in critic.q_networks]
                ensemble.weights[i].copy_(th.stack([lin.weight.T for lin in linears]))
                ensemble.biases[i].copy_(th.stack([lin.bias[None, :] for lin in linears]))
        return ensemble


class FusedCriticSACPolicy(SACPolicy):
    """SB3's ``SACPolicy`` with its critics (and target) as one :class:`EnsembleCritic`."""

    def make_critic(self, features_extractor: BaseFeaturesExtractor | None = None) -> EnsembleCritic:  # type: ignore[override]
        critic_kwargs = self._update_features_extractor(self.critic_kwargs, features_extractor)
        return EnsembleCritic(**critic_kwargs).to(self.device)


class FusedCriticTD3Policy(TD3Policy):
    """SB3's ``TD3Policy`` with its critics (and target) as one :class:`EnsembleCritic`."""

    def make_critic(self, features_extractor: BaseFeaturesExtractor | None = None) -> EnsembleCritic:  # type: ignore[override]
        critic_kwargs = self._update_features_extractor(self.critic_kwargs, features_extractor)
        return EnsembleCritic(**critic_kwargs).to(self.device)
