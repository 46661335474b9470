"""The inverse problem the methods see: parameters in their estimation scale (log10 or as
is), runs through the engine, predictions against the observations. It numbers every run,
keeps the folders of failed ones and writes failures.json as they happen."""

import json
import time
from pathlib import Path

import numpy as np

from .spec import clip, point_values


class Problem:
    def __init__(self, spec, observations, model, engine, out, fail_runs=()):
        self.spec, self.obs, self.model, self.engine = spec, observations, model, engine
        # Runs made to fail on purpose (an override the master refuses): a drill of the
        # failure handling, for tests and for trying a cluster.
        self.fail_runs = set(fail_runs)
        self.out = Path(out)
        self.y, self.sd = observations.y, observations.sd
        self.runs, self.failures, self.evaluations = 0, [], []

    def prior(self):
        return (np.array([p.mean for p in self.spec.parameters]), np.array([p.sd for p in self.spec.parameters]))

    def start(self):
        return np.array([p.mean if p.start is None else p.start for p in self.spec.parameters])

    def clip(self, Z):
        return clip(self.spec.parameters, Z)

    def step_scale(self):
        """What a step is measured in: decades for a log parameter, its prior sd for a linear one."""
        return np.array([1.0 if p.log else p.sd for p in self.spec.parameters])

    def upper(self):
        return np.array([p.bounds[1] for p in self.spec.parameters])

    def values(self, z):
        """The `--set` values of one point (clipped to the bounds)."""
        return point_values(self.spec.parameters, self.clip(z))

    def evaluate(self, Z, title):
        """Run every row of Z; the predictions (NaN rows where a run failed) and the ok mask."""
        first = self.runs
        jobs = [(self.out / "runs" / f"run-{first + k:04d}", self.values(z)) for k, z in enumerate(Z)]
        for k, (_, values) in enumerate(jobs):
            if first + k in self.fail_runs:
                values["time.step"] = -1.0
        self.runs += len(jobs)
        start = time.time()
        results = self.engine.run(self.model, jobs, self.obs.columns(), title)
        D = np.full((len(Z), len(self.y)), np.nan)
        ok = np.zeros(len(Z), dtype=bool)
        for k, r in enumerate(results):
            if r["status"] == "ok":
                try:
                    D[k] = self.obs.predict(r["series"])
                    ok[k] = bool(np.all(np.isfinite(D[k])))
                    if not ok[k]:
                        r["message"] = "the run's observed columns hold NaN or infinity"
                except KeyError as e:
                    r["message"] = e.args[0]
            if not ok[k]:
                status = "failed" if r["status"] == "ok" else r["status"]  # ran, but not usable
                self.failures.append({"run": first + k, "stage": title, "status": status, "message": r["message"],
                                      "folder": r["out"], "values": r["values"]})
        self.evaluations.append({"title": title, "runs": len(Z), "failed": int((~ok).sum()), "wall_time_s": time.time() - start})
        (self.out / "failures.json").write_text(json.dumps(self.failures, indent=1))
        if not ok.any() and len(self.evaluations) == 1:
            raise RuntimeError(f"every run of the first evaluation failed; the first says: {self.failures[-len(Z)]['message']}")
        return D, ok

    def misfit(self, D):
        """Root-mean-square whitened residual of each row of D (1 at the noise level), averaged."""
        if len(D) == 0:
            return float("nan")
        return float(np.mean(np.sqrt(np.mean(((D - self.y) / self.sd) ** 2, axis=1))))
