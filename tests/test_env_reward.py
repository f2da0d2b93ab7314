"""The env's reward and termination: crashing never pays, clamped control cost, the threshold."""

from __future__ import annotations

import sim  # isort: skip (first: it sets MUJOCO_GL before mujoco is imported)

import math

import gymnasium
import numpy as np
import pytest

from sim.gym.baselines import CrashIntoFloor, HoldStill, rollout
from sim.gym.env import PlanarArmReachEnv
from sim.gym.policy import SolverPolicy
from sim.gym.reward import Reward

# Seeds whose plan policy episode is quick (the planner takes minutes on a few others).
QUICK_SEEDS = (0, 1, 3, 4)


@pytest.fixture
def env():
    environment = gymnasium.make(sim.ENV_ID)
    yield environment
    environment.close()


def test_crash_scores_below_holding_still_below_the_plan_policy_on_seeded_episodes(env):
    crash, hold, plan = (
        CrashIntoFloor(env.action_space.high),
        HoldStill(),
        SolverPolicy("bezier", "plan"),
    )
    for seed in QUICK_SEEDS:
        crashed, held, planned = (rollout(env, p, seed) for p in (crash, hold, plan))
        assert crashed.collided and crashed.steps < 20, seed
        assert not held.collided and held.steps == 200, seed
        assert planned.settled and not planned.collided, seed
        assert crashed.episode_return < held.episode_return < planned.episode_return, seed


def test_a_crash_scores_below_every_collision_free_episode_whenever_it_happens():
    # Short episodes, so that many of them fit: random setpoints collide at some steps and not
    # at others; the bound must hold for every episode, whatever its length.
    horizon = 25
    environment = gymnasium.make(sim.ENV_ID, max_episode_steps=horizon, horizon=horizon)
    environment.action_space.seed(3)
    free, crashed = [], []
    for seed in range(12):
        _, info = environment.reset(seed=seed, options={"target": (2.0, 3.0)})
        total, collided = 0.0, False
        for _ in range(horizon):
            _, reward, terminated, truncated, info = environment.step(
                environment.action_space.sample()
            )
            total += reward
            collided = collided or info["collided"]
            if terminated or truncated:
                break
        (crashed if collided else free).append(total)
    environment.close()
    assert free and crashed, "the random episodes were expected to include both kinds"
    # The penalty's bound: horizon steps at the worst collision-free cost.
    penalty = info["collision_penalty"]
    assert min(free) >= -(penalty - 10.0)
    assert max(crashed) <= -penalty < min(free)


def test_every_step_costs_at_most_the_bound_the_penalty_is_built_from(env):
    base = env.unwrapped
    _, info = env.reset(seed=5, options={"obstacles": []})
    bound = (info["collision_penalty"] - 10.0) / base.horizon
    env.action_space.seed(5)
    for _ in range(60):
        action = env.action_space.sample() * 3.0  # far outside the box as well
        _, reward, terminated, _, info = env.step(action)
        if not info["collided"]:
            assert -bound <= reward <= 0.0
        if terminated:
            break


def test_the_penalty_grows_with_the_target_distance_and_the_horizon():
    near, far = (0.0, 2.0), (4.0, 1.0)
    penalties = {}
    for horizon in (50, 200):
        environment = PlanarArmReachEnv(horizon=horizon)
        for target in (near, far):
            _, info = environment.reset(seed=0, options={"target": target})
            penalties[horizon, target] = info["collision_penalty"]
        environment.close()
    span = np.diff(PlanarArmReachEnv().model.actuator_ctrlrange, axis=1).ravel()
    c_near = 5.0 + math.hypot(*near) + 0.01 * float(span @ span)
    assert penalties[200, near] == pytest.approx(10.0 + 200 * c_near)
    assert penalties[50, near] == pytest.approx(10.0 + 50 * c_near)
    assert penalties[200, far] > penalties[200, near]


