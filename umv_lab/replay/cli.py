"""``umv replay <episode.npz> [out=<file.rrd>] [snapshot=<file.png>] [env=<index>]``: build a rerun recording
(``umv replay --help`` lists the options)."""

from __future__ import annotations

from pathlib import Path

from umv_lab.cli.options import Command, Option
from umv_lab.errors import ConfigError
from umv_lab.replay.episode import Episode

OPTIONS = Command(
    "replay",
    (
        Option("episode", help="an episode .npz written by umv play record=<file.npz>", positional=True),
        Option("out", help="the .rrd file [default: the episode's name with .rrd]"),
        Option("snapshot", help="also render a matplotlib snapshot to this .png"),
        Option("env", "int", help="the recorded env of the snapshot [default: the first]"),
    ),
    usage="replay <episode.npz> [options]",
)


def save_recording(episode: Episode, path: str | Path) -> Path:
    """Save ``episode`` as ``.npz`` (numpy only) or ``.rrd`` (rerun recording), by the suffix of ``path``."""
    path = Path(path)
    if path.suffix == ".npz":
        return episode.save(path)
    if path.suffix == ".rrd":
        from umv_lab.replay.rerun_writer import write_rrd

        return write_rrd(episode, path)
    raise ConfigError(f"cannot record to '{path}': use a .rrd (rerun) or .npz (numpy) file")


def run_replay(args: list[str]) -> int:
    """Build ``out`` (default: the episode's name with ``.rrd``) and optionally a matplotlib snapshot."""
    opts, _ = OPTIONS.parse(args)
    if not opts["episode"]:
        raise ConfigError("missing episode: umv replay <episode.npz> [out=<file.rrd>]")
    src = Path(opts["episode"])
    if not src.is_file() or src.suffix != ".npz":
        raise ConfigError(f"'{src}' is not an episode .npz file (record one with umv play ... record=x.npz)")
    episode = Episode.load(src)
    out = Path(opts["out"]) if opts["out"] else src.with_suffix(".rrd")
    if out.suffix != ".rrd":
        raise ConfigError(f"out= must end in .rrd, got '{out}'")
    from umv_lab.replay.rerun_writer import write_rrd

    write_rrd(episode, out)
    print(f"wrote {out} ({episode.num_steps} steps of envs {episode.meta['env_ids']}); open it with: rerun {out}")
    if opts["snapshot"]:
        from umv_lab.replay.snapshot import render_snapshot

        env = opts["env"] if opts["env"] is not None else int(episode.meta["env_ids"][0])
        print(f"wrote {render_snapshot(episode, opts['snapshot'], env_id=env)}")
    return 0
