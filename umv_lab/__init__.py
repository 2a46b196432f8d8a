"""umv_lab: a training stack for acrobatic bicycle robots on Newton/Warp physics."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("umv_lab")
except PackageNotFoundError:  # running from a source tree without installation
    __version__ = "0.1.0"
