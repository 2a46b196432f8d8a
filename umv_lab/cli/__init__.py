"""The ``umv`` command line."""
