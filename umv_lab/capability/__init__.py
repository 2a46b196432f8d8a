"""What the robot model can do, measured on the simulator: statics, optimised open-loop jumps, the design study
and the PD bandwidth (``umv robot check|study|bandwidth``; docs/robot_model.md)."""