def test_control_cost_is_bounded_under_absurd_actions_and_charges_what_was_applied(env):
    env.reset(seed=0, options={"obstacles": []})
    low, high = env.unwrapped.model.actuator_ctrlrange.T
    bound = 0.01 * float((high - low) @ (high - low))
    _, reward, _, _, info = env.step(np.full(5, 1e30))
    assert math.isfinite(reward) and -bound <= info["reward_ctrl"] <= 0.0
    np.testing.assert_allclose(info["reward_ctrl"], -0.01 * float(high @ high))
    assert info["out_of_range"] == 5
    # 1e30 was applied as `high`: asking for `high` now changes nothing.
    *_, info = env.step(high)
    assert info["reward_ctrl"] == 0.0 and info["out_of_range"] == 0
    *_, info = env.step(np.full(5, -1e30))
    np.testing.assert_allclose(info["reward_ctrl"], -0.01 * float((high - low) @ (high - low)))


def test_the_first_step_is_charged_from_the_reset_pose(env):
    env.reset(seed=0, options={"obstacles": []})
    action = np.array([0.1, -0.2, 0.0, 0.0, 0.3])
    *_, info = env.step(action)
    np.testing.assert_allclose(info["reward_ctrl"], -0.01 * float(action @ action))


def test_negative_weights_and_a_zero_horizon_are_refused():
    for name in ("reward_dist_weight", "reward_control_weight", "reward_collision_weight"):
        with pytest.raises(ValueError, match=name):
            PlanarArmReachEnv(**{name: -1.0})
    with pytest.raises(ValueError, match="horizon"):
        PlanarArmReachEnv(horizon=0)


def test_an_episode_longer_than_the_horizon_warns_once():
    environment = PlanarArmReachEnv(horizon=3)
    environment.reset(seed=0)
    with pytest.warns(UserWarning, match="horizon=3") as caught:
        for _ in range(6):
            environment.step(np.zeros(5))
    assert len([w for w in caught if "horizon" in str(w.message)]) == 1
    environment.close()


def test_the_horizon_warning_comes_at_the_first_step_past_it_counted_per_episode():
    import warnings

    reward = Reward(weights=(1.0, 0.01, 10.0), horizon=3, reach=5.0, base=(0, 0), box=[(-1, 1)])

    def horizon_warnings(steps):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            for _ in range(steps):
                reward.step(0.0, False, reward.clamp([0.0]))
        return [w for w in caught if "horizon=3" in str(w.message)]

    for _ in range(2):  # an episode of exactly the horizon, twice: the count starts anew
        reward.start((1.0, 1.0), [0.0])
        assert horizon_warnings(3) == []
    assert len(horizon_warnings(1)) == 1  # the fourth step of this episode
    assert horizon_warnings(3) == []  # once per env


def test_reward_threshold_lies_between_holding_still_and_the_plan_policy(env):
    threshold = gymnasium.spec(sim.ENV_ID).reward_threshold
    assert threshold == sim.gym.REWARD_THRESHOLD
    held = [rollout(env, HoldStill(), seed).episode_return for seed in QUICK_SEEDS]
    plan = SolverPolicy("bezier", "plan")
    planned = [rollout(env, plan, seed).episode_return for seed in QUICK_SEEDS]
    assert np.mean(held) < threshold < np.mean(planned)


def test_reward_terms_are_never_positive():
    reward = Reward(weights=(1.0, 0.01, 10.0), horizon=10, reach=5.0, base=(0, 0), box=[(-1, 1)])
    reward.start((1.0, 1.0), [0.0])
    terms = reward.step(0.0, False, reward.clamp([0.0]))
    assert terms == {"reward_dist": -0.0, "reward_ctrl": -0.0, "reward_collision": 0.0}
    terms = reward.step(2.0, True, reward.clamp([5.0]))
    assert terms["reward_collision"] == -reward.penalty
    assert terms["reward_ctrl"] == pytest.approx(-0.01)
    assert reward.penalty == pytest.approx(10.0 + 10 * (5.0 + math.sqrt(2.0) + 0.04))
