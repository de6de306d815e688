# The README's two commands: `make demo` (the main job) and `make test` (everything).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test build bench clean

# A virtual environment with every dependency; the editable install builds the extension.
$(STAMP): pyproject.toml Cargo.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e ".[dev]"
	touch $(STAMP)

# Rebuild the extension after Rust changes (incremental, optimized).
build: $(STAMP)
	$(BIN)/maturin develop --release --quiet

demo: build
	$(BIN)/zagi demo --out out/demo

test: build
	cargo test --release
	$(BIN)/python -m pytest -q

bench: build
	cargo bench --bench flight_core
	$(BIN)/python benchmarks/simulator_steps.py

clean:
	rm -rf $(VENV) target out
