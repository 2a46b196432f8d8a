"""Episode recording (``episode``: numpy ``.npz``, no rerun) and rerun replays (``rerun_writer``: ``.rrd``).

``umv play ... record=<file.rrd|file.npz>`` records; ``umv replay <episode.npz>`` builds the ``.rrd`` on a
machine with rerun; ``snapshot`` renders a still image with matplotlib.
"""
