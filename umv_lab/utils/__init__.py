"""Small shared helpers (quaternion math on torch tensors)."""
