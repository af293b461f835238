"""The residual environment with a zero action is the paper's controller: same trace hash as
biped.run (and so as `biped run`). Run: python python/examples/residual_zero.py [PRESET]"""

import sys

import numpy as np

import biped
from biped.gym import WalkerEnv

preset = sys.argv[1] if len(sys.argv) > 1 else "paper"
env = WalkerEnv(preset, duration=10.0, residual=True)
obs, info = env.reset(seed=0)
total = 0.0
while True:
    obs, reward, terminated, truncated, info = env.step(np.zeros(4))
    total += reward
    if terminated or truncated:
        break
sets = [f"seed={info['terrain_seed']}"] if info["terrain_seed"] is not None else []
reference = biped.run(preset, duration=10.0, sets=sets).trace_hash
print(f"env:        {info['trace_hash']}  ({info['time']:.3f} s, return {total:.1f})")
print(f"biped.run:  {reference}")
print("same walk" if info["trace_hash"] == reference else "DIFFERENT")
sys.exit(0 if info["trace_hash"] == reference else 1)
