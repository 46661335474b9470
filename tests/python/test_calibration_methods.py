"""The calibration methods against the closed-form posterior of a linear model with Gaussian
prior and noise, y = G z + e (calibration/esmda.py, lm.py), with a problem that evaluates G z
in place of runs. For such a model ES-MDA's final ensemble samples the posterior (Emerick and
Reynolds 2013) and Gauss-Newton is exact in one step."""

import sys

import numpy as np

from conftest import ROOT

sys.path.insert(0, str(ROOT))
from calibration.esmda import esmda  # noqa: E402
from calibration.lm import lm  # noqa: E402

# Three parameters; the third is unseen by the data (a zero column of G).
G = np.array([[1.0, 0.5, 0.0], [0.2, -1.0, 0.0], [2.0, 0.3, 0.0], [0.0, 1.5, 0.0]])
MEAN, PRIOR_SD = np.array([1.0, -1.0, 2.0]), np.array([1.0, 0.5, 0.8])
TRUTH = np.array([2.0, -0.5, 3.0])
SD = np.full(4, 0.1)
Y = G @ TRUTH + SD * np.random.default_rng(3).standard_normal(4)


class LinearProblem:
    y, sd = Y, SD

    def __init__(self, fail_every=0):
        self.fail_every, self.runs = fail_every, 0

    def prior(self):
        return MEAN, PRIOR_SD

    def start(self):
        return MEAN.copy()

    def clip(self, Z):
        return Z

    def upper(self):
        return np.full(3, np.inf)

    def step_scale(self):
        return np.ones(3)

    def misfit(self, D):
        return float(np.mean(np.sqrt(np.mean(((D - Y) / SD) ** 2, axis=1))))

    def evaluate(self, Z, title):
        ok = np.ones(len(Z), dtype=bool)
        if self.fail_every:
            ok[(self.runs + np.arange(len(Z))) % self.fail_every == 0] = False
        self.runs += len(Z)
        D = Z @ G.T
        D[~ok] = np.nan
        return D, ok


def posterior():
    precision = G.T @ np.diag(1 / SD**2) @ G + np.diag(1 / PRIOR_SD**2)
    cov = np.linalg.inv(precision)
    return cov @ (G.T @ (Y / SD**2) + MEAN / PRIOR_SD**2), cov


def test_esmda_samples_the_linear_gaussian_posterior_and_leaves_an_unseen_parameter_its_prior():
    mean, cov = posterior()
    last = esmda(LinearProblem(), members=4000, iterations=4, seed=2)[-1]
    Z = last["Z"]
    # Sampling error of 4000 members: sd/63 on the mean, about 2% on a variance.
    assert np.all(np.abs(Z.mean(axis=0) - mean) < 0.05 * np.sqrt(np.diag(cov))), (Z.mean(axis=0), mean)
    assert np.allclose(np.cov(Z, rowvar=False).diagonal(), cov.diagonal(), rtol=0.1)
    assert abs(Z[:, 2].std() / PRIOR_SD[2] - 1) < 0.05


def test_esmda_keeps_its_ensemble_size_when_members_fail():
    problem = LinearProblem(fail_every=7)
    history = esmda(problem, members=400, iterations=4, seed=2)
    assert [len(h["Z"]) for h in history] == [400] * 5
    assert [int((~h["ok"]).sum()) for h in history] == [58, 57, 57, 57, 57]
    # The refilled ensemble still samples the posterior; with 343 members each pass's spurious
    # correlations move the unseen parameter's mean by up to 0.35 sd (0.19 without failures).
    mean, cov = posterior()
    last = history[-1]
    Z = last["Z"][last["ok"]]
    sd = np.sqrt(np.diag(cov))
    assert np.all(np.abs(Z.mean(axis=0) - mean) < 0.5 * sd), (Z.mean(axis=0) - mean) / sd
    assert np.allclose(Z.std(axis=0) / sd, 1, atol=0.1), Z.std(axis=0) / sd


def test_levenberg_marquardt_reaches_the_posterior_mode_and_covariance():
    mean, cov = posterior()
    history, covariance, reason = lm(LinearProblem(), max_iterations=20, tolerance=1e-12)
    assert np.allclose(history[-1]["z"], mean, atol=1e-6), (history[-1]["z"], mean)
    assert np.allclose(covariance, cov, rtol=1e-6, atol=1e-12)
    assert reason.startswith("converged")
    assert np.isclose(np.sqrt(covariance[2, 2]), PRIOR_SD[2])
    # At the default tolerance it stops once a step would gain less than 1e-3 of m/2 noise
    # variances: within a few hundredths of a posterior sd of the mode.
    history, _, reason = lm(LinearProblem())
    assert np.all(np.abs(history[-1]["z"] - mean) < 0.1 * np.sqrt(np.diag(cov))), (history[-1]["z"] - mean) / np.sqrt(np.diag(cov))
    assert reason.startswith("converged")
