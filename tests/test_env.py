"""The gymnasium environment: conventions, spaces, rewards, episodes, rendering, vector envs."""

from __future__ import annotations

import math
import subprocess
import sys
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import sim
from bezier_ik import Capsule, clearance
from bezier_ik.chain import link_lengths
from bezier_ik.obstacles import point_segment_distance
from sim.gym.env import OBSTACLE_FEATURES, PlanarArmReachEnv, human_render_available
from sim.gym.policy import SolverPolicy

# Policy mechanics are tested with a baseline that has no modes of its own; the Bezier solver
# is tested where the shared brief asks for it ("once": solve, then let the servos carry it).
BASELINE = "fabrik"


@pytest.fixture
def env():
    environment = PlanarArmReachEnv()
    yield environment
    environment.close()


def run_episode(env, policy, *, seed, options=None, max_steps=200):
    obs, info = env.reset(seed=seed, options=options)
    for step in range(1, max_steps + 1):
        obs, reward, terminated, truncated, info = env.step(policy(obs, info))
        if terminated or truncated:
            return step, terminated, info
    return max_steps, False, info


def test_check_env_passes_on_the_unwrapped_env():
    environment = gymnasium.make(sim.ENV_ID)
    with warnings.catch_warnings():
        # The checker recommends normalised, bounded boxes; ours are radians, like reacher's.
        warnings.simplefilter("ignore", UserWarning)
        check_env(environment.unwrapped, skip_render_check=True)
    environment.close()


