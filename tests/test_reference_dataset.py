"""The shipped reference datasets: complete, stratified, every vehicle preset, no lost rows.

``reference_lhs_1000``, ``reference_lhs_20000`` and ``reference_lhs_20000_seed4``
(seeds 1, 3 and 4) train the default model, and ``reference_lhs_2000`` (seed 2)
tests it; ``reference_lhs_2000`` is also
the accuracy benchmark's dataset (``benchmarks/bench_surrogates.py``), with
``reference_lhs_20000`` its additional training scenarios."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import surrogates
from highfi.constants import GRAVITY_M_PER_S2
from highfi.doe import info, load_space
from highfi.doe.space import Choice
from highfi.vehicle import preset_names

DATASETS = Path(__file__).resolve().parents[1] / "datasets"
#: The design space all four were sampled from.
SPACE = DATASETS / "default_space.toml"
#: Shipped dataset -> (scenarios, seed of its Latin hypercube).
REFERENCES = {"reference_lhs_1000.parquet": (1000, 1), "reference_lhs_2000.parquet": (2000, 2),
              "reference_lhs_20000.parquet": (20000, 3),
              "reference_lhs_20000_seed4.parquet": (20000, 4)}


@pytest.fixture(scope="module", params=sorted(REFERENCES))
def reference(request):
    path = DATASETS / request.param
    n, seed = REFERENCES[request.param]
    return path, info(path), n, seed


def test_fewer_than_one_in_a_hundred_shipped_scenarios_do_not_converge():
    """Over the four shipped datasets together (43 000 scenarios), where one dataset's
    share (a binomial count: 12 of the 1000 at a rate of 0.66 %) says little."""
    flags = [pd.read_parquet(DATASETS / name, columns=["converged"]).converged.astype(bool)
             for name in REFERENCES]
    total = sum(len(f) for f in flags)
    assert sum(int((~f).sum()) for f in flags) <= 0.01 * total


def test_reference_dataset_is_complete_and_explained(reference):
    path, summary, n, seed = reference
    data = pd.read_parquet(path)
    assert summary["rows"] == n and sorted(data.scenario_id) == list(range(n))
    assert (data.error.fillna("") == "").all()  # no failed scenario
    # Non-converged scenarios are kept with their flag and residual, none is silent: 0.6-1.2 %
    # of each dataset (0.66 % of the four together, test below), equilibria of soft bogies in
    # sharp curves (README, "Known limitations"); 8-9 % before the offset states past a fold
    # were found.
    unconverged = data[~data.converged.astype(bool)]
    assert len(unconverged) <= 0.015 * len(data)
    # ``residual`` is the equilibria's: a row unconverged at a small residual had an
    # offset state of the scatter that was not found.
    assert unconverged.residual.notna().all()
    assert summary["spec"]["seed"] == seed and summary["spec"]["n"] == n


def test_reference_dataset_covers_the_space_and_every_vehicle(reference):
    """Every sampled dimension of the spec (the cant deficiency in place of the speed)
    holds one sample per Latin-hypercube bin; every vehicle preset a quarter of the rows,
    every lubrication state a third; every row within the cant-deficiency limits."""
    path, _, n, _ = reference
    space = load_space(SPACE)
    data = pd.read_parquet(path)
    assert set(data.vehicle) == set(preset_names())
    for dim in space.dimensions:
        if isinstance(dim, Choice):   # equal shares, within one
            counts = data[dim.name].value_counts()
            assert set(counts.index) == set(dim.values) and np.ptp(counts) <= 1, dim.name
            continue
        x = data[dim.name].to_numpy()
        u = (np.log(x / dim.low) / np.log(dim.high / dim.low) if dim.scale == "log"
             else (x - dim.low) / (dim.high - dim.low))
        bins = np.minimum(np.floor(u * n).astype(int), n - 1)
        assert np.array_equal(np.sort(bins), np.arange(n)), dim.name
    speed = space.parameters["speed_kmh"]
    assert data.speed_kmh.between(speed.low, speed.high).all()
    c = space.constraint
    heq = (c.rail_spacing_mm / (GRAVITY_M_PER_S2 * 3.6 ** 2)
           * data.speed_kmh ** 2 / data.radius_m)   # s V^2 / (g R)
    assert (heq - data.cant_mm <= c.deficiency_max_mm + 1e-6).all()
    assert (data.cant_mm - heq <= c.excess_max_mm + 1e-6).all()


def test_reference_datasets_sample_one_design_space():
    hashes = {surrogates.read_dataset(DATASETS / name).spec_sha256 for name in REFERENCES}
    assert hashes == {load_space(SPACE).fingerprint}
