"""How often the manager trains: every round (default), every N-th round (train_freq), or once per transition (HIRO)."""

import pytest

from sb3_hier import HierarchicalSAC


@pytest.mark.parametrize(("manager_options", "expected"), [({}, 100), ({"train_freq": 4}, 25), ({"train_freq": 3}, 33)])
def test_the_manager_trains_at_every_nth_round_of_the_worker(tiny_kwargs, manager_options, expected):
    kwargs = {**tiny_kwargs, "learning_starts": 50}
    kwargs["manager_kwargs"] = {**kwargs["manager_kwargs"], **manager_options}
    model = HierarchicalSAC("MlpPolicy", "sb3_hier/PointMass-v0", **kwargs)
    model.learn(150)  # 100 training rounds of the worker after the warm-up
    assert model._n_updates == 100
    assert model._n_manager_updates == expected


def test_train_freq_is_checked_and_refused_with_hiros_schedule(tiny_kwargs):
    with pytest.raises(ValueError, match=r"manager_kwargs\['train_freq'\]=0: must be an integer >= 1"):
        HierarchicalSAC("MlpPolicy", "sb3_hier/PointMass-v0", manager_kwargs={"train_freq": 0})
    with pytest.raises(ValueError, match=r"train_freq'\]=2 with manager_kwargs\['gradient_steps'\]=-1"):
        HierarchicalSAC("MlpPolicy", "sb3_hier/PointMass-v0", manager_kwargs={"train_freq": 2, "gradient_steps": -1})
