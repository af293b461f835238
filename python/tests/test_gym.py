"""The Gymnasium environment: Gymnasium's own checker, the residual env with a zero action is the
paper's controller (same trace hash as biped.run), terrain drawn per seed, falls terminate."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import biped
from biped.gym import WalkerEnv


@pytest.mark.parametrize(
    "kwargs",
    [{}, {"residual": True}, {"preset": "rough-steps", "frame_skip": 5, "duration": 2.0}],
)
def test_check_env_passes(kwargs):
    env = WalkerEnv(**kwargs)
    check_env(env, skip_render_check=True)


def test_registered_and_made_by_id():
    env = gymnasium.make("Biped-Walker-v0", duration=1.0)
    obs, info = env.reset(seed=3)
    assert obs.shape == env.observation_space.shape == (26,)
    assert info["time"] == 0.0


@pytest.mark.parametrize("preset", ["paper", "rough-steps"])
def test_zero_residual_is_the_papers_controller(preset):
    duration = 3.0
    env = WalkerEnv(preset, duration=duration, residual=True)
    _, info = env.reset(seed=11)
    sets = [f"seed={info['terrain_seed']}"] if info["terrain_seed"] is not None else []
    zero = np.zeros(4)
    steps = 0
    while True:
        _, reward, terminated, truncated, info = env.step(zero)
        steps += 1
        assert np.isfinite(reward)
        if terminated or truncated:
            break
    assert truncated and not terminated
    assert steps == round(duration / 1e-3)
    assert info["trace_hash"] == biped.run(preset, duration=duration, sets=sets).trace_hash


def test_a_nonzero_residual_changes_the_walk():
    env = WalkerEnv(duration=0.5, residual=True)
    env.reset(seed=0)
    for _ in range(500):
        _, _, _, truncated, info = env.step(np.array([0.0, 5.0, 0.0, 0.0]))
    assert truncated
    assert info["trace_hash"] != biped.run("paper", duration=0.5).trace_hash


def test_reset_draws_the_terrain_from_the_family():
    env = WalkerEnv("rough-steps")
    o1, i1 = env.reset(seed=1)
    o1b, i1b = env.reset(seed=1)
    o2, i2 = env.reset(seed=2)
    assert i1["terrain_seed"] == i1b["terrain_seed"] != i2["terrain_seed"]
    assert np.array_equal(o1, o1b)
    heights = slice(18, 26)
    assert not np.array_equal(o1[heights], o2[heights])
    # Eq. 25 is one profile: the seed changes nothing there.
    env = WalkerEnv("paper")
    assert env.reset(seed=1)[1]["terrain_seed"] is None


def test_no_torques_fall_and_terminate():
    env = WalkerEnv(duration=5.0)
    env.reset(seed=0)
    for _ in range(5000):
        _, reward, terminated, truncated, info = env.step(np.zeros(4))
        if terminated or truncated:
            break
    assert terminated and not truncated
    assert info["fall_reason"]
    assert np.isfinite(reward)


def test_bad_settings_raise_value_error():
    with pytest.raises(ValueError, match="nokey"):
        WalkerEnv(sets=["nokey=1"])
    with pytest.raises(ValueError, match="frame_skip"):
        WalkerEnv(frame_skip=0)
    env = WalkerEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan, 0, 0, 0]))
