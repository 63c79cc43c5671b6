"""pneu.BatchBench and the Gymnasium environments on it."""

from __future__ import annotations

import numpy as np
import pytest

import pneu


def test_batch_lanes_are_independent_and_match_simulate():
    b = pneu.BatchBench("abry16_realistic", 8, threads=2)
    assert b.command_names == ["voltage_p_v", "voltage_n_v"] and b.sample_period_s == 0.002
    obs0 = b.reset(seed=5)
    assert obs0.shape == (8, 11) and b.observation_names[9] == "kpneu_n_per_m"
    # lane i opens P by i*0.1 V and N the other way: a force toward +y growing with i
    cmd = np.array([[5.0 + 0.1 * i, 5.0 - 0.1 * i] for i in range(8)])
    for _ in range(100):
        obs, status = b.step(cmd)
    assert obs is obs0  # the same array, written in place (no copies)
    assert (status == 0).all()
    y = obs[:, 4].copy()
    # inside the spools' overlap (6 % of the 5 V half span: 0.3 V) the valves pass only their
    # leakage and the piston stays put; beyond it, more offset moves it further toward +y
    assert (y[:3] == 0.0).all(), y
    assert np.all(np.diff(y[3:]) > 0) and y[4] > 1e-3, y
    # lane 3 alone, seeded as lane 3 of the batch was, is the same bit for bit
    one = pneu.BatchBench("abry16_realistic", 1)
    one.reset(seed=5 + 3)
    for _ in range(100):
        o1, _ = one.step(cmd[3:4])
    assert np.array_equal(o1[0], obs[3])


def test_batch_shapes_are_strict_sizes_bounded_and_read_only_arrays_survive():
    # issue 35: (2, n) and flat (2n,) commands were reshaped to (n, 2), sending commands to
    # the wrong lanes; a read-only observation array raised PanicException; n = 1e8 aborted
    b = pneu.BatchBench("abry16_realistic", 4)
    b.reset()
    for bad in (np.full((2, 4), 5.0), np.full(8, 5.0), np.full((4, 2, 1), 5.0)):
        with pytest.raises(ValueError, match=r"commands must have shape \(n, 2\) = \(4, 2\).*got"):
            b.step(bad)
    for bad in (np.zeros(3), np.zeros((4, 1))):
        with pytest.raises(ValueError, match=r"force_n must be a scalar or of shape \(4,\)"):
            b.step(np.full((4, 2), 5.0), force_n=bad)
    with pytest.raises(ValueError, match=r"position_m must be a scalar or of shape \(4,\)"):
        b.reset(position_m=np.zeros((4, 1)))
    # the binding is as strict as the wrapper
    with pytest.raises(ValueError, match="commands must have shape"):
        b._b.step(np.full((2, 4), 5.0))
    obs, status = b.step(np.full((4, 2), 5.0))
    kept = obs.copy()
    obs.flags.writeable = False
    status.flags.writeable = False
    obs2, status2 = b.step(np.full((4, 2), 6.0))
    assert obs2 is not obs and np.array_equal(obs, kept), "the caller's read-only array is never written"
    assert np.isfinite(obs2).all() and not status2.any()
    b.reset()
    b.reset_lane(0, 1)
    with pytest.raises(ValueError, match="a batch of n = 100000000 benches; at most 1000000"):
        pneu.BatchBench("abry16_realistic", 10**8)


def test_batch_bad_input_is_flagged_or_refused():
    b = pneu.BatchBench("abry16_realistic", 2)
    b.reset()
    obs, status = b.step([[5.0, np.nan], [5.0, 5.0]])
    assert status.tolist() == [1, 0] and np.isfinite(obs).all()
    with pytest.raises(ValueError, match=r"commands must have shape \(n, 2\) = \(2, 2\)"):
        b.step(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="a batch needs n >= 1"):
        pneu.BatchBench("abry16_realistic", 0)
    with pytest.raises(ValueError, match=r"position_m = 0.1 must be inside the stroke"):
        b.reset(position_m=0.1)


import gymnasium


@pytest.mark.filterwarnings("ignore:.*symmetric and normalized space:UserWarning")
def test_stiffness_env_passes_the_gymnasium_checker():
    from gymnasium.utils.env_checker import check_env

    from pneu.gym import StiffnessEnv

    # the action space is the valve voltages in V (SI, as the docs promise), which the checker
    # only recommends normalising
    check_env(StiffnessEnv(), skip_render_check=True)


def _random_rollout(seed: int, steps: int, n: int) -> tuple[np.ndarray, float, int]:
    from pneu.gym import StiffnessVectorEnv

    env = StiffnessVectorEnv(n, max_steps=200)
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    total, episodes, trace = 0.0, 0, []
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        assert np.isfinite(obs).all() and np.isfinite(r).all()
        assert np.isfinite(info["kpneu_n_per_m"]).all()
        total += float(r.sum())
        episodes += int((term | trunc).sum())
        trace.append(obs[0].copy())
    return np.array(trace), total, episodes


def test_random_policy_runs_1e5_steps_finite_and_reproducible():
    # 64 environments x 1563 steps = 1.0e5 environment steps, twice with one seed
    a, ra, ea = _random_rollout(7, 1563, 64)
    b, rb, eb = _random_rollout(7, 1563, 64)
    assert np.array_equal(a, b) and ra == rb and ea == eb
    # 200-step episodes: each environment finishes at least 1563 // 201 = 7 of them
    assert ea >= 7 * 64
    # another seed gives another rollout; compared over the same 50 steps, the first 50
    # steps of seed 7 being those of its long run
    a50, ra50, _ = _random_rollout(7, 50, 64)
    c, rc, _ = _random_rollout(8, 50, 64)
    assert np.array_equal(a50, a[:50])
    assert not np.array_equal(c, a50) and rc != ra50


def test_env_refuses_a_position_scale_that_overflows_the_reward():
    from pneu.gym import StiffnessEnv

    for bad in (1e-300, 0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match=r"position_scale_m = .* must be in \[1e-9, 1e3\] m"):
            StiffnessEnv(position_scale_m=bad)


def test_env_reward_is_zero_on_target_and_terminates_at_the_stroke_end():
    from pneu.gym import StiffnessEnv

    env = StiffnessEnv(position_range=0.0)
    obs, info = env.reset(seed=0)
    assert obs[4] == 0.0
    # on position (yd = 0 at rest): the reward is the stiffness term alone, ln(Kpneu/Kd)^2
    _, r, _, _, info = env.step([5.0, 5.0])
    assert r == pytest.approx(-np.log(info["kpneu_n_per_m"] / obs[5]) ** 2, rel=1e-6, abs=1e-3)
    # full flow into P, out of N: the piston runs to the +y end and the episode ends there
    for k in range(500):
        _, _, term, trunc, info = env.step([10.0, 0.0])
        if term:
            break
    assert term and not trunc and info["position_m"] > 0.024
    with pytest.raises(ValueError, match="not 'on_off'"):
        StiffnessEnv("zheng16_onoff")
