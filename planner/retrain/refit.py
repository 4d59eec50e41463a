"""Targeted high-fidelity scenarios near the measured curves; the surrogate refitted on them.

``magicwear retrain --refit`` calibrates first (through the current
surrogate), then

1. builds scenarios near the measured curves (:func:`nearby_scenarios`):
   the surrogate inputs of every measured curve-rail and vehicle of its
   traffic mix (:func:`planner.risk.vehicle_queries`), and ``n`` seeded
   perturbations of each within :data:`NEIGHBOURHOOD` (radius, speed and cant
   +-5 %, friction +-0.05), clipped to the current surrogate's training-domain
   bounds.  Only the network's inputs are used, never the measured values,
   so the held-out comparison still tests the calibration on measurements it
   was not fitted to;
2. simulates them with ``highfi.simulate_batch`` and the **calibrated**
   :class:`highfi.damage.DamageParameters` (:func:`simulate_scenarios`;
   chunks on a local process pool from :mod:`highfi.doe.executors`);
3. maps the results back onto the parameters the surrogate was trained with
   (:meth:`planner.retrain.calibration.Calibration.unadjust`, the inverse of
   the map the calibrated model applies to the surrogate's answers) and
   refits a fresh copy of the surrogate (same class and hyper-parameters) on
   the union of its training dataset (the one the card's provenance names,
   or ``--refit-data``), the rows earlier refits added, and the new rows
   (:func:`refit_surrogate`).

Why a refit on the union rather than a local correction: the store holds a
plain ``surrogates.save`` artifact (no pickle, nothing that ``load`` refuses)
and every reader of a version (``risk``, ``plan``, ``serve``) keeps working
unchanged; the union keeps the whole design space the surrogate was trained
on, so the refit is not asked to give up accuracy elsewhere in the domain
for accuracy near the measured curves (the held-out rule judges only the
measured curves).  Why the surrogate stays in its own
parameters: its training dataset was simulated with them, and one table must
share one parameter set.  Wear, crack growth (``fatigue_alpha_ei``) and the
damage index (``wlrm_peak_damage``) scale exactly with the default fitted
parameters, so the mapped rows are what the simulator gives with the
surrogate's parameters, whatever the calibration, and the parameters can
be fitted again through the refitted surrogate (``job.run_retrain`` does);
for ``fatigue_beta_ei`` and the WLRM threshold the map is the calibrated
model's own approximation, which it then inverts at the new rows.
The added rows are kept in the version folder
(:data:`planner.store.REFIT_ROWS`, Parquet) so that a later refit starts
from them too.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np
import pandas as pd

from highfi import simulate_batch
from highfi.doe.chunk import simulate_chunk
from highfi.doe.executors import InProcess, LocalPool
from highfi.inputs import DOE_INPUTS
from highfi.doe.progress import Progress
from planner.retrain.calibration import Calibration, Observations, base_arrays, curve_rates
from planner.retrain.defaults import DEFAULT_SCENARIOS
from planner.store import REFIT_ROWS

__all__ = ["NEIGHBOURHOOD", "DEFAULT_SCENARIOS", "PROVENANCE_KEY", "RefitResult",
           "nearby_scenarios", "simulate_scenarios", "training_rows", "refit_surrogate",
           "local_error", "refit"]

#: Neighbourhood of a measured curve's query: input -> (kind, half-width);
#: "relative" is a fraction of the query's value, "absolute" in the input's units.
NEIGHBOURHOOD = {"radius_m": ("relative", 0.05), "speed_kmh": ("relative", 0.05),
                 "cant_mm": ("relative", 0.05), "friction": ("absolute", 0.05)}
#: Key of the refit record in the surrogate card's training provenance.
PROVENANCE_KEY = "magicwear.refit"
_ROOT = Path(__file__).resolve().parents[2]


@dataclass
class RefitResult:
    """Outcome of :func:`refit`.

    Attributes
    ----------
    surrogate : fitted surrogate
        The refitted surrogate (trained with the old one's parameters).
    rows : DataFrame
        Every row refits added (earlier ones and this run's), inputs and
        targets, in the surrogate's parameters.
    provenance : dict
        The training provenance to save in the new card.
    record : dict
        What to log: scenarios, failures, rows, times, local errors.
    """

    surrogate: object
    rows: pd.DataFrame
    provenance: dict
    record: dict


def nearby_scenarios(queries: pd.DataFrame, n: int, bounds: dict, seed: int = 0) -> pd.DataFrame:
    """The distinct queries and ``n`` seeded perturbations of each.

    Parameters
    ----------
    queries : DataFrame
        :func:`planner.risk.vehicle_queries` rows (simulator inputs).
    n : int
        Perturbations per distinct query (0 for the queries alone).
    bounds : dict
        Input name -> ``[low, high]`` to clip to (the surrogate's domain bounds).
    seed : int

    Returns
    -------
    DataFrame
        The simulator inputs present in ``queries``; the distinct queries
        first (``perturbed`` False), in the order of their first occurrence,
        then ``n`` rounds of perturbations (``perturbed`` True), each uniform
        in :data:`NEIGHBOURHOOD`.
    """
    if n < 0:
        raise ValueError(f"refit scenarios per query must be >= 0, got {n}")
    inputs = [name for name in DOE_INPUTS if name in queries]
    centres = queries[inputs].drop_duplicates().reset_index(drop=True)
    frame = centres.iloc[np.tile(np.arange(len(centres)), n + 1)].reset_index(drop=True)
    frame["perturbed"] = np.arange(len(frame)) >= len(centres)
    rng = np.random.default_rng(seed)
    moved = frame["perturbed"].to_numpy()
    for name, (kind, width) in NEIGHBOURHOOD.items():
        if name not in frame:
            continue
        u = rng.uniform(-1.0, 1.0, int(moved.sum()))
        values = frame[name].to_numpy(float).copy()
        values[moved] = values[moved] * (1.0 + width * u) if kind == "relative" \
            else values[moved] + width * u
        frame[name] = values
    for name, (low, high) in bounds.items():
        if name in frame:
            frame[name] = np.clip(frame[name].to_numpy(float), low, high)
    return frame


def simulate_scenarios(frame: pd.DataFrame, params, outputs, workers: int | None = None,
                       progress: bool = False) -> pd.DataFrame:
    """Simulate every row of ``frame`` with ``params``; one result row per row, same order.

    Parameters
    ----------
    frame : DataFrame
        Simulator inputs (other columns are carried through).
    params : DamageParameters
    outputs : sequence of str
        Result columns to keep.
    workers : int, optional
        Processes (spawned) of the local pool; default ``os.cpu_count()``,
        at most one per 8 scenarios; 1 runs in this process.
    progress : bool
        A progress bar on stderr.

    Returns
    -------
    DataFrame
        ``frame``'s columns, ``outputs``, ``converged``, ``residual``, ``error``.
    """
    workers = max(1, min(workers or os.cpu_count() or 1, math.ceil(len(frame) / 8)))
    size = max(1, math.ceil(len(frame) / (4 * workers))) if workers > 1 else max(1, len(frame))
    chunks = [(i, frame.iloc[i:i + size]) for i in range(0, len(frame), size)]
    work = partial(simulate_chunk, simulate=partial(simulate_batch, params=params),
                   outputs=tuple(outputs))
    bar = Progress(len(frame)) if progress else None
    parts = {}
    with (LocalPool(workers) if workers > 1 else InProcess()) as executor:
        for key, (part, _seconds) in executor.map_unordered(work, chunks):
            parts[key] = part
            if bar is not None:
                bar.update(len(part))
    if bar is not None:
        bar.close()
    return pd.concat([parts[key] for key in sorted(parts)], ignore_index=True)


def _resolve(path, named_by: str) -> Path:
    """A dataset path: absolute, from the working folder or from the project folder."""
    path = Path(path)
    for candidate in (path, _ROOT / path):
        if candidate.is_file():
            return candidate
    raise ValueError(f"refit: training dataset {path} ({named_by}) not found")


def training_rows(card: dict, version_folder: Path, inputs, targets,
                  refit_data=None) -> tuple[pd.DataFrame, pd.DataFrame, list[str]]:
    """The surrogate's training dataset and the rows earlier refits added.

    Parameters
    ----------
    card : dict
        The current surrogate's card (``card_``).
    version_folder : Path
        The current store version (its :data:`planner.store.REFIT_ROWS`, if any, is read).
    inputs, targets : sequence of str
        The surrogate's input and target columns.
    refit_data : path, optional
        The dataset to use instead of those the card's provenance names (its
        ``path`` and any ``additional_datasets``).

    Returns
    -------
    base : DataFrame
        The datasets' valid rows, ``inputs`` and ``targets`` only.
    added : DataFrame
        Earlier refits' rows (empty when none).
    paths : list of str
        The datasets' paths as recorded (the card's own first).

    Raises
    ------
    ValueError
        No dataset named or found, or one without the surrogate's columns.
    """
    import surrogates

    provenance = (card.get("training") or {}).get("provenance") or {}
    path = refit_data if refit_data is not None else provenance.get("path")
    if path is None:
        raise ValueError("refit: the current model's card names no training dataset; "
                         "give --refit-data")
    named_by = ("--refit-data" if refit_data is not None
                else "named by the model card; give --refit-data")
    paths = [path] if refit_data is not None else [
        path, *(extra["path"] for extra in provenance.get("additional_datasets", []))]
    columns = list(inputs) + list(targets)
    frames = []
    for each in paths:
        dataset = surrogates.read_dataset(_resolve(each, named_by))
        missing = [c for c in columns if c not in dataset.frame.columns]
        if missing:
            raise ValueError(f"refit: {each} lacks the surrogate's column(s) "
                             f"{', '.join(missing)}")
        frames.append(surrogates.valid_rows(dataset.frame)[0][columns])
    base = pd.concat(frames, ignore_index=True)
    rows_file = Path(version_folder) / REFIT_ROWS
    added = pd.read_parquet(rows_file)[columns] if rows_file.is_file() else base.iloc[:0]
    return base, added, [str(each) for each in paths]


def refit_surrogate(surrogate, rows: pd.DataFrame):
    """A fresh copy of ``surrogate`` (same class, hyper-parameters, seed) fitted on ``rows``.

    The numeric inputs and the targets are cast to float64 so that the copy
    sees the inputs as the original did (a column of another dtype would be
    taken for a category).
    """
    from sklearn.base import clone

    card = surrogate.card_
    numeric = [i["name"] for i in card["inputs"] if i["kind"] == "numeric"]
    targets = [o["name"] for o in card["outputs"]]
    X = rows[list(surrogate.feature_names_in_)].astype(dict.fromkeys(numeric, "float64"))
    return clone(surrogate).fit(X, rows[targets].astype("float64"))


def local_error(queries: pd.DataFrame, pairs: pd.DataFrame, answers: pd.DataFrame,
                truth: pd.DataFrame, calibration: Calibration) -> dict:
    """How far a model's curve-rail rates lie from the simulator's [-].

    Returns
    -------
    dict
        For each rate of :func:`planner.retrain.calibration.curve_rates`
        (``W``, ``A``, ``G``, ``D``): the RMS difference over the curve-rails
        divided by the mean magnitude of the simulator's rates.
    """
    model = curve_rates(base_arrays(queries, pairs, answers), calibration)
    sim = curve_rates(base_arrays(queries, pairs, truth), calibration)
    return {name: float(np.sqrt(np.mean((model[name] - sim[name]) ** 2))
                        / max(float(np.mean(np.abs(sim[name]))), 1e-300)) for name in model}


def _local_errors(obs: Observations, results: pd.DataFrame, ok: np.ndarray, inputs, models,
                  calibration: Calibration) -> dict | None:
    """:func:`local_error` of the old and the refitted surrogate at the queries themselves.

    A query's own scenario is its unperturbed row of :func:`nearby_scenarios`
    (clipped to the domain); curves with a query whose scenario did not
    converge are left out (None when no curve is left).
    """
    centres = ~results["perturbed"].to_numpy(bool)
    key = [c for c in DOE_INPUTS if c in obs.queries]
    distinct = pd.MultiIndex.from_frame(obs.queries[key].astype(object)).drop_duplicates()

    def own_scenario(queries):
        return distinct.get_indexer(pd.MultiIndex.from_frame(queries[key].astype(object)))

    failed_rows = obs.queries["row"].to_numpy()[~ok[centres][own_scenario(obs.queries)]]
    bad = set(obs.pairs["curve_id"].to_numpy()[failed_rows])
    part = obs.subset([c for c in obs.pairs["curve_id"] if c not in bad]) if bad else obs
    if len(part.pairs) == 0:
        return None
    at = results[centres].iloc[own_scenario(part.queries)].reset_index(drop=True)
    truth = calibration.unadjust(at, at)
    return {when: local_error(part.queries, part.pairs, m.predict_frame(at[inputs]), truth,
                              calibration)
            for when, m in zip(("before", "after"), models)}


def refit(surrogate, obs: Observations, calibration: Calibration, version_folder: Path,
          n: int = DEFAULT_SCENARIOS, seed: int = 0, refit_data=None, workers: int | None = None,
          progress: bool = False, say=print) -> RefitResult:
    """Simulate scenarios near ``obs``'s curve-rails and refit ``surrogate`` (module notes).

    Parameters
    ----------
    surrogate : fitted surrogate
        The current version's surrogate (with its card).
    obs : Observations
        Every measured curve-rail (fitting and held-out).
    calibration : Calibration
        The calibration whose ``parameters`` the scenarios are simulated with.
    version_folder : Path
        The current store version.
    n, seed : int
        Perturbations per query and their seed.
    refit_data : path, optional
        Training dataset instead of the one the card names.
    workers : int, optional
        Simulation processes (:func:`simulate_scenarios`).
    progress : bool
        A progress bar while simulating.
    say : callable
        Receives the lines to print.

    Returns
    -------
    RefitResult

    Raises
    ------
    ValueError
        No training dataset, or no scenario converged.
    """
    card = surrogate.card_
    inputs = list(surrogate.feature_names_in_)
    targets = [o["name"] for o in card["outputs"]]
    base, added, paths = training_rows(card, version_folder, inputs, targets, refit_data)
    path = paths[0]
    bounds = (card.get("domain") or {}).get("bounds") or {}
    scenarios = nearby_scenarios(obs.queries, n, bounds, seed)
    start = time.perf_counter()
    results = simulate_scenarios(scenarios, calibration.parameters, targets, workers, progress)
    simulated_s = time.perf_counter() - start
    ok = results["converged"].to_numpy(bool) & np.isfinite(
        results[targets].to_numpy(float)).all(axis=1)
    if not ok.any():
        raise ValueError(f"refit: none of the {len(results)} scenarios converged")
    new = calibration.unadjust(results, results)[inputs + targets][ok]
    rows = pd.concat([added, new], ignore_index=True).drop_duplicates(subset=inputs)
    say(f"refit: simulated {len(results)} scenarios near {len(obs.pairs)} curve-rails with the "
        f"calibrated parameters in {simulated_s:.1f} s ({int((~ok).sum())} did not converge)")
    start = time.perf_counter()
    model = refit_surrogate(surrogate, pd.concat([base, rows], ignore_index=True))
    fitted_s = time.perf_counter() - start
    say(f"refit: {type(surrogate).__name__} refitted on {len(base)} rows of "
        f"{' + '.join(paths)} and "
        f"{len(rows)} added ({len(rows) - len(added)} new) in {fitted_s:.1f} s")
    error = _local_errors(obs, results, ok, inputs, (surrogate, model), calibration)
    if error is not None:
        say("refit: error of the curve-rail rates against the simulator (RMS / mean), before "
            "-> after: " + ", ".join(f"{k} {error['before'][k]:.3f} -> {error['after'][k]:.3f}"
                                     for k in error["before"]))
    original = (card.get("training") or {}).get("provenance") or {}
    record = {"scenarios": len(results), "failed": int((~ok).sum()), "per_query": n,
              "seed": seed, "neighbourhood": {k: list(v) for k, v in NEIGHBOURHOOD.items()},
              "dataset": path, "dataset_rows": len(base), "rows_added": len(rows) - len(added),
              "rows_refit_total": len(rows), "simulated_s": simulated_s, "fitted_s": fitted_s,
              "parameters": calibration.to_dict()["parameters"], "local_error": error}
    provenance = {**{k: v for k, v in original.items() if k != PROVENANCE_KEY}, "path": path,
                  PROVENANCE_KEY: {**{k: record[k] for k in (
                      "scenarios", "failed", "per_query", "seed", "neighbourhood", "dataset",
                      "dataset_rows", "rows_added", "rows_refit_total", "parameters")},
                      "rows_file": f"../{REFIT_ROWS}"}}
    return RefitResult(surrogate=model, rows=rows, provenance=provenance, record=record)
