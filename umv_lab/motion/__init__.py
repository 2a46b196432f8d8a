"""Reference motions of the motion-imitation tasks (paper: Motion Imitation, IMI; docs/imitation_tasks.md).

- ``reference``: the file format (:class:`ReferenceMotion`, ``.npz``) and its validation.
- ``track``: a reference on the device, sampled at a per-env phase (batched, no loops over envs).
- ``keyframes``, ``flip``, ``lateral``: keyframe generators of initial references (flip, lateral jump stand-in).
- ``from_episode``: a recorded episode (``umv_lab/replay/episode.py``) as a reference.
- ``rollout``: a policy's deterministic rollouts, the successful one kept as the next reference.
- ``imi``: the iterative motion imitation loop (``umv imi``); ``cli``: ``umv imi`` and ``umv motion``.
"""
