"""The files of a DOE run: its parts folder while it runs, the consolidated dataset after.

For ``out = x.parquet``:

``x.parquet.parts/`` (while the run is unfinished)
    ``manifest.json``
        The run's identity (spec fingerprint, seed, n), the spec text, the
        normalised spec, the sampler and the constraint report (JSON).
    ``design.parquet``
        All ``n`` scenarios, written once before any simulation, so that a
        resumed run simulates exactly the scenarios of the first session
        whatever SciPy version it runs under.
    ``part-<first scenario id, 8 digits>.parquet``
        One per finished chunk: the chunk's scenarios with their results;
        its ``scenario_id`` column says which ones it holds, its metadata
        which run and session it belongs to.
    ``lock``
        Held (``fcntl.flock``) by the process writing into the folder.

``x.parquet`` (at the end)
    Every scenario once, sorted by ``scenario_id``, with the provenance in
    the Parquet schema metadata (:data:`DOE_KEY`, :data:`EXECUTION_KEY`).
    The parts folder is removed once it is written.  Scenarios appended
    later (:mod:`highfi.doe.extend`) follow with the next ids, each
    extension recorded under :data:`REFINEMENTS_KEY` in the
    :data:`DOE_KEY` record.

Every file is written to a temporary name in the same folder and renamed
into place (``os.replace``, atomic), so a killed run leaves only whole parts
behind, plus temporary files that the next session deletes.  Only JSON and
Parquet are read back: nothing is unpickled.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from highfi.doe.columns import ID_COLUMN
from highfi.doe.space import Choice, Fixed, Space

try:
    import fcntl
except ImportError:  # Windows: no advisory lock; two runs into one folder go undetected
    fcntl = None

#: Version of the folder and file layout.
FORMAT = 1
#: Schema-metadata key of the provenance (JSON) that the spec, seed and code determine.
DOE_KEY = b"magicwear.doe"
#: Schema-metadata key of how and how long the run went (JSON: timings, executors).
EXECUTION_KEY = b"magicwear.execution"
#: Schema-metadata key of a part's own record (JSON).
PART_KEY = b"magicwear.doe.part"
#: Key of the list of extensions (:mod:`highfi.doe.extend`) in the :data:`DOE_KEY` record.
REFINEMENTS_KEY = "refinements"


def parts_folder(out: Path) -> Path:
    """The parts folder of the dataset ``out``: ``out`` with ``.parts`` appended."""
    return out.with_name(out.name + ".parts")


def design_schema(space: Space) -> pa.Schema:
    """Arrow schema of the scenarios: id, inputs (floats or strings), derived columns."""
    fields = [pa.field(ID_COLUMN, pa.int64())]
    for name, parameter in space.parameters.items():
        categorical = isinstance(parameter, Choice) or (
            isinstance(parameter, Fixed) and parameter.unit is None)
        fields.append(pa.field(name, pa.string() if categorical else pa.float64()))
    fields += [pa.field(name, pa.float64()) for name in space.derived]
    return pa.schema(fields)


def result_schema(space: Space) -> pa.Schema:
    """Arrow schema of a part and of the dataset: the design, outputs, status."""
    fields = list(design_schema(space))
    fields += [pa.field(name, pa.float64()) for name in space.outputs]
    fields += [pa.field("converged", pa.bool_()), pa.field("residual", pa.float64()),
               pa.field("error", pa.string())]
    return pa.schema(fields)


def to_table(frame, schema: pa.Schema) -> pa.Table:
    """``frame``'s columns of ``schema`` as an Arrow table, without pandas metadata."""
    table = pa.Table.from_pandas(frame[schema.names], schema=schema, preserve_index=False)
    return table.replace_schema_metadata(None)


def json_metadata(records: dict) -> dict:
    """Schema metadata holding each value of ``records`` as JSON."""
    return {key: json.dumps(value).encode() for key, value in records.items()}


def write_atomic(table: pa.Table, path: Path) -> None:
    """Write ``table`` to ``path`` through a temporary file and a rename."""
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    pq.write_table(table, tmp)
    with open(tmp, "rb") as handle:
        os.fsync(handle.fileno())
    os.replace(tmp, path)


def write_text_atomic(text: str, path: Path) -> None:
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    with open(tmp, "w", encoding="utf-8") as handle:
        handle.write(text)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(tmp, path)


def read_json_metadata(path: Path, key: bytes) -> dict | None:
    """The JSON record under ``key`` in a Parquet file's schema metadata, or None."""
    metadata = pq.read_schema(path).metadata or {}
    return json.loads(metadata[key]) if key in metadata else None


def same_run(record: dict, identity: dict) -> bool:
    """Whether a stored record belongs to the run ``identity``."""
    return all(record.get(key) == value for key, value in identity.items())


