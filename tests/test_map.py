"""bezier-ik map: the grid, the joint-jump measure, the study end to end, panels, npz, the CLI."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from matplotlib.image import imread

from bezier_ik import fabrik, solve
from bezier_ik.chain import forward_kinematics
from bezier_ik.obstacles import clearance
from bezier_ik.scenes import PAPER_JOINTS, PAPER_OBSTACLE_SCENES
from sim.cli import main
from sim.reports.maps import FILES, PANELS, write
from sim.studies.maps import (
    free_targets,
    grid_cells,
    joint_jumps,
    jump_threshold,
    map_scene,
    run_maps,
)

TOTAL = 5.0


def test_grid_cells_are_centres_over_the_square_and_the_disc_holds_the_targets():
    cells = grid_cells(10)
    assert np.allclose(np.diff(cells["x"]), 2 * TOTAL / 10) and cells["x"][0] == -cells["x"][-1]
    assert cells["x"][0] == pytest.approx(-TOTAL + TOTAL / 10)
    gx, gy = np.meshgrid(cells["x"], cells["y"])
    inside = np.hypot(gx, gy) <= TOTAL
    np.testing.assert_array_equal(cells["inside"], inside)
    np.testing.assert_array_equal(cells["targets"], np.column_stack([gx[inside], gy[inside]]))
    assert cells["inside"][5, 9] and not cells["inside"][0, 0]  # [row of y, column of x]
    with pytest.raises(ValueError, match="grid: expected an integer >= 1"):
        grid_cells(0)


def _poses(angles):
    """Poses (g, g, m, 2) of the paper arm from relative angles (g, g, 5)."""
    g = angles.shape[0]
    out = np.empty((g, g, 6, 2))
    for i in range(g):
        for j in range(g):
            out[i, j] = forward_kinematics((0, 0), np.ones(5), angles[i, j])
    return out


def test_joint_jumps_are_the_largest_change_to_a_neighbour():
    g = 6
    angles = np.zeros((g, g, 5))
    angles[..., 2] = np.radians(3.0) * np.arange(g)[None, :]  # 3 deg per column: smooth
    angles[4, 1, 3] = np.radians(40.0)  # one cell folds joint 4 by 40 deg
    inside = np.ones((g, g), dtype=bool)
    inside[0, 0] = False
    jump = joint_jumps(_poses(angles), inside)
    assert math.isnan(jump[0, 0])
    assert jump[2, 3] == pytest.approx(3.0)  # away from the fold: the smooth step
    for cell in [(4, 1), (3, 1), (5, 1), (4, 0), (4, 2)]:  # the fold and its four neighbours
        assert jump[cell] == pytest.approx(40.0), cell
    assert jump[2, 1] == pytest.approx(3.0)  # two rows away: not touched


def test_joint_jumps_wrap_angles_across_pi():
    # The first link points along -x, just above and just below: its direction crosses +-pi.
    angles = np.zeros((2, 2, 5))
    angles[0, 0, 0], angles[0, 1, 0] = math.pi / 2 - 0.01, math.pi / 2 + 0.01
    angles[1, :, 0] = math.pi / 2 - 0.01
    jump = joint_jumps(_poses(angles), np.ones((2, 2), dtype=bool))
    assert jump[0, 0] == pytest.approx(math.degrees(0.02))
    assert jump[1, 0] == pytest.approx(0.0, abs=1e-9)


def test_scenes_are_seeded_and_start_collision_free():
    assert map_scene("none").obstacles == ()
    paper = map_scene("paper")
    assert paper.obstacles == tuple(PAPER_OBSTACLE_SCENES[1].obstacles)
    first, again = map_scene("random:4", seed=3), map_scene("random:4", seed=3)
    assert first == again and first != map_scene("random:4", seed=4)
    assert len(first.obstacles) == 4
    assert clearance(PAPER_JOINTS, first.obstacles, first.link_radius) >= 0.05
    for bad in ("random:0", "random", "paper2", "random:x"):
        with pytest.raises(ValueError, match="expected one of none, paper, random:N"):
            map_scene(bad)


@pytest.fixture(scope="module")
def small_map():
    return run_maps(("bezier", "fabrik"), scene="paper", grid=14, progress=False)


def test_each_cell_holds_the_solvers_answer_for_its_target(small_map):
    cells = small_map["cells"]
    x, y, inside = cells["x"], cells["y"], cells["inside"]
    grids = small_map["maps"]["bezier"]["grids"]
    names = small_map["maps"]["bezier"]["curve_names"]
    scene = PAPER_OBSTACLE_SCENES[1]
    statuses = small_map["settings"]["statuses"]
    for i, j in [(7, 7), (2, 5), (10, 3), (13, 6), (6, 12)]:
        assert inside[i, j]
        kwargs = {"obstacles": scene.obstacles, "link_radius": scene.link_radius}
        ref = solve(PAPER_JOINTS, (x[j], y[i]), **kwargs)
        assert statuses[grids["status"][i, j]] == ref.status.value
        assert names[grids["curve"][i, j]] == ref.curve
        np.testing.assert_allclose(grids["joints"][i, j], ref.joints, atol=1e-12)
        assert grids["clearance"][i, j] == pytest.approx(ref.clearance)
        fab = fabrik(PAPER_JOINTS, (x[j], y[i]), **kwargs)
        assert small_map["maps"]["fabrik"]["grids"]["iterations"][i, j] == fab.iterations
    outside = ~inside
    assert (grids["status"][outside] == -1).all() and np.isnan(grids["joints"][outside]).all()
    assert (grids["status"][inside] >= 0).all() and np.isfinite(grids["seconds"][inside]).all()


def test_the_summary_counts_the_cells(small_map):
    inside = small_map["cells"]["inside"]
    for name, entry in small_map["maps"].items():
        summary, status = entry["summary"], entry["grids"]["status"]
        assert summary["cells"] == inside.sum() == sum(summary["statuses"].values())
        reached = (status == 0).sum() / inside.sum()
        assert summary["reached"] == pytest.approx(reached), name
        jumps = entry["grids"]["jump"][inside]
        share = (jumps > jump_threshold(14)).mean()
        assert summary["jump_share"] == pytest.approx(share)
        assert summary["seconds"] > 0 and summary["us_per_cell"] > 0


def test_free_cells_are_those_whose_target_clears_every_obstacle():
    scene = map_scene("paper")
    disc = scene.obstacles[0]
    reach = disc.radius + scene.link_radius
    targets = disc.a + np.array([(0.0, 0.0), (0.99 * reach, 0.0), (0.0, 1.01 * reach)])
    assert free_targets(targets, scene).tolist() == [False, False, True]
    assert free_targets(targets, map_scene("none")).all()
    data = run_maps(("bezier",), scene="paper", grid=40, progress=False)  # cells in the discs
    summary = data["maps"]["bezier"]["summary"]
    cells = grid_cells(40)
    free = free_targets(cells["targets"], scene)
    assert summary["free_cells"] == free.sum() < summary["cells"]
    status = data["maps"]["bezier"]["grids"]["status"][cells["inside"]]
    assert summary["reached_of_free"] == pytest.approx((status[free] == 0).mean())
    assert (status[~free] == 2).all()  # a target inside an obstacle's reach is BLOCKED


def test_the_whole_disc_is_reached_without_obstacles():
    data = run_maps(("bezier",), grid=20, progress=False)
    summary = data["maps"]["bezier"]["summary"]
    assert summary["reached"] == 1.0 and summary["statuses"] == {"reached": summary["cells"]}
    assert {"quadratic", "arc"} <= set(summary["curves"])
    assert math.isinf(summary["clearance_min"])


def test_write_lands_panels_npz_json_and_markdown(small_map, tmp_path):
    path = write(small_map, tmp_path)
    assert path == tmp_path / "map.md"
    assert all((tmp_path / name).is_file() for name in FILES)
    image = imread(tmp_path / "map.png")
    assert image.shape[0] > 300 and image.shape[1] > image.shape[0]  # panels side by side
    with np.load(tmp_path / "map.npz") as npz:
        for name in ("bezier", "fabrik"):
            for key in ("status", "clearance", "curve", "jump", "seconds", "iterations", "error"):
                assert npz[f"{name}/{key}"].shape == (14, 14), (name, key)
            assert npz[f"{name}/joints"].shape == (14, 14, 6, 2)
            expected = small_map["maps"][name]["grids"]["status"]
            np.testing.assert_array_equal(npz[f"{name}/status"], expected)
        cells = int(npz["inside"].sum())
        assert cells == small_map["maps"]["bezier"]["summary"]["cells"]
        assert list(npz["statuses"]) == ["reached", "unreachable", "blocked", "not_converged"]
        assert "quadratic" in list(npz["bezier/curve_names"])
    summary = json.loads((tmp_path / "map.json").read_text())
    assert summary["maps"]["bezier"]["summary"]["cells"] == cells
    text = path.read_text()
    assert "| bezier |" in text and "| fabrik |" in text and "![map.png](map.png)" in text
    assert len(PANELS) == 5


def test_the_command_writes_the_map_and_rejects_bad_flags(tmp_path, capsys):
    out = tmp_path / "m"
    assert (
        main(["map", "--grid", "6", "--solvers", "bezier", "--out", str(out), "--no-progress"]) == 0
    )
    assert "| bezier |" in capsys.readouterr().out
    assert all((out / name).is_file() for name in FILES)
    for flags, word in [
        (["--grid", "1"], "--grid"),
        (["--scene", "random:0"], "--scene"),
        (["--solvers", "bez"], "unknown solver 'bez'"),
        (["--option", "curve=arc"], "fabrik: unknown option 'curve'"),
    ]:
        assert main(["map", "--out", str(tmp_path / "bad"), *flags]) == 2
        err = capsys.readouterr().err
        assert word in err and err.count("\n") == 1, err
    assert not (tmp_path / "bad").exists()
