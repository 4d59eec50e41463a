"""Polynomial response surface with cross-validated ridge regularisation."""

from __future__ import annotations

import numpy as np
from sklearn.model_selection import KFold

from ._base import BaseSurrogate
from .predictors import PolynomialPredictor, features, monomials


class PolynomialSurrogate(PolynomialPredictor, BaseSurrogate):
    """Polynomial response surface, ridge-regularised, multi-output.

    Every monomial of the encoded inputs up to ``degree`` (all interactions
    with ``interactions=True``), fitted by ridge regression to each target's
    transformed and standardised values.  The penalty of each target is
    chosen by ``cv``-fold cross-validation from ``alphas`` unless ``alpha``
    is given.

    Parameters
    ----------
    degree : int, default 2
        Polynomial degree (2: a second-order response surface).
    interactions : bool, default True
        Include products of different inputs.
    alpha : float or None, default None
        Fixed ridge penalty; None chooses one per target by cross-validation.
    alphas : sequence of float or None, default None
        Candidate penalties (default ``logspace(-8, 3, 23)``).
    cv : int, default 5
        Folds for choosing the penalty and estimating the residual spread.
    transforms : "auto", a kind or dict of target to kind, default "auto"
        Per-target output transform (:mod:`surrogates.transforms`).
    log_inputs : "auto", None or list of str, default "auto"
        Numeric inputs to log before standardising; "auto" logs a positive
        input spanning a decade or more whose log is less skewed than itself
        (radii and stiffnesses sampled on a log scale).
    domain_neighbors : int, default 5
    domain_quantile : float, default 0.99
        The nearness test of :class:`surrogates.domain.Domain`.
    random_state : int, default 0
        Seed of the cross-validation folds.

    Attributes
    ----------
    coef_ : ndarray of shape (n_features, n_targets)
        Coefficients on the monomial features (standardised target scale).
    intercept_ : ndarray of shape (n_targets,)
    alpha_ : ndarray of shape (n_targets,)
        The penalty used for each target.
    residual_std_ : ndarray of shape (n_targets,)
        Cross-validated residual standard deviation on the transformed scale.
    cv_r2_ : ndarray of shape (n_targets,)
        Cross-validated R² on the transformed scale.

    Notes
    -----
    ``predict(X, return_std=True)`` gives the out-of-fold residual standard
    deviation, assumed homoscedastic on the *transformed* scale, carried to
    the target's units by the first-order delta method
    (``std_y = |dy/dt| * std_t``): for a log target it is proportional to the
    prediction.  It measures the fit's typical error where there is data, not
    the growth of error away from it; use the domain test for that.
    """

    def __init__(self, degree=2, interactions=True, alpha=None, alphas=None, cv=5,
                 transforms="auto", log_inputs="auto", domain_neighbors=5,
                 domain_quantile=0.99, random_state=0):
        self.degree = degree
        self.interactions = interactions
        self.alpha = alpha
        self.alphas = alphas
        self.cv = cv
        self.transforms = transforms
        self.log_inputs = log_inputs
        self.domain_neighbors = domain_neighbors
        self.domain_quantile = domain_quantile
        self.random_state = random_state

    def _fit_core(self, Z, T):
        if int(self.degree) < 1:
            raise ValueError(f"degree must be at least 1, got {self.degree!r}")
        groups = [len(v) for v in self.categories_.values()]
        self.parent_, self.factor_, self.degrees_ = monomials(
            len(self.numeric_inputs_), groups, int(self.degree), bool(self.interactions))
        F = features(Z, self.parent_, self.factor_)
        self.feature_mean_ = F.mean(axis=0)
        std = F.std(axis=0)
        self.feature_scale_ = np.where(std > 0, std, 1.0)
        Fs = (F - self.feature_mean_) / self.feature_scale_
        if self.alpha is not None:
            alphas = np.array([float(self.alpha)])
        else:
            alphas = np.asarray(np.logspace(-8, 3, 23) if self.alphas is None else self.alphas,
                                dtype=float)
        if alphas.size == 0 or np.any(~np.isfinite(alphas)) or np.any(alphas < 0):
            raise ValueError("alphas must be finite non-negative penalties")
        n, k = T.shape
        folds = max(2, min(int(self.cv), n))
        errors = np.zeros((alphas.size, n, k))
        splitter = KFold(folds, shuffle=True, random_state=self.random_state)
        for train, test in splitter.split(Fs):
            pred = self._ridge_path(Fs[train], T[train], Fs[test], alphas)
            errors[:, test, :] = pred - T[test]
        mse = (errors ** 2).mean(axis=1)                  # (n_alphas, n_targets)
        best = mse.argmin(axis=0)
        self.alpha_ = alphas[best]
        residual = errors[best, :, np.arange(k)].T        # (n, n_targets), standardised
        self.residual_std_ = np.sqrt((residual ** 2).mean(axis=0)) * self.target_scale_
        self.cv_r2_ = 1.0 - (residual ** 2).sum(axis=0) / np.maximum(
            ((T - T.mean(axis=0)) ** 2).sum(axis=0), 1e-300)
        beta = np.empty((Fs.shape[1], k))
        intercept = np.empty(k)
        for a in np.unique(self.alpha_):
            cols = np.flatnonzero(self.alpha_ == a)
            b, c = self._ridge(Fs, T[:, cols], a)
            beta[:, cols], intercept[cols] = b, c
        # Fold the feature standardisation into the coefficients.
        self.coef_ = beta / self.feature_scale_[:, None]
        self.intercept_ = intercept - self.feature_mean_ @ self.coef_

    @staticmethod
    def _gram(F, T):
        """Centring means and the eigen-decomposition of the centred Gram matrix."""
        mean_f, mean_t = F.mean(axis=0), T.mean(axis=0)
        Fc = F - mean_f
        eigval, V = np.linalg.eigh(Fc.T @ Fc)
        return mean_f, mean_t, np.maximum(eigval, 0.0), V, V.T @ (Fc.T @ (T - mean_t))

    @classmethod
    def _ridge(cls, F, T, alpha):
        mean_f, mean_t, eigval, V, VtFtT = cls._gram(F, T)
        beta = V @ (VtFtT / (eigval + alpha)[:, None])
        return beta, mean_t - mean_f @ beta

    @classmethod
    def _ridge_path(cls, F, T, F_test, alphas):
        mean_f, mean_t, eigval, V, VtFtT = cls._gram(F, T)
        proj = (F_test - mean_f) @ V
        return np.stack([proj @ (VtFtT / (eigval + a)[:, None]) + mean_t for a in alphas])
