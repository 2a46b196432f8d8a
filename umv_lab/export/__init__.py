"""Export of trained policies to one self-contained ONNX file (normaliser inside, metadata attached).

``umv export <run dir | model_<it>.pt>`` writes ``export/<task>.onnx`` (``onnx_export.py``, torch);
``onnx_policy.py`` runs such a file with onnxruntime alone (the deploy runtime, the orchestrator, play).
See ``docs/export_play_replay.md`` for the contract (inputs, outputs, metadata keys).
"""
