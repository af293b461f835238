"""A Gymnasium environment of the biped: ``biped.gym.WalkerEnv``, registered as
``Biped-Walker-v0`` when this module is imported (``gymnasium.make("biped.gym:Biped-Walker-v0")``
imports it).

One environment step is ``frame_skip`` control periods of the preset (1 ms each for the
built-in presets), the action held over them.

Action
    Four joint torques in role order ``[τst1, τst2, τsw2, τsw1]`` (support knee, support hip,
    swing hip, swing knee; N·m), each in ``[-τ_max, τ_max]``. With ``residual=True`` they are
    added to the paper's controller's torques (the sum limited to ±τ_max): a zero action is
    then exactly the paper's controller, bit for bit.

Observation (float64)
    ``q`` (7: x_c, y_c, θst0, θst1, θst2, θsw2, θsw1; the base is the support foot, the roles
    swap at each touchdown), ``q̇`` (7), the contact forces on the support and swing feet
    (4: fx_st, fy_st, fx_sw, fy_sw, world, N) and the terrain height at each distance of
    ``ahead`` in front of the hip, relative to the support foot (default 0.1 … 0.8 m, 8 values).

Reward, per step
    ``alive_bonus + speed_weight · exp(-((v - v_des) / speed_scale)²)
    - torque_weight · mean((τ / τ_max)²)``, with v the hip's mean forward speed over the step,
    v_des the preset's desired MSM speed (``vdes``) and τ the applied torques; no alive bonus
    on the step that falls.

Episodes
    ``terminated`` when the walker falls (the core's fall criteria: hip too low, torso beyond
    its bound, a knee or the torso touching the ground, no step for 3 s, numerical divergence);
    ``truncated`` at ``duration``. ``reset(seed=…)`` draws the terrain from the preset's
    family: a new random-steps seed for a ``steps`` terrain (``rough-steps``); flat ground,
    slopes and eq. (25) are single profiles and stay as they are.
"""

from __future__ import annotations

import math
from typing import Any, Dict, Optional, Sequence, Tuple

import gymnasium
import numpy as np
from gymnasium import spaces

from . import Sets, Walk, _sets, value

#: Largest seed drawn for a random-steps terrain (any whole number up to 2⁵³ is valid).
_MAX_SEED = 2**31 - 1
DEFAULT_AHEAD = tuple(round(0.1 * k, 1) for k in range(1, 9))


class WalkerEnv(gymnasium.Env):
    """The biped as a Gymnasium environment (see the module's documentation)."""

    metadata: Dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        preset: str = "paper",
        sets: Sets = None,
        duration: float = 20.0,
        residual: bool = False,
        frame_skip: int = 1,
        ahead: Sequence[float] = DEFAULT_AHEAD,
        alive_bonus: float = 0.1,
        speed_weight: float = 1.0,
        speed_scale: float = 0.1,
        torque_weight: float = 0.01,
        render_mode: Optional[str] = None,
    ):
        if render_mode is not None:
            raise ValueError("WalkerEnv draws nothing: render_mode must be None (biped run --video renders walks)")
        if int(frame_skip) != frame_skip or frame_skip < 1:
            raise ValueError(f"frame_skip must be a whole number >= 1, got {frame_skip}")
        self.preset = preset
        self.sets = _sets(sets)
        self.duration = float(duration)
        self.residual = bool(residual)
        self.frame_skip = int(frame_skip)
        self.ahead = [float(a) for a in ahead]
        self.alive_bonus = float(alive_bonus)
        self.speed_weight = float(speed_weight)
        self.speed_scale = float(speed_scale)
        self.torque_weight = float(torque_weight)
        self._random_terrain = value(preset, "terrain", self.sets) == "steps"
        # Checks the preset, the sets and the duration now, with the core's message.
        self._walk = Walk(preset, self.sets, self.duration)
        tau = self._walk.torque_limit
        self.action_space = spaces.Box(-tau, tau, shape=(4,), dtype=np.float64)
        n = 18 + len(self.ahead)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(n,), dtype=np.float64)
        self.terrain_seed: Optional[int] = None

    def _obs(self) -> np.ndarray:
        return np.asarray(self._walk.observation(self.ahead), dtype=np.float64)

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        super().reset(seed=seed)
        sets = list(self.sets)
        if self._random_terrain:
            self.terrain_seed = int(self.np_random.integers(1, _MAX_SEED))
            sets.append(f"seed={self.terrain_seed}")
        self._walk = Walk(self.preset, sets, self.duration)
        return self._obs(), self._info()

    def _info(self) -> Dict[str, Any]:
        w = self._walk
        return {
            "time": w.time,
            "hip_x": w.hip[0],
            "trace_hash": w.trace_hash,
            "fall_reason": w.fall_reason,
            "terrain_seed": self.terrain_seed,
        }

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        w = self._walk
        a = np.asarray(action, dtype=np.float64).reshape(4).tolist()
        obs, dx, dt, cost, _ = w.advance(a, self.residual, self.frame_skip, self.ahead)
        fallen = w.fallen
        v = dx / dt if dt > 0 else 0.0
        reward = self.speed_weight * math.exp(-(((v - w.v_des) / self.speed_scale) ** 2))
        reward -= self.torque_weight * cost
        if not fallen:
            reward += self.alive_bonus
        truncated = (not fallen) and w.samples >= w.samples_end
        info = self._info()
        info["speed"] = v
        return np.asarray(obs, dtype=np.float64), float(reward), fallen, truncated, info


def register_envs() -> None:
    """Registers ``Biped-Walker-v0`` (done when this module is imported)."""
    if "Biped-Walker-v0" not in gymnasium.registry:
        gymnasium.register(id="Biped-Walker-v0", entry_point="biped.gym:WalkerEnv")


register_envs()
