#!/usr/bin/env bash
# CI for the Python bindings: a venv with the test dependencies, the wheel built with maturin,
# then pytest (FarmEnv check_env, PettingZoo parallel_api_test, episodes equal to the CLI's
# `simulate`, bad-config errors, VecFarmEnv, Policy, the gauntlet locally and on a loopback
# Ray instance, a guarded run replayed through `from_run` as its gauntlet, Stable-Baselines3
# on the vector env). Needs Rust and Python >= 3.9 with pip;
# installs the rest itself.
#
#   WINDARENA_VENV   where the venv lives (default /tmp/windarena-py-venv; reused if present)
#   WINDARENA_RAY=0  skip installing Ray (its test then skips)
#   WINDARENA_SB3=0  skip installing Stable-Baselines3 (test_sb3.py then skips): it pulls torch,
#                    whose PyPI wheels for Linux bring ~5 GB of CUDA libraries (python/README.md)
#   CARGO_TARGET_DIR shared with the main workspace by default (reuses its compiled crates)
set -euo pipefail
cd "$(dirname "$0")"
ROOT="$(cd .. && pwd)"
PY="${PYTHON:-python3}"
VENV="${WINDARENA_VENV:-/tmp/windarena-py-venv}"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"

if [ ! -x "$VENV/bin/python" ]; then
    "$PY" -m venv "$VENV"
fi
PIP=("$VENV/bin/python" -m pip install --quiet --disable-pip-version-check)
"${PIP[@]}" "maturin>=1.5,<2" "numpy" "gymnasium>=1.0" "pettingzoo>=1.24" "pytest>=7"
if [ "${WINDARENA_RAY:-1}" != "0" ]; then
    "${PIP[@]}" "ray>=2.9"
fi
if [ "${WINDARENA_SB3:-1}" != "0" ]; then
    "${PIP[@]}" "stable-baselines3>=2.3"
fi

cargo fmt --check --manifest-path "$ROOT/crates/py/Cargo.toml"
# The CLI the tests compare against. In CI, `cargo test --workspace --release` has just built
# it from this tree (with the workspace's feature set, which a `cargo build -p` would not
# reuse); elsewhere build it.
export WINDARENA_BIN="$CARGO_TARGET_DIR/release/windarena" WINDARENA_REQUIRE_CLI=1
if [ "${CI:-}" != "true" ] || [ ! -x "$WINDARENA_BIN" ]; then
    cargo build --release --quiet --manifest-path "$ROOT/Cargo.toml" -p windarena --bin windarena
fi

WHEELS="$(mktemp -d)"
trap 'rm -rf "$WHEELS"' EXIT
PYO3_PYTHON="$VENV/bin/python" "$VENV/bin/maturin" build --release \
    --interpreter "$VENV/bin/python" --out "$WHEELS"
"${PIP[@]}" --force-reinstall --no-deps "$WHEELS"/windarena-*.whl

cd tests
RAY_USAGE_STATS_ENABLED=0 "$VENV/bin/python" -m pytest -q -p no:cacheprovider "$@"
