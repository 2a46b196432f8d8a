"""The rsl-rl side: VecEnv adapter, runner construction, training with resume."""
