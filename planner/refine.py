"""Adaptive sampling of a design space: ``magicwear doe refine``.

:func:`refine_dataset` draws a pool of candidate scenarios from a DOE
dataset's own spec (a plain Latin hypercube), lets a surrogate choose the
ones it is least sure of (:func:`surrogates.select_scenarios`: where its
ensemble disagrees most, and where the grinding decision, crack growth
against natural wear on either rail, is most in doubt), simulates them with
:func:`highfi.doe.extend.extend` on the DOE's runners and appends them to
the dataset with a record of the choice.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["refine_dataset", "default_candidates"]


def default_candidates(n: int) -> int:
    """Candidate pool for ``n`` new scenarios: 20 per scenario, at least 2000."""
    return max(20 * n, 2000)


def refine_dataset(path, model, n: int, seed: int = 0, candidates: int | None = None,
                   decision_share: float = 0.5, out=None, workers: int | None = None,
                   scheduler: str | None = None, chunk_size: int | None = None,
                   progress: bool = True) -> tuple[Path, dict]:
    """Append ``n`` scenarios chosen by ``model`` to the DOE dataset ``path``.

    Parameters
    ----------
    path : path
        A dataset of ``magicwear doe run`` (or refined before).
    model : path or None
        What ``--model`` names (:func:`planner.models.load_model`); a store
        version's raw surrogate chooses (the simulator is what runs).
    n : int
        Scenarios to add.
    seed : int
        Seed of the candidate pool.
    candidates : int, optional
        Size of the pool (default :func:`default_candidates`).
    decision_share : float
        Share of ``n`` chosen by the decision's doubt (the rest by the
        ensemble's disagreement).
    out, workers, scheduler, chunk_size, progress
        As for :func:`highfi.doe.extend.extend`.

    Returns
    -------
    (Path, dict)
        The extended dataset and the refinement's record in its metadata
        (ids, failures, and under ``selection.criteria`` the summary per
        criterion, :meth:`surrogates.acquisition.Selection.summary`).

    Raises
    ------
    ValueError
        A path that is not a DOE dataset, a model that cannot read the
        spec's scenarios, bad counts (one line).
    """
    import surrogates
    from highfi.doe.extend import extend
    from highfi.doe.sampling import check_count, sample_with_report
    from highfi.doe.space import parse_space
    from highfi.doe.store import DOE_KEY, REFINEMENTS_KEY, read_json_metadata
    from planner.models import load_model
    from planner.decisions import decision_pairs

    n = check_count(n, "n", 1)
    seed = check_count(seed, "seed", 0)
    pool = default_candidates(n) if candidates is None else check_count(
        candidates, "candidates", n)
    record = read_json_metadata(Path(path), DOE_KEY) if Path(path).is_file() else None
    if record is None:
        raise ValueError(f"{path}: not a magicwear DOE dataset (written by 'magicwear doe run')")
    space = parse_space(record["spec_text"], str(path))
    loaded = load_model(model)
    surrogate = getattr(loaded, "surrogate", loaded)
    pool_frame, _ = sample_with_report(space, pool, seed, optimize=False)
    decisions = decision_pairs(surrogate.target_names_)
    selection = surrogates.select_scenarios(surrogate, pool_frame, n, decisions=decisions,
                                            decision_share=decision_share)
    summary = selection.summary()
    choice = {"method": "surrogates.acquisition.select_scenarios",
              "model": str(model) if model is not None else "the shipped default model",
              "model_created": surrogate.card_.get("created"),
              "model_training_sha256": surrogate.card_.get("training", {}).get("sha256"),
              "candidates": pool, "candidate_sampler": "Latin hypercube, not optimised",
              "decision_pairs": [list(pair) for pair in decisions],
              "decision_share": decision_share, "criteria": summary}
    written = extend(path, pool_frame.iloc[selection.index], choice, out=out, seed=seed,
                     workers=workers, scheduler=scheduler, chunk_size=chunk_size,
                     progress=progress)
    return written, read_json_metadata(written, DOE_KEY)[REFINEMENTS_KEY][-1]
