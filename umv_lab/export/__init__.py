"""Export of trained policies to one self-contained ONNX file (normaliser inside, metadata attached).

``umv export <run dir | model_<it>.pt>`` writes ``export/<task>.onnx``; see ``docs/export_play_replay.md``
for the contract (inputs, outputs, metadata keys).
"""

from umv_lab.export.onnx_export import INPUT_NAME, OUTPUT_NAMES, OnnxPolicy, export_onnx

__all__ = ["INPUT_NAME", "OUTPUT_NAMES", "OnnxPolicy", "export_onnx"]
