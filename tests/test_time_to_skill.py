"""``umv bench train``: targets parsed, metrics resolved, the first iteration that meets every target found,
and a training run stopped there with its checkpoint."""

from __future__ import annotations

import pytest

from umv_lab.bench.time_to_skill import (
    UNKNOWN_AFTER,
    TargetWatch,
    parse_targets,
    resolve_metric,
    train_until,
    watch_run,
)
from umv_lab.config.loader import compose_task
from umv_lab.errors import ConfigError
from umv_lab.rl.checkpoints import checkpoints


def test_targets_take_their_direction_from_the_operator_or_the_metric_name():
    err, success, level = parse_targets("error_lin_vel_x:0.05, success>=0.9,terrain_levels/mean<=3")
    assert (err.metric, err.value, err.below) == ("error_lin_vel_x", 0.05, True)  # an error: at most
    assert (success.value, success.below) == (0.9, False)
    assert level.below and level.met(3.0) and not level.met(3.5)
    for bad in ("success", "success=0.9", "success:high", ""):
        with pytest.raises(ConfigError):
            parse_targets(bad)


def test_a_metric_is_a_tag_or_its_unique_ending():
    tags = ["Metrics/goal/success", "Curriculum/terrain_levels/success_top", "Curriculum/terrain_levels/mean"]
    assert resolve_metric("success", tags) == "Metrics/goal/success"
    assert resolve_metric("success_top", tags) == "Curriculum/terrain_levels/success_top"
    assert resolve_metric("level_9", tags) is None
    with pytest.raises(ConfigError, match="ambiguous"):
        resolve_metric("mean", [*tags, "Episode/mean"])


def _iteration(fps: float, seconds: float, **metrics: float) -> dict[str, float]:
    return {"Perf/total_fps": fps, "Perf/collection_time": seconds / 2, "Perf/learning_time": seconds / 2, **metrics}


def test_the_watch_reports_the_first_iteration_at_which_every_target_holds():
    watch = TargetWatch(parse_targets("success>=0.9,success_top>=0.5"))
    assert watch.update(0, _iteration(1000, 2.0, **{"Metrics/goal/success": 0.95})) is None  # no success_top yet
    assert watch.update(1, _iteration(1000, 2.0, **{"Metrics/goal/success": 0.95, "T/success_top": 0.4})) is None
    reached = watch.update(2, _iteration(500, 4.0, **{"Metrics/goal/success": 0.91, "T/success_top": 0.6}))
    assert reached is not None and reached.iteration == 2
    assert reached.env_steps == 2000 + 2000 + 2000 and reached.train_seconds == pytest.approx(8.0)
    later = watch.update(3, _iteration(500, 4.0, **{"Metrics/goal/success": 0.99, "T/success_top": 0.9}))
    assert later is reached  # the first time counts


def test_the_wall_clock_rate_counts_the_seconds_where_a_run_logged_it():
    """rsl-rl's host-timed seconds miss asynchronous GPU work; a logged ``Perf/wall_fps`` says how long the
    iteration's env-steps really took."""
    watch = TargetWatch(parse_targets("success>=0.9"))
    watch.update(0, _iteration(1000, 2.0, **{"Metrics/goal/success": 0.5, "Perf/wall_fps": 250.0}))
    assert watch.env_steps == 2000 and watch.train_seconds == pytest.approx(8.0)


def test_a_finished_runs_events_are_read_the_same_way(tmp_path):
    from torch.utils.tensorboard import SummaryWriter

    writer = SummaryWriter(log_dir=str(tmp_path))
    for it, error in enumerate([0.4, 0.2, 0.04, 0.03]):
        for tag, value in _iteration(100, 1.0, **{"Metrics/twist/error_lin_vel_x": error}).items():
            writer.add_scalar(tag, value, it)
        writer.add_scalar("Train/mean_reward/time", 1.0, 7 * it)  # a series over seconds: ignored
    writer.close()
    watch = watch_run(tmp_path, parse_targets("error_lin_vel_x:0.05"))
    assert watch.reached is not None and watch.reached.iteration == 2 and watch.reached.env_steps == 300


def test_a_training_run_stops_at_its_target_with_a_checkpoint(tmp_path):
    cfg = compose_task("drive")
    cfg["sim"]["device"] = "cpu"
    cfg["env"]["num_envs"] = 16
    cfg["agent"].update(num_steps_per_env=8, max_iterations=50)
    cfg["run"]["logdir"] = str(tmp_path)
    # the policy's std starts at 1.0 and moves slowly: reached at the first iteration
    watch, run_dir, _ = train_until(cfg, parse_targets("Policy/mean_std>=0.5"), minutes=10)
    assert watch.reached is not None and watch.reached.iteration == 0
    assert watch.reached.env_steps == 16 * 8
    assert [p.name for p in checkpoints(run_dir)] == ["model_0.pt"]
    # the wall clock covers at least the collection and the update that rsl-rl times
    from umv_lab.eval.training_curve import read_scalars

    scalars = read_scalars(run_dir)
    host_seconds = scalars["Perf/collection_time"][0][1] + scalars["Perf/learning_time"][0][1]
    ((_, wall_fps),) = scalars["Perf/wall_fps"]
    assert watch.reached.train_seconds == pytest.approx(16 * 8 / wall_fps, rel=1e-3)
    assert watch.reached.train_seconds >= 0.99 * host_seconds


def test_an_unknown_metric_is_named_after_the_first_iteration(tmp_path):
    cfg = compose_task("drive")
    cfg["sim"]["device"] = "cpu"
    cfg["env"]["num_envs"] = 16
    cfg["agent"].update(num_steps_per_env=8, max_iterations=UNKNOWN_AFTER + 5)
    cfg["run"]["logdir"] = str(tmp_path)
    with pytest.raises(ConfigError, match=r"no logged metric named error_lin_vel_xx.*did you mean"):
        train_until(cfg, parse_targets("error_lin_vel_xx:0.05"), minutes=10)
