"""Benchmark: ``magicwear risk`` on a 10 000-curve network, start-up included.

Builds a network of N curves (each with a high and a low rail row) by
repeating the shipped example network under new curve ids, then times

- the whole command ``magicwear risk --network FILE --top 20`` in a fresh
  process (interpreter start, imports, model load, validation, risk, output),
  without and with ``--fidelity-correction shipped``,
- and, in this process, the network validation and :func:`planner.risk.curve_risk`
  alone with the model already loaded.

Target: at most 1 s for the whole command on 10 000 curves.

Run: ``python benchmarks/bench_risk.py [--curves 10000]``
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

EXAMPLE = Path(__file__).resolve().parents[1] / "datasets" / "example_network.csv"


def big_network(curves: int) -> pd.DataFrame:
    """``curves`` curves (two rows each) made from the example network."""
    example = pd.read_csv(EXAMPLE)
    per_copy = example.curve_id.nunique()
    copies = -(-curves // per_copy)
    frames = []
    for n in range(copies):
        frame = example.copy()
        frame["curve_id"] = frame["curve_id"] + f"-{n:03d}"
        frames.append(frame)
    network = pd.concat(frames, ignore_index=True)
    keep = network.curve_id.drop_duplicates().head(curves)
    return network[network.curve_id.isin(keep)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--curves", type=int, default=10_000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    network = big_network(args.curves)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "network.csv"
        network.to_csv(path, index=False)
        command = [sys.executable, "-m", "planner.cli", "risk", "--network", str(path),
                   "--top", "20"]
        walls = {"": [], " --fidelity-correction shipped": []}
        for _ in range(args.repeats):
            for option, times in walls.items():
                start = time.perf_counter()
                subprocess.run(command + option.split(), check=True, capture_output=True)
                times.append(time.perf_counter() - start)

        from planner.models import load_model
        from planner.network import load_network
        from planner.risk import curve_risk

        start = time.perf_counter()
        model = load_model()
        load_s = time.perf_counter() - start
        start = time.perf_counter()
        loaded, _ = load_network(path)
        validate_s = time.perf_counter() - start
        start = time.perf_counter()
        curve_risk(loaded, model)
        risk_s = time.perf_counter() - start
    print(f"machine: {os.cpu_count()} cores; network of {args.curves} curves, "
          f"{len(network)} curve-rail rows")
    for option, times in walls.items():
        print(f"magicwear risk{option}, whole command: median {statistics.median(times):.2f} s "
              f"over {args.repeats} runs (target <= 1 s)")
    print(f"  in process: model load {load_s:.2f} s, validation {validate_s:.2f} s, "
          f"risk {risk_s:.2f} s")


if __name__ == "__main__":
    main()
