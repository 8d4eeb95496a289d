"""Offline probe: does the HSAC Lift manager critic diverge on a frozen buffer, and do lr/tau change it?

Loads the 70k checkpoint of /work/runs/lift4/hsac_eef02_0 (model + both buffers), freezes the worker, and trains the
manager only for N updates per variant, printing critic loss and mean Q(s, pi(s)) every 500 updates.
"""

import copy
import json
import sys
import time

import numpy as np
import torch as th

from sb3_hier import HierarchicalSAC

CK = "/work/runs/lift4/hsac_eef02_0/checkpoint"
N = int(sys.argv[1]) if len(sys.argv) > 1 else 4000
th.set_num_threads(1)
base = HierarchicalSAC.load(f"{CK}/model.zip", device="cpu")
base.load_replay_buffer(f"{CK}/replay_buffer.pkl")
print(
    "manager rows",
    base.manager_buffer.size(),
    "reward max",
    float(base.manager_buffer.rewards[: base.manager_buffer.size()].max()),
    flush=True,
)
fresh_state = None
out = {}
for init in ("ckpt", "fresh"):
    for lr, tau in ((1e-3, 0.05), (3e-4, 0.005)):
        m = copy.deepcopy(base)
        np.random.seed(0)
        th.manual_seed(0)
        mgr = m.policy.manager
        if init == "fresh":
            for mod in mgr.modules():
                if isinstance(mod, th.nn.Linear):
                    mod.reset_parameters()
            mgr.critic_target.load_state_dict(mgr.critic.state_dict())
            for opt in m._manager_optimizers():
                opt.state.clear()
        for opt in m._manager_optimizers()[:2]:
            for g in opt.param_groups:
                g["lr"] = lr
        m.manager_tau = tau
        key = f"{init}_lr{lr}_tau{tau}"
        rows = []
        t0 = time.time()
        for i in range(1, N + 1):
            logs = m._manager_gradient_step()
            if i % 500 == 0:
                data = m.manager_buffer.sample_windows(512, m._goal_dims_np)
                with th.no_grad():
                    a, _ = mgr.actor.action_log_prob(data.observations)
                    q = th.cat(mgr.critic(data.observations, a), dim=1).min(dim=1).values.mean().item()
                rows.append((i, float(logs["critic_loss"]), q, float(logs["ent_coef"])))
                print(
                    key,
                    i,
                    f"critic_loss {rows[-1][1]:.3g} Q {q:.3g} alpha {rows[-1][3]:.3g} {time.time() - t0:.0f}s",
                    flush=True,
                )
        out[key] = rows
json.dump(out, open("/work/runs/probe_div/probe.json", "w"))
