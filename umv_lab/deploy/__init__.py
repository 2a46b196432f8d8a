"""Deployment runtime: an exported policy run from its ONNX file and metadata alone, in plain MuJoCo.

numpy, onnxruntime and the ``mujoco`` bindings only; nothing here imports torch, warp or newton
(``tests/test_deploy.py`` checks ``sys.modules``). ``contract`` reads and checks the metadata,
``observations`` builds each observation term from the MuJoCo state, ``motor`` is the PD + drive-group +
battery model of ``umv_lab/sim/actuator.py`` in numpy, ``mujoco_model`` loads the generated MJCF
(``assets/mjcf/``) and adds a course's boxes, ``perturbations`` the deployment switches, ``runtime`` one
world stepped at the physics rate under the policy, ``sim2sim`` the ``umv sim2sim`` suites, ``recording``
the replay ``.npz``. ``docs/sim2sim.md`` explains it and holds the measured figures. ``batch`` holds many robots at
once (N worlds of one model, the motor law for ``(N, A)`` arrays) for the orchestrator (``docs/orchestrator.md``).
"""
