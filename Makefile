# Two commands set up everything: `make run` and `make test`.
# Both first make sure the system packages are there (see README), then build.

CARGO ?= cargo
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
SYSTEM_PACKAGES := libode-dev pkg-config
BROWSER_PACKAGES := chromium

.PHONY: all deps sdk build run test soak cluster-deps test-cluster valgrind bench fmt clippy clean

all: build

# Installs libode-dev and pkg-config with apt-get when pkg-config cannot find
# ODE, and chromium (the viewer's browser test) when it is not on the PATH.
deps:
	@if ! command -v pkg-config >/dev/null 2>&1 || ! pkg-config --exists ode; then \
		echo "make: installing $(SYSTEM_PACKAGES) (ODE not found by pkg-config)"; \
		$(SUDO) apt-get update -qq && $(SUDO) apt-get install -y -qq $(SYSTEM_PACKAGES); \
	fi
	@if ! command -v chromium >/dev/null 2>&1; then \
		echo "make: installing $(BROWSER_PACKAGES) (for the viewer's test in a browser)"; \
		$(SUDO) apt-get update -qq && $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $(BROWSER_PACKAGES) >/dev/null; \
	fi

build: deps
	$(CARGO) build --release

run: build
	./target/release/gait run gaits/tripod.gait --plot tripod.svg
	@echo "make: wrote tripod.svg (d_euc over the walk and over one cycle, with footfalls)"

# ROBOTIS's Dynamixel SDK (PyPI), the independent client the emulator is
# checked against (tests/it/sdk.rs), in a virtual environment of its own.
SDK_VENV := target/sdk-venv
SDK_VERSION := 4.1.0
sdk:
	@if ! $(SDK_VENV)/bin/python -c "import dynamixel_sdk" >/dev/null 2>&1; then \
		echo "make: installing dynamixel-sdk $(SDK_VERSION) in $(SDK_VENV) (for the emulator's check)"; \
		python3 -m venv $(SDK_VENV) && $(SDK_VENV)/bin/pip install -q dynamixel-sdk==$(SDK_VERSION); \
	fi

test: deps sdk
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets --all-features -- -D warnings   # with the MPU's I2C driver, off by default
	GAIT_SDK_PYTHON=$(abspath $(SDK_VENV))/bin/python RUST_TEST_THREADS=$(TEST_THREADS) $(CARGO) test --workspace
	$(CARGO) run --quiet --example walk -- gaits/tripod.gait
	$(CARGO) run --quiet --example custom_gait
	$(CARGO) run --quiet --example pendulum -- mx64 > target/pendulum.csv && tail -n 1 target/pendulum.csv   # the bench's last row: t = 5 s
	@if command -v valgrind >/dev/null 2>&1; then $(MAKE) --no-print-directory valgrind; \
	else echo "make: valgrind not installed, skipping the ODE teardown leak check"; fi

# Walks judged over minutes (tests/it/soak.rs): every shipped gait for 600
# simulated seconds, and 40 one-cycle walks and ten squares, each with no
# clamped target, no target step faster than the servo, the stance's drift
# under 10 mm, the speed within 2 % and the margin above 0. The test build
# is make test's; one walk to a thread.
soak: deps
	$(CARGO) test --test it soak:: -- --ignored --test-threads=$(shell nproc)

# The batch commands on a real Slurm (docs/CLUSTER.md): a one-node cluster
# of this machine's own (munged, slurmctld, slurmd; config, key, state and
# logs under target/cluster/), an array job and an optimize through srun,
# each against the local run, bit for bit; the daemons it started are
# stopped, pass or fail. Installs Debian's slurm-wlm and munge when missing,
# without letting their packages start the system's own daemons.
CLUSTER_PACKAGES := slurm-wlm munge
cluster-deps:
	@if ! command -v slurmctld >/dev/null 2>&1 || ! command -v slurmd >/dev/null 2>&1 || ! command -v munged >/dev/null 2>&1; then \
		echo "make: installing $(CLUSTER_PACKAGES) (for make test-cluster's one-node Slurm)"; \
		own_policy=; if [ ! -e /usr/sbin/policy-rc.d ]; then \
			printf '#!/bin/sh\nexit 101\n' | $(SUDO) tee /usr/sbin/policy-rc.d >/dev/null && $(SUDO) chmod 755 /usr/sbin/policy-rc.d && own_policy=1; \
		fi; \
		$(SUDO) apt-get update -qq && $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $(CLUSTER_PACKAGES) >/dev/null; \
		status=$$?; if [ -n "$$own_policy" ]; then $(SUDO) rm -f /usr/sbin/policy-rc.d; fi; exit $$status; \
	fi

test-cluster: deps cluster-deps
	$(CARGO) build
	bash tests/cluster/run.sh target/debug/gait

# Two test threads more than the cores: the robot-mode and drive tests walk
# in real time on a tenth of a core each, and a thread waiting on one leaves
# a core idle (the integration tests took 99 s on 2 threads, 79 s on 3, 74 s
# on 4 here; with the drive's tests, 104 s on 3 and 95 s on 4).
TEST_THREADS ?= $(shell echo $$(( $$(nproc) + 2 )))

# The ODE wrapper's lifecycle and terrain tests under valgrind: no invalid access, no leak.
VALGRIND := valgrind -q --error-exitcode=9 --leak-check=full --errors-for-leak-kinds=definite --show-possibly-lost=no
valgrind: deps
	$(CARGO) --config "target.'cfg(all())'.runner='$(VALGRIND)'" test -p ode --test lifecycle --test terrain -- --test-threads=1

bench: deps
	$(CARGO) bench --workspace

fmt:
	$(CARGO) fmt --all

clean:
	$(CARGO) clean
