# make train: set everything up and run the default job; make test: set up and run the tests.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.graspkit-installed
# Every package the project installs, pinned with hashes (make lock writes it from pyproject.toml's ranges)
LOCK := requirements.lock
UV := uv==0.13.15
UVPIP := $(VENV)/bin/uv pip
DEBS := libusb-1.0-0 wordnet-base wordnet-sense-index
WORDNET := .cache/nltk_data/corpora/wordnet/lexnames

.PHONY: setup debs lock lock-check cornell-pretrained train test test-fast test-notebooks test-slow test-newest benchmark sim-exports sim-table sim-vgn-table sim-tools-table clean

setup: debs $(STAMP) $(WORDNET)

# Debian packages: open3d needs libusb; WordNet 3.0 for the lemmatizer and predict --object.
debs:
	@missing=""; for p in $(DEBS); do dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "ok installed" || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  SUDO=""; [ "$$(id -u)" -ne 0 ] && SUDO=sudo; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing >/dev/null; \
	fi

# The environment is exactly the lock: every package pinned and hash-checked, nothing resolved here.
# uv installs it (about 1 min from an empty cache, against 5 with pip); uv itself comes from the lock.
# Bytecode is compiled at install: where PYTHONDONTWRITEBYTECODE is set, every process would
# otherwise compile what it imports (import torch + lightning: 24 s instead of 10).
$(STAMP): $(LOCK) pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	awk '/^uv==/{on=1} on&&/^[a-z]/&&!/^uv==/{exit} on' $(LOCK) > $(VENV)/uv.lock.txt
	$(PY) -m pip install -q --disable-pip-version-check --require-hashes --no-deps -r $(VENV)/uv.lock.txt
	$(UVPIP) install --python $(PY) -q --require-hashes --no-deps --compile-bytecode -r $(LOCK)
	$(UVPIP) install --python $(PY) -q --no-deps --no-build-isolation -e .
	$(UVPIP) check --python $(PY)
	@touch $(STAMP)

# Re-resolve the newest releases that pyproject.toml's ranges admit, for this machine's Python
# and platform; then `make test` and commit the lock with its result.
lock:
	@test -x $(VENV)/bin/uv || { test -x $(PY) || $(PYTHON) -m venv $(VENV); $(PY) -m pip install -q $(UV); }
	printf 'setuptools>=68\n$(UV)\n' | $(UVPIP) compile --python $(PY) pyproject.toml - --extra test --upgrade \
	  --generate-hashes --custom-compile-command "make lock" -o $(LOCK)

# Re-resolve pyproject.toml with the lock's pins as preferences (registry access, nothing upgraded):
# fails when pyproject.toml asks for something the lock does not hold.
lock-check: $(STAMP)
	cp $(LOCK) $(VENV)/lock-check.txt
	printf 'setuptools>=68\n$(UV)\n' | $(UVPIP) compile --python $(PY) -q pyproject.toml - --extra test \
	  --generate-hashes --custom-compile-command "make lock" -o $(VENV)/lock-check.txt
	diff -q $(LOCK) $(VENV)/lock-check.txt && echo "requirements.lock matches pyproject.toml"

$(WORDNET): | $(STAMP)
	$(PY) -m datamodules.wordnet

train: setup
	$(PY) train.py

# The suite on both cores (pytest-xdist; --dist loadscope keeps a module on one worker, so its
# module-scoped training runs are set up once); `make test-fast` skips the slow tests (subprocess CLIs,
# multiruns, DDP, notebooks) for the inner loop; `make test-notebooks` executes every notebook
# (.ci/run runs it after `make test`).
PYTEST := $(PY) -m pytest -q -n 2 --dist loadscope --durations=15

test: setup
	$(PYTEST) -m "not notebook"

test-notebooks: setup
	$(PYTEST) -m notebook

test-fast: setup
	$(PYTEST) -m "not slow"

test-slow: setup
	$(PYTEST) -m slow

