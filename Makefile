# The README's two commands: `make demo` (the main job) and `make test` (everything).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test lint build bench results clean

# A virtual environment with every dependency; the editable install builds the extension.
$(STAMP): pyproject.toml Cargo.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e ".[dev]"
	touch $(STAMP)

# Rebuild the extension in place after Rust changes (incremental, optimized); the editable
# install above already points Python at python/. Its log is shown only when it fails.
build: $(STAMP)
	@$(BIN)/maturin develop --release --quiet --skip-install > $(VENV)/build.log 2>&1 \
		|| (cat $(VENV)/build.log; false)

# The main job: PID vs LQR vs the shipped PPO model on identical seeded landings
# (`zagi demo` is `zagi evaluate --episodes 20 --out out/demo/evaluate`; it ends with the
# headline table and the paths of its figures).
demo: build
	$(BIN)/zagi demo

# Every results table and figure of README.md and docs/, regenerated in order: the
# evaluations, then the pages built from their files, the README's headline table last
# (`python -m zagi.results --list` names the steps; several hours on 2 cores). Training
# (`zagi train`, `zagi sweep`) and the timings of `make bench` are not part of it.
results: build
	$(BIN)/python -m zagi.results

test: build lint
	cargo test --release
	$(BIN)/python -m pytest -q

lint:
	cargo fmt --check
	PYO3_PYTHON=$(abspath $(BIN)/python) cargo clippy --all-targets --features python -- -D warnings
	RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --quiet
	$(BIN)/python -m mypy -p zagi

bench: build
	cargo bench --bench flight_core
	$(BIN)/python benchmarks/simulator_steps.py
	$(BIN)/python benchmarks/env_throughput.py

clean:
	rm -rf $(VENV) target out
