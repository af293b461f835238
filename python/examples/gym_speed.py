"""Steps per second of biped.gym.WalkerEnv (one step = one 1-ms control period of 10 physics
steps). Run: python python/examples/gym_speed.py"""

import time

import gymnasium
import numpy as np

import biped.gym  # noqa: F401  (registers Biped-Walker-v0)


def measure(env, steps=20000):
    env.reset(seed=0)
    a = np.zeros(4)
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - t0)


for label, kwargs in [
    ("WalkerEnv(residual=True)", dict(residual=True)),
    ("WalkerEnv(residual=True, frame_skip=10)", dict(residual=True, frame_skip=10)),
]:
    raw = biped.gym.WalkerEnv(**kwargs)
    made = gymnasium.make("Biped-Walker-v0", **kwargs)
    print(f"{label}: {measure(raw):,.0f} steps/s; through gymnasium.make (checker wrappers): {measure(made):,.0f} steps/s")
