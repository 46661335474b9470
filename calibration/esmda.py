"""The ensemble smoother with multiple data assimilation (ES-MDA; Emerick and Reynolds 2013):
an iterative ensemble smoother that needs only whole runs. Each of `iterations` passes runs
the ensemble, perturbs the observations with inflated noise (alpha_i, sum of 1/alpha_i = 1)
and moves every member by the ensemble's own parameter-to-data covariance. For a linear
model with Gaussian prior and noise the final ensemble samples the posterior; so a parameter
the observations do not see keeps its prior spread, which is how the report shows it.

A member whose run failed takes no part in the update of the pass it failed in; its place in
the next pass is a new draw from the updated members' own Gaussian (their mean and the span of
their deviations), so the ensemble keeps its size and its spread."""

import numpy as np


def update(Z, D, y, sd, alpha, rng):
    """One ES-MDA step on the members that ran: Z (N x n) parameters, D (N x m) predictions."""
    n_members = Z.shape[0]
    Dw, yw = D / sd, y / sd  # whitened: the noise covariance becomes the identity
    dZ = Z - Z.mean(axis=0)
    dD = Dw - Dw.mean(axis=0)
    innovation = yw + np.sqrt(alpha) * rng.standard_normal(Dw.shape) - Dw
    # Each member moves by K (innovation), K = dZ^T dD (dD^T dD + alpha (N-1) I_m)^-1; solved in
    # the m x m form or, through the push-through identity, the N x N one, whichever is smaller.
    m = Dw.shape[1]
    if m <= n_members:
        gram = dD.T @ dD + alpha * (n_members - 1) * np.eye(m)
        return Z + np.linalg.solve(gram, innovation.T).T @ (dD.T @ dZ)
    gram = dD @ dD.T + alpha * (n_members - 1) * np.eye(n_members)
    return Z + innovation @ dD.T @ np.linalg.solve(gram, dZ)


def refill(Z, count, rng):
    """`count` new members drawn from the Gaussian of the rows of Z (mean + dZ^T w)."""
    dZ = Z - Z.mean(axis=0)
    w = rng.standard_normal((count, len(Z))) / np.sqrt(len(Z) - 1)
    return Z.mean(axis=0) + w @ dZ


def esmda(problem, members=32, iterations=4, seed=1):
    """Run ES-MDA; returns the history: per pass the ensemble, its predictions and its misfit."""
    rng = np.random.default_rng(seed)
    mean, sd = problem.prior()
    Z = problem.clip(mean + sd * rng.standard_normal((members, len(mean))))
    alpha = float(iterations)
    history = []
    for k in range(iterations + 1):
        D, ok = problem.evaluate(Z, f"pass {k + 1}/{iterations + 1}")
        history.append({"Z": Z.copy(), "D": D, "ok": ok, "misfit": problem.misfit(D[ok])})
        if ok.sum() < max(len(mean) + 2, members // 2):
            raise RuntimeError(f"pass {k + 1}: only {ok.sum()} of {members} runs succeeded; too few for an ensemble update (see failures.json)")
        if k == iterations:
            break
        updated = problem.clip(update(Z[ok], D[ok], problem.y, problem.sd, alpha, rng))
        Z = np.empty_like(Z)
        Z[ok] = updated
        Z[~ok] = problem.clip(refill(updated, int((~ok).sum()), rng))
    return history