# The suite on today's newest releases that pyproject.toml admits, in a second venv beside the
# locked one (what `make lock` would move to): run it before upgrading the lock.
NEWEST := .venv-newest
test-newest: debs
	rm -rf $(NEWEST) && $(PYTHON) -m venv $(NEWEST)
	$(NEWEST)/bin/python -m pip install -q $(UV)
	$(NEWEST)/bin/uv pip install --python $(NEWEST)/bin/python -q --compile-bytecode -e ".[test]"
	$(NEWEST)/bin/python -m pytest -q -n 2 --dist loadscope --durations=15

# A paper's table: make paper-text | paper-purpose | paper-scene | paper-shape3d
paper-%: setup
	$(PY) train.py -m experiment=paper_$*

# The physics benchmark (README "Grasps that lift"): the planners' exports (trained once, with
# each model's own defaults; 2-fold CV only, the export is the fit on all the data either way;
# grasp_unet_sim on grasps labelled by physics on the train meshes, logs/sim_labels, resumable),
# then every planner through simulated clutter removal.
SIM_EXPORTS := logs/sim_exports
sim-exports: setup
	@for m in ggcnn2 grconvnet grasp_unet; do \
	  test -f $(SIM_EXPORTS)/$$m/export/model.json || $(PY) train.py task=grasp2d model=$$m task.protocol.n_splits=2 hydra.run.dir=$(SIM_EXPORTS)/$$m || exit 1; done
	@test -f $(SIM_EXPORTS)/scene_bovw/export/model.json || $(PY) train.py task=scene model=bovw_svm hydra.run.dir=$(SIM_EXPORTS)/scene_bovw
	$(PY) -m graspkit sim mode=labels labels.folder=logs/sim_labels labels.shards=30 labels.jobs=2
	@test -f $(SIM_EXPORTS)/grasp_unet_sim/export/model.json || $(PY) train.py task=grasp2d data=sim_grasps model=grasp_unet task.protocol.n_splits=2 trainer.max_epochs=20 hydra.run.dir=$(SIM_EXPORTS)/grasp_unet_sim

# Sim pre-training, then Cornell fine-tuning at the paper table's budget (30 epochs, image-wise 5-fold):
# grasp_unet on the physics labels, RGB only (Cornell folder 01 has no point clouds)
SIM_RGB := $(SIM_EXPORTS)/grasp_unet_sim_rgb
cornell-pretrained: setup
	$(PY) -m graspkit sim mode=labels labels.folder=logs/sim_labels labels.shards=30 labels.jobs=2
	@test -f $(SIM_RGB)/export/model.json || $(PY) train.py task=grasp2d data=sim_grasps data.use_depth=false \
	  model=grasp_unet task.protocol.n_splits=2 trainer.max_epochs=20 hydra.run.dir=$(SIM_RGB)
	$(PY) train.py experiment=paper_grasp2d model=grasp_unet model.module.init_from=$(abspath $(SIM_RGB)) \
	  export=false hydra.run.dir=logs/grasp2d_simpre_e30

# VGN's benchmark (protocol vgn and vgn_checked, GIGA's and Edge's views, VGN's test sets), nothing to train
sim-vgn-table: setup
	OMP_NUM_THREADS=1 $(PY) simulate.py -m experiment=sim_vgn
	$(PY) scripts/readme_results.py sim_vgn logs/sim_vgn

# The tool table (docs/results.md): the part model (7 folds by tool) and the purpose maps, once; then 5 planners
sim-tools-table: setup
	@test -f logs/tool_parts/export/model.json || OMP_NUM_THREADS=2 $(PY) train.py experiment=tool_parts
	@test -f logs/tool_purpose/export/model.json || OMP_NUM_THREADS=2 $(PY) train.py experiment=tool_purpose
	OMP_NUM_THREADS=1 $(PY) simulate.py -m experiment=sim_tools hydra.sweep.dir=logs/sim_tools
	$(PY) scripts/readme_results.py sim_tools logs/sim_tools

sim-table: sim-exports
	OMP_NUM_THREADS=1 $(PY) simulate.py -m experiment=sim_grasp
	$(PY) scripts/readme_results.py sim_grasp logs/sim_grasp

# Every task's speed figures (benchmarks/<task>_benchmark.py, from the task registry)
benchmark: setup
	$(PY) benchmarks/run_all.py

clean:
	rm -rf logs .pytest_cache
