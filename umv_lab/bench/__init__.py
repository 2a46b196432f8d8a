"""Throughput benchmarks: physics alone, the full environment step, full PPO iterations."""
