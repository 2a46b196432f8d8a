# umv_lab: one virtual environment in .venv, everything runs through it.
VENV     ?= .venv
PY       := $(VENV)/bin/python
UMV      := $(VENV)/bin/umv
DEVICE   ?= cpu
ENVS     ?= 64
ITERS    ?= 150
# the paper switches yaw-rate tracking on after 2000 iterations; a short CPU run needs it sooner
YAW_AFTER ?= 50
export GIT_PYTHON_REFRESH := quiet

.PHONY: install train test bench assets lint clean demo demo-drive

$(PY):
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip

install: $(PY)            ## create .venv and install umv_lab with its pinned dependencies
	$(PY) -m pip install -q -e ".[dev]"

train: install            ## train the drive policy (CPU by default: make train DEVICE=cuda ENVS=4096)
	$(UMV) train task=drive env.num_envs=$(ENVS) agent.max_iterations=$(ITERS) sim.device=$(DEVICE) \
	  env.curriculum.heading_tracking.params.after_iteration=$(YAW_AFTER)

test: install             ## the test suite (what CI runs)
	$(PY) -m pytest -q

bench: install            ## physics / environment / PPO throughput
	$(UMV) bench all sim.device=$(DEVICE)

assets: install          ## regenerate assets/usd from umv_lab/robot/params.py, then assets/mjcf from them
	$(PY) -m umv_lab.robot.usd_writer
	$(PY) -m umv_lab.robot.mjcf

lint: install
	$(VENV)/bin/ruff check .

DEMO ?= logs/demo
demo: install             ## the kip-jump-flip loop (Table 1 row 21) from the shipped ONNX files -> $(DEMO)/*.rrd, *.png
	@$(UMV) orchestrate kip_jump_flip runs=1 seconds=120 record=$(DEMO)/kip_jump_flip.rrd \
	  snapshot=$(DEMO)/kip_jump_flip.png || { echo "make demo: cannot run the loop (above: the missing exports, to be trained on a GPU);" \
	  "make demo-drive runs park from anywhere (row 26) with the shipped drive policy"; exit 1; }

demo-drive: install       ## park from anywhere (Table 1 row 26) with the shipped drive policy -> $(DEMO)/park.rrd, park.png
	$(UMV) orchestrate park_from_anywhere runs=4 record=$(DEMO)/park.rrd snapshot=$(DEMO)/park.png

clean:
	rm -rf $(VENV) logs .pytest_cache .ruff_cache
