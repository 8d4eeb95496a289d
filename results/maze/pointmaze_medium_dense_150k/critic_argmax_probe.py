"""Probe: does a deterministic manager that takes the critic's argmax over a fixed goal grid (plus the actor's mean)
escape the fixed points of the actor's mean? Evaluates saved HSAC models on maze.py's 20 seeded episodes."""
import json, sys
import gymnasium as gym, numpy as np, torch as th
import sb3_hier  # noqa
from sb3_hier import HierarchicalSAC
from sb3_hier.common.evaluation import evaluate_success
th.set_num_threads(1)
env_id, env_kwargs = sys.argv[1], json.loads(sys.argv[2])
for path in sys.argv[3:]:
    model = HierarchicalSAC.load(path)
    policy = model.policy
    gd = policy.goal_dim
    axis = np.linspace(-1.0, 1.0, 21, dtype=np.float32)
    grid = th.as_tensor(np.stack(np.meshgrid(*([axis] * gd)), -1).reshape(-1, gd))
    original = policy.manager_goal
    def argmax_goal(obs, deterministic=False):
        if not deterministic:
            return original(obs, deterministic)
        with th.no_grad():
            mean = policy.manager._predict(obs, deterministic=True)
            out = []
            for i in range(len(obs)):
                cand = th.cat([mean[i:i+1], grid])
                q1, q2 = policy.manager.critic(obs[i:i+1].expand(len(cand), -1), cand)
                out.append(cand[int(th.min(q1, q2).squeeze(-1).argmax())])
            return th.stack(out) * policy.goal_range_t
    eval_env = gym.make(env_id, **env_kwargs)
    res = {"model": path}
    res["det"] = evaluate_success(model, eval_env, 20, 10_000, True, None)["success_rate"]
    policy.manager_goal = argmax_goal
    res["det_critic_argmax"] = evaluate_success(model, eval_env, 20, 10_000, True, None)["success_rate"]
    print(json.dumps(res), flush=True)
