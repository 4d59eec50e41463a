"""The shipped reference datasets: complete, stratified, every vehicle preset, no lost rows.

``reference_lhs_1000`` trains the default model; ``reference_lhs_2000`` (another
seed) is the accuracy benchmark's dataset (``benchmarks/bench_surrogates.py``) and
``reference_lhs_20000`` (a third seed) its additional training scenarios."""

from pathlib import Path

import pandas as pd
import pytest

import surrogates
from highfi.doe import info
from highfi.vehicle import preset_names

DATASETS = Path(__file__).resolve().parents[1] / "datasets"
#: Shipped dataset -> (scenarios, seed of its Latin hypercube).
REFERENCES = {"reference_lhs_1000.parquet": (1000, 1), "reference_lhs_2000.parquet": (2000, 2),
              "reference_lhs_20000.parquet": (20000, 3)}


@pytest.fixture(scope="module", params=sorted(REFERENCES))
def reference(request):
    path = DATASETS / request.param
    n, seed = REFERENCES[request.param]
    return path, info(path), n, seed


def test_reference_dataset_is_complete_and_explained(reference):
    path, summary, n, seed = reference
    data = pd.read_parquet(path)
    assert summary["rows"] == n and sorted(data.scenario_id) == list(range(n))
    assert (data.error.fillna("") == "").all()  # no failed scenario
    # Non-converged scenarios are kept with their flag and residual, none is silent.
    unconverged = data[~data.converged.astype(bool)]
    assert len(unconverged) <= 0.005 * len(data)
    assert (unconverged.residual >= 1e-4).all()
    assert summary["spec"]["seed"] == seed and summary["spec"]["n"] == n


def test_reference_dataset_covers_the_space_and_every_vehicle(reference):
    path, _, n, _ = reference
    data = pd.read_parquet(path)
    assert set(data.vehicle) == set(preset_names())
    assert data.vehicle.value_counts().min() == n // 4
    for column, (low, high) in {"radius_m": (150, 5000), "axle_load_kN": (80, 300),
                                "cant_mm": (0, 160), "rail_wear_mm": (0, 12)}.items():
        assert data[column].min() >= low and data[column].max() <= high
        # One sample per Latin-hypercube bin: the extremes lie in the outer bins.
        width = (high - low) / n if column != "radius_m" else None
        if width:
            assert data[column].min() < low + width and data[column].max() > high - width
    heq = 1500.0 / (9.81 * 3.6 ** 2) * data.speed_kmh ** 2 / data.radius_m  # s V^2 / (g R)
    assert (heq - data.cant_mm <= 150 + 1e-6).all() and (data.cant_mm - heq <= 110 + 1e-6).all()


def test_reference_datasets_sample_one_design_space():
    hashes = {surrogates.read_dataset(DATASETS / name).spec_sha256 for name in REFERENCES}
    assert len(hashes) == 1 and None not in hashes
