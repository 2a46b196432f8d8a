"""Running a policy (torch checkpoint or exported ONNX file) in N environments: ``umv play``."""
