"""Fitted models' forward passes: the network ensemble and the response surface.

Both need only NumPy, so a model loaded for prediction
(``surrogates.load(..., estimator=False)``) imports neither scikit-learn
nor torch; the estimators inherit these classes.
"""

from __future__ import annotations

import numpy as np

from ._predictor import Predictor

#: Rows per block of the networks' forward pass: a block's activations
#: (1024 rows x 64 float32, 256 kB a layer) stay in the core's L2 cache, where
#: the bias, the activation and the next product find them (blocks of 8192
#: rows ran 2.8 times slower, ``benchmarks/bench_surrogates.py``).
_NETWORK_BLOCK = 1024
#: Up to this many rows the members run together, one batched product per
#: layer (:func:`stack_members`): a single query pays one call per layer.
_STACKED_ROWS = 64
#: Rows per block of the response surface: the monomial features stay in the CPU cache.
_POLYNOMIAL_CHUNK = 1024


def layer_shapes(n_in: int, hidden, n_out: int) -> list[tuple[tuple[int, int], tuple[int]]]:
    """The (weight, bias) shapes of a network of these widths."""
    widths = [int(n_in), *(int(h) for h in hidden), int(n_out)]
    return [((b, a), (b,)) for a, b in zip(widths[:-1], widths[1:])]


def forward(layers, x: np.ndarray) -> np.ndarray:
    """NumPy forward pass on float32 rows ``x`` (n, in).

    ``layers`` holds one member's (weight (out, in), bias (out,)) per layer,
    giving (n, out); or an ensemble's stacked ones (:func:`stack_members`:
    weight (members, out, in), bias (members, 1, out)), giving
    (members, n, out) from one batched product per layer.
    """
    h = x
    last = len(layers) - 1
    for i, (weight, bias) in enumerate(layers):
        h = h @ np.swapaxes(weight, -1, -2)
        h += bias
        if i < last:
            h *= 0.5 * (1.0 + np.tanh(0.5 * h))   # SiLU: h * sigmoid(h), overflow-free
    return h


def _silu_in_place(h: np.ndarray, work: np.ndarray) -> None:
    """``h *= sigmoid(h)`` through ``work`` (same shape), as ``h (1 + tanh(h / 2)) / 2``."""
    np.multiply(h, 0.5, out=work)
    np.tanh(work, out=work)
    work += 1.0
    work *= 0.5
    h *= work


def transposed_members(members) -> list[list[tuple[np.ndarray, np.ndarray]]]:
    """Per member and layer, the weight transposed to (in, out), contiguous, and the bias."""
    return [[(np.ascontiguousarray(weight.T), bias) for weight, bias in layers]
            for layers in members]


def ensemble_blocks(members_t, x: np.ndarray, mean: np.ndarray, std: np.ndarray | None) -> None:
    """The ensemble's mean (and spread) over float32 rows ``x``, block by block.

    Each block of :data:`_NETWORK_BLOCK` rows runs through every member in
    preallocated float32 buffers (product into the buffer, bias and SiLU in
    place), so that no temporary of the batch's size is made and the
    activations stay in cache; the members' answers of the block are then
    reduced to their mean and standard deviation (ddof 1) in float64.

    Parameters
    ----------
    members_t : list
        :func:`transposed_members` of the ensemble.
    x : ndarray, shape (n, in), float32
    mean : ndarray, shape (n, out)
        Receives the members' mean.
    std : ndarray of the same shape, or None
        Receives their standard deviation (NaN with one member).
    """
    widths = [weight.shape[1] for weight, _ in members_t[0]]
    last = len(widths) - 1
    block = min(_NETWORK_BLOCK, len(x))
    layer_out = [np.empty((block, w), np.float32) for w in widths]
    work = [np.empty((block, w), np.float32) for w in widths[:-1]]
    answers = np.empty((len(members_t), block, widths[-1]), np.float32)
    for start in range(0, len(x), block):
        rows = x[start:start + block]
        r = len(rows)
        for m, layers in enumerate(members_t):
            h = rows
            for i, (weight, bias) in enumerate(layers):
                out = layer_out[i][:r]
                np.matmul(h, weight, out=out)
                out += bias
                if i < last:
                    _silu_in_place(out, work[i][:r])
                h = out
            answers[m, :r] = h
        mean[start:start + r] = answers[:, :r].mean(axis=0, dtype=np.float64)
        if std is not None:
            std[start:start + r] = (answers[:, :r].std(axis=0, ddof=1, dtype=np.float64)
                                    if len(members_t) > 1 else np.nan)


def stack_members(members) -> list[tuple[np.ndarray, np.ndarray]]:
    """An ensemble's layers stacked member on member, for :func:`forward`.

    Parameters
    ----------
    members : list of list of (ndarray, ndarray)
        Per member, the (weight (out, in), bias (out,)) of each layer; all
        members of the same widths.

    Returns
    -------
    list of (ndarray, ndarray)
        Per layer, weight (members, out, in) and bias (members, 1, out).
    """
    return [(np.stack([member[i][0] for member in members]),
             np.stack([member[i][1] for member in members])[:, None, :])
            for i in range(len(members[0]))]


