"""The orchestrator (paper: Orchestrator, Section S9, Figs. 8 and S4): a finite-state machine over exported policies.

A repertoire (``repertoires/<name>.yaml``, :mod:`~umv_lab.orchestrator.graph`) names its policies, its world
(:mod:`~umv_lab.orchestrator.world`), its nodes (a policy each, with command sources:
:mod:`~umv_lab.orchestrator.commands`) and its edges, whose guards are built from named predicates
(:mod:`~umv_lab.orchestrator.predicates`, :mod:`~umv_lab.orchestrator.guards`). :mod:`~umv_lab.orchestrator.fsm`
steps one FSM state per robot for many robots at once on either backend (:mod:`~umv_lab.orchestrator.backends`:
plain MuJoCo through ``umv_lab.deploy``, or the training simulator), rebuilding each policy's observation from its
metadata (:mod:`~umv_lab.orchestrator.observations`, :mod:`~umv_lab.orchestrator.policies`).
:mod:`~umv_lab.orchestrator.runner` runs and scores repertoires; :mod:`~umv_lab.orchestrator.grid` and
:mod:`~umv_lab.orchestrator.pursuit` are park-from-anywhere's planner and follower; :mod:`~umv_lab.orchestrator.domain`
the edge domain check; :mod:`~umv_lab.orchestrator.demand` the Fig. 4 demand profile;
:mod:`~umv_lab.orchestrator.recording` and :mod:`~umv_lab.orchestrator.plots` the ``.rrd`` and the picture;
:mod:`~umv_lab.orchestrator.cli` is ``umv orchestrate``. ``docs/orchestrator.md`` describes all of it.
"""
