"""The training state of a stable-baselines3 off-policy model (SAC, DDPG/TD3) as numpy arrays and JSON
values, and back, without pickle: what :class:`agent.baselines.sb3.SB3Agent` checkpoints between
episodes so that a resumed seed continues bit for bit.

``capture(model)`` holds

* ``torch``: every state_dict SB3's own ``save`` writes (``model._get_torch_save_params()``: the policy
  with actor, critic and target networks, the actor and critic optimisers, SAC's entropy-coefficient
  optimiser when ``ent_coef`` is learned) and its saved tensors (``log_ent_coef`` or
  ``ent_coef_tensor``), tensors as numpy arrays, optimiser param_groups as JSON;
* ``replay_buffer``: ``pos``, ``full`` and the filled rows of every array (observations,
  next_observations, actions, rewards, dones, timeouts);
* ``counters``: ``num_timesteps``, ``_n_updates``, ``_episode_num`` and ``_last_obs``,
  ``_last_original_obs``, ``_last_episode_starts``;
* ``action_noise``: the Ornstein-Uhlenbeck ``noise_prev`` (DDPG), or None;
* ``rng``: the generators SB3 draws from: torch's CPU generator (actions, target noise, rsample),
  numpy's global one (replay sampling, OU noise), Python's ``random``, and the action space's
  (warm-up actions).

``restore(model, state)`` writes it all back in place (optimisers keep their parameter references).
The state is consistent only where SB3 has stored and trained on the last step's transition: between two
``model.learn`` calls, which is where SB3Agent takes it. SB3's episode statistics (``ep_info_buffer``,
used only by its logger) are not kept.
"""

from __future__ import annotations

import random
from typing import Any

import numpy as np

__all__ = ["BUFFER_FIELDS", "capture", "restore"]

BUFFER_FIELDS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")
COUNTERS = ("num_timesteps", "_n_updates", "_episode_num")
LAST = ("_last_obs", "_last_original_obs", "_last_episode_starts")


def _get(obj, dotted: str):
    for part in dotted.split("."):
        obj = getattr(obj, part)
    return obj


def _numpy(t) -> np.ndarray:
    return t.detach().cpu().numpy().copy()


def _optimizer_state(opt) -> dict[str, Any]:
    sd = opt.state_dict()
    state = {str(i): {k: (_numpy(v) if hasattr(v, "detach") else v) for k, v in s.items()}
             for i, s in sd["state"].items()}
    groups = [{k: (list(v) if isinstance(v, tuple) else v) for k, v in g.items() if k != "params"}
              for g in sd["param_groups"]]
    return {"state": state, "param_groups": groups}


def _load_optimizer(opt, saved: dict[str, Any]) -> None:
    import torch as th

    sd = opt.state_dict()
    if len(saved["param_groups"]) != len(sd["param_groups"]):
        raise ValueError(f"optimizer state has {len(saved['param_groups'])} param groups, this model's "
                         f"optimizer {len(sd['param_groups'])}")
    for group, old in zip(sd["param_groups"], saved["param_groups"]):
        for k, v in old.items():
            group[k] = tuple(v) if isinstance(group.get(k), tuple) else v
    sd["state"] = {int(i): {k: (th.from_numpy(np.array(v)) if isinstance(v, np.ndarray) else v)
                            for k, v in s.items()} for i, s in saved["state"].items()}
    opt.load_state_dict(sd)


def _filled(buf) -> int:
    return buf.buffer_size if buf.full else buf.pos


def capture(model) -> dict[str, Any]:
    """The model's training state (module docstring); arrays are copies."""
    import torch as th

    state_dicts, tensors = model._get_torch_save_params()
    torch_state: dict[str, Any] = {}
    for name in state_dicts:
        obj = _get(model, name)
        if isinstance(obj, th.optim.Optimizer):
            torch_state[name] = {"optimizer": _optimizer_state(obj)}
        else:
            torch_state[name] = {"module": {k: _numpy(v) for k, v in obj.state_dict().items()}}
    for name in tensors:
        torch_state[name] = {"tensor": _numpy(_get(model, name))}
    buf = model.replay_buffer
    n = _filled(buf)
    fields = {f: getattr(buf, f)[:n].copy() for f in BUFFER_FIELDS if getattr(buf, f, None) is not None}
    keys, pos, has_gauss, gauss = np.random.get_state()[1:]
    py_version, py_state, py_gauss = random.getstate()
    noise = model.action_noise
    return {
        "torch": torch_state,
        "replay_buffer": {"pos": int(buf.pos), "full": bool(buf.full), "rows": n, "fields": fields},
        "counters": {k: int(getattr(model, k)) for k in COUNTERS},
        "last": {k: (None if getattr(model, k) is None else np.array(getattr(model, k))) for k in LAST},
        "action_noise": None if noise is None else {"noise_prev": np.array(noise.noise_prev)},
        "rng": {"torch": _numpy(th.get_rng_state()),
                "numpy": {"keys": np.array(keys), "pos": int(pos), "has_gauss": int(has_gauss),
                          "cached_gaussian": float(gauss)},
                "python": {"version": py_version, "state": list(py_state), "gauss_next": py_gauss},
                "action_space": model.action_space.np_random.bit_generator.state},
    }


def restore(model, state: dict[str, Any]) -> None:
    """Write ``capture``'s ``state`` back into ``model`` (built with the same arguments)."""
    import torch as th

    state_dicts, tensors = model._get_torch_save_params()
    if sorted(state["torch"]) != sorted([*state_dicts, *tensors]):
        raise ValueError(f"the checkpoint holds torch state {sorted(state['torch'])}, this model "
                         f"{sorted([*state_dicts, *tensors])}: not the same algorithm or settings")
    for name in state_dicts:
        obj, saved = _get(model, name), state["torch"][name]
        if "optimizer" in saved:
            _load_optimizer(obj, saved["optimizer"])
        else:
            obj.load_state_dict({k: th.from_numpy(np.array(v)) for k, v in saved["module"].items()})
    with th.no_grad():
        for name in tensors:
            _get(model, name).copy_(th.from_numpy(np.array(state["torch"][name]["tensor"])))
    buf, saved = model.replay_buffer, state["replay_buffer"]
    n = int(saved["rows"])
    for f, arr in saved["fields"].items():
        target = getattr(buf, f)
        if arr.shape[1:] != target.shape[1:] or n > target.shape[0] or arr.shape[0] != n:
            raise ValueError(f"replay buffer field {f} has shape {arr.shape}, this model's {target.shape}")
        target[:n] = arr
    buf.pos, buf.full = int(saved["pos"]), bool(saved["full"])
    for k in COUNTERS:
        setattr(model, k, int(state["counters"][k]))
    for k in LAST:
        v = state["last"][k]
        setattr(model, k, None if v is None else np.array(v))
    if state["action_noise"] is not None:
        model.action_noise.noise_prev = np.array(state["action_noise"]["noise_prev"])
    rng = state["rng"]
    th.set_rng_state(th.from_numpy(np.array(rng["torch"], dtype=np.uint8)))
    g = rng["numpy"]
    np.random.set_state(("MT19937", np.array(g["keys"], dtype=np.uint32), g["pos"], g["has_gauss"],
                         g["cached_gaussian"]))
    p = rng["python"]
    random.setstate((p["version"], tuple(p["state"]), p["gauss_next"]))
    model.action_space.np_random.bit_generator.state = rng["action_space"]
