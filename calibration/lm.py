"""Levenberg-Marquardt on the whitened misfit with the prior as pseudo-observations:
r(z) = [(g(z) - y) / sd ; (z - mean) / prior_sd], z in the estimation scale (log10 or as is).
Each iteration runs one difference per parameter in parallel (step fd_step x prior sd, forward,
or backward at an upper bound or where the forward run failed), then trial steps, raising
Levenberg's damping (lambda I) until the cost falls. The Gauss-Newton covariance (J^T J)^-1
of the last Jacobian is the estimate's uncertainty; a parameter the data do not see keeps its
prior sd there."""

import numpy as np

# Trial steps per iteration, each with 4 times the damping of the one before (up to 4^10).
TRIALS = 10


def lm(problem, max_iterations=12, fd_step=0.02, tolerance=1e-3, damping=1.0):
    """Returns (history, covariance, reason): per iteration the point, cost, misfit and
    predictions; the covariance at the last Jacobian; why it stopped."""
    mean, prior_sd = problem.prior()
    z = problem.clip(problem.start()[None, :])[0]
    n = len(z)
    h = fd_step * prior_sd

    def residual(d, z):
        return np.concatenate([(d - problem.y) / problem.sd, (z - mean) / prior_sd])

    def record(z, d):
        r = residual(d, z)
        history.append({"z": z.copy(), "cost": 0.5 * r @ r, "misfit": problem.misfit(d[None, :]), "d": d})
        return r, 0.5 * r @ r

    D0, ok0 = problem.evaluate(z[None, :], "start")
    if not ok0[0]:
        raise RuntimeError("the run at the starting point failed (see failures.json)")
    d = D0[0]
    history = []
    for it in range(max_iterations):
        r, cost = record(z, d)
        steps = np.where(z + h > problem.upper(), -h, h)
        D, ok = problem.evaluate(z + np.diag(steps), f"iteration {it + 1}: Jacobian")
        retry = np.flatnonzero(~ok)
        if len(retry):  # a failed difference: the other side once
            steps[retry] = -steps[retry]
            D2, ok2 = problem.evaluate(z + np.diag(steps)[retry], f"iteration {it + 1}: differences again")
            if not ok2.all():
                raise RuntimeError(f"iteration {it + 1}: both differences of parameter(s) {[int(k) + 1 for k in retry[~ok2]]} failed (see failures.json)")
            D[retry] = D2
        # The steps as run: a point beyond a bound runs at the bound.
        steps = np.diag(problem.clip(z + np.diag(steps))) - z
        if np.any(np.abs(steps) < 0.5 * h):
            raise RuntimeError(f"iteration {it + 1}: parameter(s) {[int(k) + 1 for k in np.flatnonzero(np.abs(steps) < 0.5 * h)]} have no room for a difference between their bounds")
        J = np.vstack([((D - d) / steps[:, None] / problem.sd).T, np.diag(1.0 / prior_sd)])
        JtJ, g = J.T @ J, J.T @ r
        covariance = np.linalg.inv(JtJ)
        # The cost is in noise variances, m/2 for m data met at their noise level: a gain below
        # `tolerance` of the cost, or of m/2 once the data are met closer than that, is no progress.
        enough = tolerance * max(cost, 0.5 * len(problem.y))
        step = -np.linalg.solve(JtJ + damping * np.eye(n), g)
        if cost - 0.5 * np.sum((r + J @ step) ** 2) < enough:
            return history, covariance, f"converged: the step's predicted gain is below {tolerance:g} of max(cost, data/2)"
        for _ in range(TRIALS):
            trial = problem.clip((z + step)[None, :])[0]
            Dt, okt = problem.evaluate(trial[None, :], f"iteration {it + 1}: step (damping {damping:.1e})")
            rt = residual(Dt[0], trial) if okt[0] else None
            if rt is not None and 0.5 * rt @ rt < cost:
                damping = max(damping / 3, 1e-7)
                break
            damping *= 4
            step = -np.linalg.solve(JtJ + damping * np.eye(n), g)
        else:
            # Near a minimum the runs' own noise (the coupling tolerance) outweighs what a
            # shorter step could still gain.
            return history, covariance, f"converged: none of {TRIALS} shorter steps lowers the cost"
        moved = np.max(np.abs(trial - z) / problem.step_scale())
        z, d = trial, Dt[0]
        if cost - 0.5 * rt @ rt < enough or moved < 1e-3:
            record(z, d)
            return history, covariance, f"converged: the cost fell by less than {tolerance:g} of max(cost, data/2), or the step was below 1e-3 (decades, or prior sds of a linear parameter)"
    record(z, d)
    return history, covariance, f"not converged: max_iterations = {max_iterations} reached"
