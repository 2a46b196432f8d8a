"""Task and run configuration: YAML files under tasks/ and curricula/, Hydra-style overrides."""