class NeuralPredictor(Predictor):
    """Answers of a network ensemble: the mean of its members and their spread.

    Attributes
    ----------
    members_ : list of list of (ndarray, ndarray)
        Per member, the float32 (weight (out, in), bias (out,)) of each layer.
    """

    def _predict_core(self, Z, return_std):
        x = np.ascontiguousarray(Z, dtype=np.float32)
        if len(x) <= _STACKED_ROWS:
            preds = forward(self._derived("members", self.members_, stack_members), x)
            mean = preds.mean(axis=0, dtype=np.float64)
            if not return_std:
                return mean, None
            if len(self.members_) < 2:
                return mean, np.full_like(mean, np.nan)
            return mean, preds.std(axis=0, ddof=1, dtype=np.float64)
        mean = np.empty((len(x), len(self.target_names_)))
        std = np.empty_like(mean) if return_std else None
        ensemble_blocks(self._derived("transposed", self.members_, transposed_members), x,
                        mean, std)
        return mean, std


def monomials(n_numeric: int, groups: list[int], degree: int, interactions: bool):
    """The monomials of a response surface over encoded inputs.

    Parameters
    ----------
    n_numeric : int
        Numeric (standardised) columns, first in the encoded inputs.
    groups : list of int
        Width of each categorical input's one-hot block, after them.
    degree : int
    interactions : bool
        Include products of different inputs (else only powers of one
        numeric input, and the one-hot columns themselves).

    Returns
    -------
    parent, factor : ndarray of int
        Monomial ``m`` (numbered from 1; 0 is the constant) is monomial
        ``parent[m - 1]`` times encoded column ``factor[m - 1]``; parents come
        before their children, so features build up in one pass.
    degrees : ndarray of int
        The degree of each monomial.

    Notes
    -----
    Powers of a one-hot column (``x**2 == x``) and products of two values of
    the same categorical input (always 0) are left out.
    """
    group_of = [-1] * n_numeric
    for g, width in enumerate(groups):
        group_of += [g] * width
    width = len(group_of)
    terms = [()]
    parent, factor, degrees = [], [], []
    frontier = [0]
    for d in range(1, degree + 1):
        next_frontier = []
        for p in frontier:
            base = terms[p]
            start = base[-1] if base else 0
            for j in range(start, width):
                same_group = any(group_of[b] == group_of[j] for b in base)
                if group_of[j] >= 0 and (j in base or same_group):
                    continue
                if not interactions and base and (j != base[-1] or group_of[j] >= 0):
                    continue
                terms.append(base + (j,))
                parent.append(p)
                factor.append(j)
                degrees.append(d)
                next_frontier.append(len(terms) - 1)
        frontier = next_frontier
    return np.asarray(parent, dtype=np.int64), np.asarray(factor, dtype=np.int64), \
        np.asarray(degrees, dtype=np.int64)


def features(Z, parent, factor):
    """Monomial features (without the constant), shape (n, len(parent)).

    Term ``k`` is encoded column ``factor[k]`` times term ``parent[k] - 1``,
    or times 1 where ``parent[k]`` is 0.  :func:`monomials` lists a parent's
    terms consecutively and after it, so each run of terms sharing a parent
    is one product into a contiguous block of columns.
    """
    Z = np.asfortranarray(Z)
    n_terms = len(parent)
    F = np.empty((Z.shape[0], n_terms + 1), order="F")
    F[:, 0] = 1.0
    starts = np.flatnonzero(np.diff(parent, prepend=-1))
    for start, end in zip(starts, np.append(starts[1:], n_terms)):
        p = parent[start]
        np.multiply(Z[:, factor[start:end]], F[:, p:p + 1], out=F[:, start + 1:end + 1])
    return F[:, 1:]


class PolynomialPredictor(Predictor):
    """Answers of a response surface, with its cross-validated residual spread.

    Attributes
    ----------
    parent_, factor_, degrees_ : ndarray of int
        The monomials (:func:`monomials`).
    coef_ : ndarray of shape (n_monomials, n_targets)
    intercept_ : ndarray of shape (n_targets,)
    residual_std_ : ndarray of shape (n_targets,)
        On the transformed scale.
    """

    def _predict_core(self, Z, return_std):
        out = np.empty((Z.shape[0], self.coef_.shape[1]))
        for start in range(0, Z.shape[0], _POLYNOMIAL_CHUNK):
            block = Z[start:start + _POLYNOMIAL_CHUNK]
            F = features(block, self.parent_, self.factor_)
            out[start:start + _POLYNOMIAL_CHUNK] = F @ self.coef_ + self.intercept_
        if not return_std:
            return out, None
        return out, np.broadcast_to(self.residual_std_ / self.target_scale_, out.shape)
