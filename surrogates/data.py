"""Training tables: reading a dataset with its metadata, keeping valid rows,
and the hash that identifies a training table."""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field

import numpy as np
import pandas as pd


@dataclass
class Dataset:
    """A table of scenarios with what its metadata says about it.

    Attributes
    ----------
    frame : DataFrame
        The rows.
    inputs : list of str
        The input columns the metadata names (empty when it names none).
    outputs : list of str
        The output columns the metadata names (empty when it names none).
    units : dict of str to str
        Units the metadata states; others come from the column names.
    provenance : dict
        The file's metadata, decoded (JSON values where they parse).
    path : str
    """

    frame: pd.DataFrame
    inputs: list = field(default_factory=list)
    outputs: list = field(default_factory=list)
    units: dict = field(default_factory=dict)
    provenance: dict = field(default_factory=dict)
    path: str = ""

    @property
    def spec_sha256(self) -> str | None:
        """SHA-256 of the design-space spec the DOE metadata names; None without one.

        Two datasets with the same value sample the same design space.
        """
        doe = self.provenance.get("magicwear.doe", {})
        value = doe.get("spec_sha256") if isinstance(doe, dict) else None
        return str(value) if value is not None else None

    @property
    def design(self) -> tuple[str | None, int] | None:
        """(spec fingerprint, seed) of the DOE design the rows come from (:func:`design_of`)."""
        return design_of(self.provenance)


def design_of(provenance: dict) -> tuple[str | None, int] | None:
    """(spec fingerprint, seed) of a dataset's ``magicwear.doe`` record; None without a seed.

    Two datasets of the same design hold the same scenarios, so one cannot
    test (or calibrate) a model trained on the other.  ``provenance`` is a
    dataset's decoded metadata, or a model card's record of its training
    data; a record without a spec fingerprint gives None in its place.
    """
    doe = provenance.get("magicwear.doe")
    if not isinstance(doe, dict) or doe.get("seed") is None:
        return None
    spec = doe.get("spec_sha256")
    return (None if spec is None else str(spec)), doe["seed"]


def read_dataset(path) -> Dataset:
    """Read a Parquet dataset and its schema metadata.

    The ``magicwear.doe`` metadata entry written by the DOE runner, when
    present, supplies the input and output column names and the units.

    Raises
    ------
    OSError
        When the file cannot be read.
    ValueError
        When it is not a Parquet file.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(path)
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: no such file") from None
    except (pa.ArrowInvalid, pa.ArrowException) as error:
        reason = " ".join(str(error).split())
        raise ValueError(f"{path}: not a readable Parquet file ({reason})") from None
    provenance = {}
    for key, value in (table.schema.metadata or {}).items():
        key = key.decode("utf-8", "replace")
        if key == "pandas":
            continue
        text = value.decode("utf-8", "replace")
        try:
            provenance[key] = json.loads(text)
        except json.JSONDecodeError:
            provenance[key] = text
    doe = provenance.get("magicwear.doe", {})
    columns = doe.get("columns", {}) if isinstance(doe, dict) else {}
    frame = table.to_pandas()
    units = dict(doe.get("units", {})) if isinstance(doe, dict) else {}
    frame.attrs["units"] = units
    return Dataset(frame, list(columns.get("inputs", [])), list(columns.get("outputs", [])),
                   units, provenance, str(path))


def valid_rows(frame: pd.DataFrame) -> tuple[pd.DataFrame, int]:
    """The rows fit to train on: ``converged`` true and ``error`` empty, where
    those columns exist.

    Returns
    -------
    kept : DataFrame
    dropped : int
        How many rows were left out.
    """
    keep = np.ones(len(frame), dtype=bool)
    if "converged" in frame.columns:
        keep &= frame["converged"].fillna(False).astype(bool).to_numpy()
    if "error" in frame.columns:
        keep &= frame["error"].fillna("").astype(str).str.strip().eq("").to_numpy()
    kept = frame.loc[keep].copy()
    kept.attrs = dict(frame.attrs)
    return kept, int((~keep).sum())


def table_sha256(raw: np.ndarray, cat: np.ndarray, y: np.ndarray, input_names, target_names) -> str:
    """SHA-256 of a training table: the column names, then the numeric inputs
    (float64, C order), the categorical inputs (UTF-8, NUL separated) and the
    targets (float64)."""
    digest = hashlib.sha256()
    digest.update(json.dumps([list(input_names), list(target_names)]).encode())
    digest.update(np.ascontiguousarray(raw, dtype="<f8").tobytes())
    digest.update("\0".join(map(str, np.asarray(cat, dtype=object).ravel())).encode())
    digest.update(np.ascontiguousarray(y, dtype="<f8").tobytes())
    return digest.hexdigest()
