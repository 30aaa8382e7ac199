"""The Python-side step costs at most 2x the Rust env step (issue 7), measured in-process and
interleaved as examples/bench_step.py does, on a small budget."""

import importlib.util
import pathlib

from windarena import _native

BENCH = pathlib.Path(__file__).resolve().parents[2] / "examples" / "bench_step.py"


def test_farmenv_step_within_twice_the_rust_step():
    spec = importlib.util.spec_from_file_location("bench_step", BENCH)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    rust, py = [], []
    for _ in range(3):
        rust.append(_native.rust_env_step_us(5, 40))
        py.append(bench.python_step_us(5, 40))
    ratio = min(py) / min(rust)
    print(f"Rust {min(rust):.1f} µs, Python {min(py):.1f} µs per step: {ratio:.2f}x")
    assert ratio <= 2.0
