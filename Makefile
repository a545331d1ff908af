# Quick start: `make demo` and `make test`. Both create .venv on first use and are idempotent.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
PACKAGES := boomstab_middleware boomstab_sim boomstab_estimator boomstab_controller boomstab_bringup
STAMP := $(VENV)/.installed
OUT ?= out/demo

.PHONY: venv test lint typecheck pytest demo bench clean

venv: $(STAMP)

$(STAMP): requirements.txt $(foreach p,$(PACKAGES),$(p)/setup.py $(p)/setup.cfg)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -r requirements.txt
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation \
	    --config-settings editable_mode=compat $(foreach p,$(PACKAGES),-e ./$(p))
	touch $(STAMP)

lint: $(STAMP)
	$(BIN)/ruff check .

typecheck: $(STAMP)
	$(BIN)/mypy boomstab_middleware/boomstab_middleware boomstab_sim/boomstab_sim \
	    boomstab_estimator/boomstab_estimator boomstab_controller/boomstab_controller \
	    boomstab_bringup/boomstab_bringup

pytest: $(STAMP)
	$(BIN)/python -m pytest

test: lint typecheck pytest

demo: $(STAMP)
	$(BIN)/boomstab demo --out $(OUT)

bench: $(STAMP)
	for f in bench/bench_*.py; do $(BIN)/python $$f || exit 1; done

clean:
	rm -rf $(VENV) out build install log .mypy_cache .ruff_cache .pytest_cache
