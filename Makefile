# make train: set everything up and run the default job; make test: set up and run the tests.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.graspkit-installed
DEBS := libusb-1.0-0 wordnet-base wordnet-sense-index
WORDNET := .cache/nltk_data/corpora/wordnet/lexnames

.PHONY: setup debs train test paper-text paper-scene paper-purpose paper-shape3d benchmark clean

setup: debs $(STAMP) $(WORDNET)

# Debian packages: open3d needs libusb; WordNet 3.0 for the lemmatizer and predict --object.
debs:
	@missing=""; for p in $(DEBS); do dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "ok installed" || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  SUDO=""; [ "$$(id -u)" -ne 0 ] && SUDO=sudo; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing >/dev/null; \
	fi

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e ".[test]"
	@touch $(STAMP)

$(WORDNET): | $(STAMP)
	$(PY) -m datamodules.wordnet

train: setup
	$(PY) train.py

test: setup
	$(PY) -m pytest -q

paper-text: setup
	$(PY) train.py -m experiment=paper_text

paper-scene: setup
	$(PY) train.py -m experiment=paper_scene

paper-purpose: setup
	$(PY) train.py -m experiment=paper_purpose

paper-shape3d: setup
	$(PY) train.py -m experiment=paper_shape3d

benchmark: setup
	$(PY) benchmarks/text_benchmark.py
	$(PY) benchmarks/scene_benchmark.py
	$(PY) benchmarks/purpose_benchmark.py
	$(PY) benchmarks/shape3d_benchmark.py

clean:
	rm -rf logs .pytest_cache
