"""Evaluation commands: tracking error of twist policies, success rates of stunts."""
