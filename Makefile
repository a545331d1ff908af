# Quick start: `make demo` and `make test`. Both create .venv on first use and are idempotent.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
PACKAGES := boomstab_middleware boomstab_sim boomstab_estimator boomstab_controller boomstab_bringup
STAMP := $(VENV)/.installed
OUT ?= out/demo

PHONY_ROS := ros-venv test-ros
.PHONY: venv $(PHONY_ROS) test lint typecheck pytest demo bench clean

venv: $(STAMP)

# ROS 2 Jazzy (rclpy on rmw_fastrtps_cpp) from PyPI wheels in a venv of its own, with
# boomstab_msgs built by the real rosidl, for the tests that run our nodes on rclpy and
# against real ROS nodes. Kept apart from .venv: where rclpy imports, nodes pick rclpy.
# If it cannot be built (no Python 3.11, no cmake), those tests skip and say why.
ROS_VENV := .venv-ros
ROS_STAMP := $(ROS_VENV)/.installed

ros-venv: $(ROS_STAMP)

$(ROS_STAMP): tests/middleware/make_ros_venv.sh requirements.txt $(wildcard boomstab_msgs/msg/*.msg)
	rm -rf $(ROS_VENV)
	if bash tests/middleware/make_ros_venv.sh $(ROS_VENV) --with-msgs > $(ROS_VENV).log 2>&1 \
	    && $(ROS_VENV)/bin/python -m pip install --quiet -c requirements.txt numba scipy rosbags \
	        >> $(ROS_VENV).log 2>&1; \
	then touch $(ROS_STAMP); \
	else grep -v 'WARNING: Location' $(ROS_VENV).log | tail -n 25 >&2; \
	    echo 'WARNING: ROS 2 venv not built (log above); the rclpy tests will skip' >&2; fi

ROS_ENV = $(if $(wildcard $(ROS_STAMP)),BOOMSTAB_ROS_PYTHON=$(CURDIR)/$(ROS_VENV)/bin/python \
    BOOMSTAB_ROS_MSGS_PREFIX=$(CURDIR)/$(ROS_VENV)/boomstab_msgs)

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
	$(ROS_ENV) $(BIN)/python -m pytest

# The rclpy and real-ROS tests (tests/*/test_*_rclpy.py, test_middleware_ros.py) with .venv-ros;
# plain `make test` runs them too once `make ros-venv` has built it, and skips them otherwise.
test-ros: $(STAMP) $(ROS_STAMP)
	$(ROS_ENV) $(BIN)/python -m pytest tests/middleware/test_middleware_ros.py \
	    tests/nodes/test_nodes_rclpy.py tests/bringup/test_bringup_rclpy.py

test: lint typecheck pytest

demo: $(STAMP)
	$(BIN)/boomstab demo --out $(OUT)

bench: $(STAMP)
	for f in bench/bench_*.py; do $(BIN)/python $$f || exit 1; done

clean:
	rm -rf $(VENV) $(ROS_VENV) out build install log .mypy_cache .ruff_cache .pytest_cache
