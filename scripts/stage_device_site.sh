#!/usr/bin/env bash
# Repack the staged wheels (.dw*/part.*, from ../shared/device/stage-wheels.sh) as one unpacked site tree,
# xz-compressed (warp's examples and tests left out), split into folders .ds0, .ds1, ... that each fit one
# device call beside the working tree (6 calls at 24 MB), and no pip run on the device.
# Usage: scripts/stage_device_site.sh [chunk MB, default 24: the working tree (~41 MB with checkpoints, late on
# 2026-12-25) rides along with each chunk, and a call carries 64 MiB in all]
# Device calls: .ds0 .. .ds(n-2): carry [".dsK"], `mkdir -p /tmp/dw && cp .dsK/* /tmp/dw/`;
# the last: carry [".dsN"], `bash .dsN/device-install.sh && export PYTHONPATH=/tmp/site:$PWD && ...`.
set -euo pipefail
chunk_mb=${1:-24}
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
cat .dw*/part.* | tar x -C "$work"
mkdir "$work/site"
for w in "$work"/*.whl; do python3 -m zipfile -e "$w" "$work/site"; done  # a wheel is a zip; no .data dirs here
rm -rf "$work/site/warp/examples" "$work/site/warp/tests"
rm -rf .ds[0-9]
tar cf - -C "$work/site" . | xz -T0 -6 | split -b "${chunk_mb}M" -d -a 1 - "$work/part."
n=0; for p in "$work"/part.*; do mkdir -p ".ds$n"; mv "$p" ".ds$n/"; n=$((n + 1)); done
last=".ds$((n - 1))"
cat > "$last/device-install.sh" <<'INSTALL'
#!/usr/bin/env bash
# Runs on the GPU machine: joins the staged chunks (earlier calls copied them to /tmp/dw) and unpacks /tmp/site.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p /tmp/dw /tmp/site && cp "$here"/part.* /tmp/dw/
cat /tmp/dw/part.* | python3 -c "import sys, tarfile; tarfile.open(fileobj=sys.stdin.buffer, mode='r|xz').extractall('/tmp/site')"
PYTHONPATH=/tmp/site python3 -c "import warp, newton, mujoco_warp, rsl_rl; print('device stack:', 'warp', warp.__version__, 'newton', newton.__version__)"
INSTALL
chmod +x "$last/device-install.sh"
du -sh .ds[0-9]