def test_make_works_in_a_fresh_process():
    code = (
        "import gymnasium\n"
        "env = gymnasium.make('sim:BezierIK/PlanarArmReach-v0')\n"
        "obs, info = env.reset(seed=0)\n"
        "obs, *_ = env.step(env.action_space.sample())\n"
        "print(env.spec.max_episode_steps, obs.shape)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=False
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split()[0] == "200"


def test_human_mode_is_listed_only_where_a_window_can_open():
    environment = PlanarArmReachEnv()
    modes = environment.metadata["render_modes"]
    environment.close()
    assert {"rgb_array", "depth_array", "rgbd_tuple"} <= set(modes)
    assert ("human" in modes) == human_render_available()
    if not human_render_available():
        with pytest.raises(ValueError, match="human"):
            PlanarArmReachEnv(render_mode="human")


def test_spaces_follow_the_actuators_and_the_slot_count():
    joints = [(0.0, 0.0), (0.0, 1.5), (0.0, 2.5), (0.0, 3.0)]
    environment = PlanarArmReachEnv(joints, obstacle_slots=2)
    n = 3
    assert environment.action_space.shape == (n,)
    assert environment.action_space.dtype == np.float32
    np.testing.assert_allclose(
        environment.action_space.low, environment.model.actuator_ctrlrange[:, 0], rtol=1e-6
    )
    np.testing.assert_allclose(
        environment.action_space.high, environment.model.actuator_ctrlrange[:, 1], rtol=1e-6
    )
    assert environment.observation_space.shape == (2 * n + 6 + OBSTACLE_FEATURES * 2,)
    obstacle = Capsule((1.5, 1.0), (2.0, 1.2), 0.2)
    obs, info = environment.reset(seed=0, options={"target": (1.0, 2.0), "obstacles": [obstacle]})
    assert environment.observation_space.contains(obs)
    np.testing.assert_allclose(obs[2 * n : 2 * n + 2], info["chain"][-1])
    np.testing.assert_allclose(obs[2 * n + 2 : 2 * n + 4], (1.0, 2.0))
    np.testing.assert_allclose(obs[2 * n + 4 : 2 * n + 6], info["chain"][-1] - (1.0, 2.0))
    slots = obs[2 * n + 6 :].reshape(2, OBSTACLE_FEATURES)
    np.testing.assert_allclose(slots[0], (1.5, 1.0, 2.0, 1.2, 0.2, 1.0))
    np.testing.assert_array_equal(slots[1], np.zeros(OBSTACLE_FEATURES))
    np.testing.assert_allclose(link_lengths(info["chain"]), (1.5, 1.0, 0.5))
    environment.close()


def test_action_of_the_wrong_shape_is_refused_with_the_expected_shape(env):
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(5,\).*got shape \(3,\)"):
        env.step(np.zeros(3))


def test_bad_reset_options_are_refused(env):
    with pytest.raises(ValueError, match="unknown key"):
        env.reset(options={"goal": (1, 1)})
    too_many = [Capsule.disc((2.0, 2.0 + k), 0.1) for k in range(4)]
    with pytest.raises(ValueError, match="at most obstacle_slots=3"):
        env.reset(options={"obstacles": too_many})


def test_same_seed_gives_the_same_episode():
    def trajectory(seed):
        environment = PlanarArmReachEnv(reset_noise_scale=0.05)
        obs, info = environment.reset(seed=seed)
        environment.action_space.seed(seed)
        rows = [obs]
        for _ in range(20):
            obs, reward, *_ = environment.step(environment.action_space.sample())
            rows.append(np.append(obs, reward))
        environment.close()
        return np.concatenate(rows), info["obstacles"]

    first, obstacles = trajectory(7)
    again, obstacles_again = trajectory(7)
    other, _ = trajectory(8)
    np.testing.assert_array_equal(first, again)
    assert obstacles == obstacles_again
    assert not np.array_equal(first, other)


def test_drawn_targets_and_obstacles_keep_their_distribution(env):
    reach = env.reach
    start = None
    for seed in range(40):
        _, info = env.reset(seed=seed)
        start = info["chain"] if start is None else start
        target = info["target"]
        assert 0.2 * reach - 1e-9 <= math.hypot(*target) <= 0.95 * reach + 1e-9
        assert target[1] >= info["floor_height"] + 0.1 - 1e-12
        assert 0 <= len(info["obstacles"]) <= 3
        for ob in info["obstacles"]:
            keep = ob.radius + info["link_radius"] + 0.1
            assert point_segment_distance(np.zeros(2), ob.a, ob.b) >= keep - 1e-9
            assert point_segment_distance(target, ob.a, ob.b) >= keep - 1e-9
            assert clearance(start, (ob,), info["link_radius"]) >= 0.1 - 1e-9
            assert min(ob.a[1], ob.b[1]) - ob.radius >= info["floor_height"]


def test_reward_terms_sum_to_the_reward(env):
    env.reset(seed=1)
    env.action_space.seed(1)
    for _ in range(10):
        _, reward, terminated, _, info = env.step(env.action_space.sample())
        terms = info["reward_dist"] + info["reward_collision"] + info["reward_ctrl"]
        assert reward == pytest.approx(terms, abs=1e-12)
        assert info["reward_dist"] == pytest.approx(-info["distance"])
        assert info["reward_collision"] == (-10.0 if info["collided"] else 0.0)
        if terminated:
            break


def test_the_observation_holds_each_block_where_the_table_says(env):
    obstacles = [Capsule((1.5, 1.0), (2.0, 1.2), 0.2), Capsule.disc((-2.0, 2.0), 0.15)]
    env.reset(seed=0, options={"target": (1.0, 2.0), "obstacles": obstacles})
    obs, *_ , info = env.step(np.array([0.5, -0.4, 0.3, 0.2, -0.1], dtype=np.float32))
    n, data = 5, env.unwrapped.data
    assert np.abs(data.qvel).min() > 1e-3  # moving: joint angles and speeds differ
    np.testing.assert_array_equal(obs[:n], data.qpos)
    np.testing.assert_array_equal(obs[n : 2 * n], data.qvel)
    np.testing.assert_array_equal(obs[2 * n : 2 * n + 2], info["chain"][-1])
    np.testing.assert_array_equal(obs[2 * n + 2 : 2 * n + 4], (1.0, 2.0))
    np.testing.assert_array_equal(obs[2 * n + 4 : 2 * n + 6], info["chain"][-1] - (1.0, 2.0))
    slots = obs[2 * n + 6 :].reshape(3, OBSTACLE_FEATURES)
    np.testing.assert_array_equal(slots[0], (1.5, 1.0, 2.0, 1.2, 0.2, 1.0))
    np.testing.assert_array_equal(slots[1], (-2.0, 2.0, -2.0, 2.0, 0.15, 1.0))
    np.testing.assert_array_equal(slots[2], np.zeros(OBSTACLE_FEATURES))


def test_the_scene_shows_the_episodes_target_and_obstacles(env):
    obstacles = [Capsule((1.5, 1.0), (2.0, 1.2), 0.2), Capsule.disc((-2.0, 2.0), 0.15)]
    env.reset(seed=0, options={"target": (1.0, 2.0), "obstacles": obstacles})
    model, data = env.unwrapped.model, env.unwrapped.data
    np.testing.assert_allclose(data.site("target").xpos, [1.0, 0.0, 2.0])
    np.testing.assert_allclose(data.geom("obstacle0").xpos, [1.75, 0.0, 1.1])
    np.testing.assert_allclose(data.geom("obstacle1").xpos, [-2.0, 0.0, 2.0])
    assert model.geom("obstacle1").size[0] == pytest.approx(0.15)
    assert model.geom("obstacle2").contype[0] == 0  # the empty slot collides with nothing


def test_the_control_cost_charges_each_jump_from_the_previous_setpoints():
    environment = PlanarArmReachEnv(reset_noise_scale=0.1, reward_control_weight=0.5)
    _, info = environment.reset(seed=3, options={"obstacles": []})
    start = environment.unwrapped.data.qpos.copy()
    assert np.abs(start).max() > 0.01  # the noisy reset pose, not zero
    actions = [start, start + 0.2, start + 0.2, start - 0.1]
    previous = start
    for action in actions:
        *_, info = environment.step(action.astype(np.float32))
        expected = -0.5 * float(np.sum((action.astype(np.float32) - previous) ** 2))
        assert info["reward_ctrl"] == pytest.approx(expected, rel=1e-6, abs=1e-12)
        previous = action.astype(np.float32).astype(float)
    environment.close()


def test_steps_under_random_setpoints_raise_no_mujoco_warning(env):
    env.reset(seed=2, options={"obstacles": []})
    env.action_space.seed(2)
    for _ in range(30):
        *_, info = env.step(env.action_space.sample())
        assert info["warnings"] == 0
        assert np.all(np.isfinite(info["chain"]))


def test_a_collision_terminates_the_episode_and_is_penalised():
    # Turning the base 0.6 rad counter-clockwise sweeps the straight arm through this disc.
    obstacle = Capsule.disc((-1.3, 1.9), 0.2)
    action = np.array([0.6, 0.0, 0.0, 0.0, 0.0], dtype=np.float32)
    for terminate in (True, False):
        environment = PlanarArmReachEnv(terminate_on_collision=terminate)
        environment.reset(seed=0, options={"target": (3.0, 3.0), "obstacles": [obstacle]})
        for _ in range(50):
            _, reward, terminated, _, info = environment.step(action)
            if info["collided"]:
                break
        assert info["collided"]
        assert info["collision_kind"] == "obstacle"
        assert info["reward_collision"] == -info["collision_penalty"] < -10.0
        assert terminated is terminate
        environment.close()


def test_folding_the_arm_onto_itself_is_a_self_collision(env):
    env.reset(seed=0, options={"target": (3.0, 3.0), "obstacles": []})
    for _ in range(60):
        *_, terminated, _, info = env.step(np.array([0, 0, 2.6, 2.6, 2.6], dtype=np.float32))
        if info["collided"]:
            break
    assert info["collided"] and terminated
    assert info["collision_kind"] == "self"


def test_collisions_shallower_than_collision_depth_do_not_count():
    # The sweep of test_a_collision_terminates_the_episode_and_is_penalised, counted at 1.0.
    environment = PlanarArmReachEnv(collision_depth=1.0)
    obstacle = Capsule.disc((-1.3, 1.9), 0.2)
    environment.reset(seed=0, options={"target": (3.0, 3.0), "obstacles": [obstacle]})
    for _ in range(50):
        *_, info = environment.step(np.array([0.6, 0.0, 0.0, 0.0, 0.0], dtype=np.float32))
        assert not info["collided"] and info["collision_kind"] == ""
    environment.close()


def test_setpoints_outside_the_range_are_counted_on_either_side(env):
    env.reset(seed=0, options={"obstacles": []})
    low, high = env.action_space.low, env.action_space.high
    for action, count in [(np.zeros(5), 0), (high + 0.1, 5), (low - 0.1, 5)]:
        *_, info = env.step(action.astype(np.float32))
        assert info["out_of_range"] == count
    mixed = np.array([low[0] - 0.1, 0.0, high[2] + 0.1, 0.0, 0.0], dtype=np.float32)
    *_, info = env.step(mixed)
    assert info["out_of_range"] == 2


def test_settled_needs_the_tip_on_target_and_the_joints_at_rest():
    environment = PlanarArmReachEnv(settle_speed=1e-4, terminate_on_reach=False)
    home_tip = (0.0, 5.0)
    environment.reset(seed=0, options={"target": home_tip, "obstacles": []})
    *_, terminated, _, info = environment.step(np.zeros(5, dtype=np.float32))
    assert info["settled"] and not terminated  # at rest on the target; no termination asked
    spin = np.zeros(5)
    spin[4] = 0.3
    environment.unwrapped.set_state(np.zeros(5), spin)  # on the target, but turning
    *_, info = environment.step(np.zeros(5, dtype=np.float32))
    assert info["distance"] <= environment.unwrapped.reach_tolerance
    assert np.abs(environment.unwrapped.data.qvel).max() > 1e-4
    assert not info["settled"]
    environment.close()


def test_reaching_terminates_only_when_asked():
    for terminate in (True, False):
        environment = PlanarArmReachEnv(terminate_on_reach=terminate)
        environment.reset(seed=0, options={"target": (0.0, 5.0), "obstacles": []})
        *_, terminated, _, info = environment.step(np.zeros(5, dtype=np.float32))
        assert info["settled"] and terminated is terminate
        environment.close()


def test_drawn_targets_are_uniform_by_area_over_the_annulus(env):
    # target_distance (0.2, 0.95) of a reach of 5; the floor cut keeps the upper half plane,
    # which leaves the distance distribution as it is.
    lo, hi = 0.2 * env.reach, 0.95 * env.reach
    median = math.sqrt((lo**2 + hi**2) / 2)  # half the annulus's area lies inside it
    distances = []
    for seed in range(300):
        _, info = env.reset(seed=seed, options={"obstacles": []})
        distances.append(math.hypot(*info["target"]))
    inside = np.mean(np.array(distances) < median)
    assert abs(inside - 0.5) < 0.08  # uniform in distance would put 65 % inside


def test_lying_the_arm_on_the_floor_is_a_floor_collision(env):
    env.reset(seed=0, options={"target": (3.0, 3.0), "obstacles": []})
    action = env.action_space.high * np.array([1, 0, 0, 0, 0], dtype=np.float32)
    for _ in range(100):
        _, _, terminated, _, info = env.step(action)
        if terminated:
            break
    assert info["collision_kind"] == "floor"


@pytest.mark.parametrize("mode", ["once", "track"])
def test_a_solver_policy_reaches_a_seeded_target(env, mode):
    policy = SolverPolicy(BASELINE, mode)
    steps, terminated, info = run_episode(env, policy, seed=0, options={"obstacles": []})
    assert terminated and info["settled"] and not info["collided"]
    assert info["distance"] <= env.reach_tolerance
    assert policy.solves == (1 if mode == "once" else steps)


def test_the_bezier_policy_reaches_seeded_targets(env):
    for seed in range(3):
        policy = SolverPolicy("bezier")
        _, terminated, info = run_episode(env, policy, seed=seed, options={"obstacles": []})
        assert terminated and info["settled"] and not info["collided"], seed


def test_a_once_policy_solves_again_when_the_target_changes(env):
    policy = SolverPolicy(BASELINE)
    run_episode(env, policy, seed=4, options={"obstacles": []})
    first = policy.result
    run_episode(env, policy, seed=5, options={"obstacles": []})
    assert policy.solves == 2
    assert not np.array_equal(first.joints, policy.result.joints)


def test_a_policy_refuses_unknown_solvers_and_modes():
    with pytest.raises(ValueError, match="valid solvers"):
        SolverPolicy("no-such-solver")
    with pytest.raises(ValueError, match="once, track"):
        SolverPolicy(BASELINE, mode="sometimes")


@pytest.mark.parametrize(("mode", "shape"), [("rgb_array", (48, 64, 3)), ("depth_array", (48, 64))])
def test_render_gives_frames_of_the_requested_size(mode, shape):
    environment = PlanarArmReachEnv(render_mode=mode, width=64, height=48)
    environment.reset(seed=0)
    frame = environment.render()
    assert frame.shape == shape
    assert frame.dtype == (np.uint8 if mode == "rgb_array" else np.float32)
    assert np.ptp(frame) > 0
    environment.close()


@pytest.mark.parametrize(
    ("vectorization_mode", "vector_kwargs"),
    [("sync", {}), ("async", {"context": "spawn"})],
)
def test_vector_envs_step_in_sync_and_async_modes(vectorization_mode, vector_kwargs):
    envs = gymnasium.make_vec(
        sim.ENV_ID,
        num_envs=2,
        vectorization_mode=vectorization_mode,
        vector_kwargs=vector_kwargs,
    )
    try:
        obs, info = envs.reset(seed=0)
        assert obs.shape == (2, *envs.single_observation_space.shape)
        assert not np.array_equal(info["target"][0], info["target"][1])
        envs.action_space.seed(0)
        for _ in range(3):
            obs, reward, terminated, truncated, info = envs.step(envs.action_space.sample())
        assert obs.shape[0] == reward.shape[0] == 2
        assert np.all(np.isfinite(obs))
    finally:
        envs.close()


def test_a_plan_policy_reaches_behind_the_papers_obstacle_where_a_jump_collides(env):
    # Fig. 10 a): the straight joint-space move to the collision-free pose sweeps link 5
    # through the disc; the planned path goes around it.
    from bezier_ik.scenes import PAPER_OBSTACLE_SCENES

    scene = PAPER_OBSTACLE_SCENES[0]
    options = {"target": scene.target, "obstacles": list(scene.obstacles)}
    outcome = {}
    for mode in ("once", "plan"):
        policy = SolverPolicy("bezier", mode)
        _, terminated, info = run_episode(env, policy, seed=0, options=options, max_steps=400)
        outcome[mode] = (terminated, info["collided"], info["distance"])
        if mode == "plan":
            assert policy.path is not None and policy.path.planned
    assert outcome["once"][1], "the jump was expected to hit the obstacle"
    terminated, collided, distance = outcome["plan"]
    assert terminated and not collided and distance <= env.reach_tolerance