def describe(identity: dict) -> str:
    return (f"spec {identity['spec_sha256'][:12]}, seed {identity['seed']}, "
            f"n {identity['n']}")


class PartsFolder:
    """The parts folder of one run, locked while open (use as a context manager).

    Parameters
    ----------
    out : Path
        The dataset path; the folder is ``out.parts``.
    identity : dict
        ``format``, ``spec_sha256``, ``seed``, ``n`` (and any other keys that
        tell runs apart): a folder started with another identity is refused.
    path : Path, optional
        The folder; default :func:`parts_folder` of ``out``.
    """

    def __init__(self, out: Path, identity: dict, path: Path | None = None):
        self.out = out
        self.path = parts_folder(out) if path is None else path
        self.identity = identity
        self._lock = None

    def __enter__(self) -> PartsFolder:
        self.path.mkdir(exist_ok=True)
        self._lock = open(self.path / "lock", "a+")
        if fcntl is not None:
            try:
                fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                self._lock.close()
                raise OSError(f"{self.path}: another run is writing into this folder") from None
        for stale in self.path.glob(".*.tmp-*"):  # left by a killed session
            stale.unlink()
        return self

    def __exit__(self, *exc) -> None:
        self._lock.close()

    @property
    def manifest_path(self) -> Path:
        return self.path / "manifest.json"

    @property
    def design_path(self) -> Path:
        return self.path / "design.parquet"

    def manifest(self) -> dict | None:
        """The stored manifest, or None for a new folder."""
        if not self.manifest_path.exists():
            return None
        try:
            return json.loads(self.manifest_path.read_text(encoding="utf-8"))
        except json.JSONDecodeError:
            raise ValueError(f"{self.manifest_path}: not a DOE manifest (invalid JSON)") from None

    def check_identity(self) -> dict | None:
        """The manifest if it is this run's; raises ValueError if another run's."""
        manifest = self.manifest()
        if manifest is not None and not same_run(manifest, self.identity):
            raise ValueError(
                f"{self.path} holds an unfinished run of another spec/seed/n "
                f"({describe(manifest)}; this run: {describe(self.identity)}): choose "
                f"another output or delete that folder")
        return manifest

    def start(self, design: pa.Table, manifest: dict) -> None:
        """Record the design, then the manifest (whose presence marks a started run)."""
        write_atomic(design, self.design_path)
        write_text_atomic(json.dumps({**manifest, **self.identity}, indent=1),
                          self.manifest_path)

    def design(self) -> pa.Table:
        if not self.design_path.exists():
            raise ValueError(f"{self.design_path}: missing; delete {self.path} and run again")
        return pq.read_table(self.design_path)

    def part_paths(self) -> list[Path]:
        return sorted(self.path.glob("part-*.parquet"))

    def done_ids(self) -> np.ndarray:
        """Scenario ids held by the finished parts (checked: this run's, each once)."""
        ids = []
        for path in self.part_paths():
            record = read_json_metadata(path, PART_KEY)
            if record is None or not same_run(record, self.identity):
                raise ValueError(f"{path}: not a part of this run ({describe(self.identity)})")
            ids.append(pq.read_table(path, columns=[ID_COLUMN])[ID_COLUMN].to_numpy())
        done = np.concatenate(ids) if ids else np.empty(0, dtype=np.int64)
        unique, counts = np.unique(done, return_counts=True)
        if np.any(counts > 1):
            raise ValueError(f"{self.path}: scenario {unique[counts > 1][0]} is in two parts")
        if done.size and (unique[0] < 0 or unique[-1] >= self.identity["n"]):
            raise ValueError(f"{self.path}: a part holds scenario ids outside 0..n-1")
        return unique

    def write_part(self, table: pa.Table, record: dict) -> Path:
        """Write one finished chunk as ``part-<first id>.parquet``."""
        first = int(table[ID_COLUMN][0].as_py())
        path = self.path / f"part-{first:08d}.parquet"
        write_atomic(table.replace_schema_metadata(
            json_metadata({PART_KEY: {**record, **self.identity}})), path)
        return path

    def part_records(self) -> list[dict]:
        return [read_json_metadata(path, PART_KEY) for path in self.part_paths()]

    def results(self) -> pa.Table:
        """Every part, concatenated and sorted by scenario id, checked complete."""
        tables = [pq.read_table(path).replace_schema_metadata(None) for path in self.part_paths()]
        table = pa.concat_tables(tables).sort_by(ID_COLUMN)
        ids = table[ID_COLUMN].to_numpy()
        if not np.array_equal(ids, np.arange(self.identity["n"])):
            raise ValueError(f"{self.path}: the parts do not hold scenarios 0..n-1 exactly once")
        return table

    def remove(self) -> None:
        shutil.rmtree(self.path)
