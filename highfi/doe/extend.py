"""Extend a DOE dataset with chosen scenarios: the simulation half of adaptive sampling.

:func:`extend` simulates scenarios that someone else chose (``magicwear doe
refine`` picks them where a surrogate is least sure, see
:mod:`surrogates.acquisition`) on the same runners as :func:`highfi.doe.run`
(this process, a local pool or a Dask cluster) and writes the dataset
again with them appended: the original rows unchanged, the new ones with
the next scenario ids, and a record of the extension added to the
dataset's provenance (``refinements`` in the ``magicwear.doe`` metadata:
how many, which ids, why they were chosen, code version, failures,
timings).  The Latin hypercube's own record (spec, seed, n) stays as it
was, so :func:`highfi.doe.info` still reports the hypercube's coverage on
its ``n`` rows and lists the refinements beside it.

While it runs, the finished chunks go to ``<out>.refine-parts/`` (the layout
of :mod:`highfi.doe.store`, with local ids 0..N-1); the same call after an
interruption simulates only the missing ones, provided it extends the same
dataset with the same scenarios.
"""

from __future__ import annotations

import hashlib
import json
import time
import uuid
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from highfi.doe.columns import ID_COLUMN
from highfi.doe.progress import Progress
from highfi.doe.provenance import failure_summary, git_commit, package_version
from highfi.doe.runner import (check_runner, execution, iso_time, make_executor,
                               simulate_missing)
from highfi.doe.space import Choice, Fixed, parse_space
from highfi.doe.store import (DOE_KEY, EXECUTION_KEY, FORMAT, REFINEMENTS_KEY, PartsFolder,
                              design_schema, json_metadata, read_json_metadata, result_schema,
                              to_table, write_atomic)

def refine_folder(out: Path) -> Path:
    """Where an extension of ``out`` keeps its parts while it runs."""
    return out.with_name(out.name + ".refine-parts")


def extend(dataset, design, selection: dict, out=None, seed: int = 0,
           workers: int | None = None, scheduler: str | None = None,
           chunk_size: int | None = None, simulate=None, progress: bool = True) -> Path:
    """Simulate the scenarios of ``design`` and append them to the DOE dataset ``dataset``.

    Parameters
    ----------
    dataset : path
        A dataset written by :func:`highfi.doe.run` (or extended before).
    design : DataFrame
        The scenarios: one column per parameter of the dataset's spec (and
        its derived ``cant_deficiency_mm``), each value inside the spec;
        other columns (a ``scenario_id``) are ignored.
    selection : dict
        JSON-able record of how the scenarios were chosen (method, model,
        criteria), stored with the extension.
    out : path, optional
        The extended dataset; default ``dataset`` itself (replaced
        atomically once every scenario is simulated).
    seed : int
        The seed the scenarios were drawn with, recorded.
    workers, scheduler, chunk_size, simulate, progress
        As for :func:`highfi.doe.run`.

    Returns
    -------
    Path
        The extended dataset (``out``).

    Raises
    ------
    ValueError
        ``dataset`` is not a finished DOE dataset, ``design`` is empty or
        has a scenario outside the spec, an unfinished extension of other
        scenarios holds the parts folder, or the runner arguments are bad
        (one-line messages).
    """
    dataset = Path(dataset)
    out = dataset if out is None else Path(out)
    record = read_json_metadata(dataset, DOE_KEY) if dataset.is_file() else None
    if record is None:
        raise ValueError(f"{dataset}: not a finished magicwear DOE dataset (written by "
                         f"'magicwear doe run')")
    workers, chunk_size, simulate = check_runner(workers, scheduler, chunk_size, simulate)
    space = parse_space(record["spec_text"], str(dataset))
    base = pq.read_table(dataset)
    design = checked_design(space, design)
    n = len(design)
    first_id = int(base[ID_COLUMN].to_numpy().max()) + 1
    table = to_table(design.assign(**{ID_COLUMN: np.arange(n, dtype=np.int64)}),
                     design_schema(space))
    identity = {"format": FORMAT, "spec_sha256": space.fingerprint, "seed": int(seed), "n": n,
                "extends_rows": base.num_rows, "design_sha256": _sha256(table)}
    started = time.time()
    session = {"session": uuid.uuid4().hex, "session_started": started}
    with PartsFolder(out, identity, path=refine_folder(out)) as folder:
        if folder.check_identity() is None:
            folder.start(table, {"started_at": iso_time(started)})
        missing = np.setdiff1d(np.arange(n), folder.done_ids())
        if missing.size:
            simulate_missing(folder, make_executor(workers, scheduler),
                             folder.design().to_pandas(), missing, space, simulate, chunk_size,
                             session, Progress(n, done=n - missing.size) if progress else None)
        added = folder.results()
        added = added.set_column(added.schema.get_field_index(ID_COLUMN), ID_COLUMN,
                                 pa.array(added[ID_COLUMN].to_numpy() + first_id))
        entry = {"n": n, "seed": int(seed), "first_id": first_id, "last_id": first_id + n - 1,
                 "selection": selection, "package": "magicwear",
                 "package_version": package_version(), "git_commit": git_commit(),
                 "failures": failure_summary(added.select(["converged", "error"]).to_pandas()),
                 "execution": execution(folder.part_records(), session)}
        schema = result_schema(space)
        merged = pa.concat_tables([base.select(schema.names).cast(schema), added.cast(schema)])
        metadata = {DOE_KEY: {**record, REFINEMENTS_KEY: [*record.get(REFINEMENTS_KEY, []),
                                                          entry]}}
        if EXECUTION_KEY in (base.schema.metadata or {}):
            metadata[EXECUTION_KEY] = json.loads(base.schema.metadata[EXECUTION_KEY])
        write_atomic(merged.replace_schema_metadata(json_metadata(metadata)), out)
        folder.remove()
    return out


def checked_design(space, design):
    """The columns of ``design`` the spec samples, every value checked inside the spec."""
    names = [*space.parameters, *space.derived]
    missing = [name for name in names if name not in design.columns]
    if missing:
        raise ValueError(f"design: missing column(s) {', '.join(missing)}")
    if len(design) == 0:
        raise ValueError("design: no scenarios to simulate")
    design = design[names].reset_index(drop=True)
    for name, parameter in space.parameters.items():
        values = design[name].to_numpy()
        if isinstance(parameter, Choice):
            bad = ~np.isin(values.astype(str), parameter.values)
            allowed = f"one of {', '.join(parameter.values)}"
        elif isinstance(parameter, Fixed):
            bad = values != parameter.value
            allowed = f"{parameter.value}"
        else:
            numbers = values.astype(float)
            bad = ~((numbers >= parameter.low) & (numbers <= parameter.high))
            allowed = f"in [{parameter.low:g}, {parameter.high:g}] {parameter.unit}"
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            value = values[row]
            shown = f"{value!r}" if isinstance(value, str) else f"{value}"
            raise ValueError(f"design row {row}: {name} = {shown} is outside the spec "
                             f"({allowed})")
    return design


def _sha256(table: pa.Table) -> str:
    """SHA-256 of a design table's columns (names and values, in order)."""
    digest = hashlib.sha256()
    for name in table.column_names:
        digest.update(name.encode())
        column = table[name].to_numpy(zero_copy_only=False)
        digest.update(np.ascontiguousarray(column, dtype="<f8").tobytes()
                      if column.dtype.kind in "fi" else "\0".join(map(str, column)).encode())
    return digest.hexdigest()
