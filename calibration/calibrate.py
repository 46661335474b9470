"""The `calibrate` workflow: check the spec and the scene, run the chosen method, run the
estimate once more (kept as a run folder), and write estimate.json, report.md and the plots."""

import json
import math
import time
from pathlib import Path

import numpy as np

from . import report
from .engine import Engine
from .esmda import esmda
from .lm import lm
from .observations import Observations
from .problem import Problem
from .runner import Model, run_member
from .spec import SpecError, point_values

# Each method's settings: (kind, smallest value, default).
SETTINGS = {
    "esmda": {"members": (int, 2, 32), "iterations": (int, 1, 4), "seed": (int, 0, 1)},
    "lm": {"max_iterations": (int, 1, 12), "fd_step": (float, 1e-12, 0.02), "tolerance": (float, 1e-15, 1e-3), "damping": (float, 1e-12, 1.0)},
}


def _settings(spec, method):
    where = f"{spec.path}: [method] {method}"
    given = spec.method.get(method, {})
    if not isinstance(given, dict):
        raise SpecError(f"{where}: expected a table such as {method} = {{ {', '.join(SETTINGS[method])} }}")
    unknown = sorted(set(given) - set(SETTINGS[method]))
    if unknown:
        raise SpecError(f"{where}: unknown setting(s) {unknown}; the settings are {', '.join(SETTINGS[method])}")
    settings = {}
    for key, (kind, least, default) in SETTINGS[method].items():
        value = given.get(key, default)
        good = isinstance(value, int) and not isinstance(value, bool) if kind is int else isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
        if not good or value < least:
            raise SpecError(f"{where}.{key} = {value!r}: give {'an integer' if kind is int else 'a number'} of at least {least:g}")
        settings[key] = kind(value)
    return settings


def prepare(spec, master, fmu_dir, method=None):
    """Everything that can be refused before a run is spent: the method and its settings, the
    priors, the observations, and `master check` of the scene at the starting values."""
    unknown = sorted(set(spec.method) - {"name", *SETTINGS})
    if unknown:
        raise SpecError(f"{spec.path}: [method] has unknown key(s) {unknown}; it takes name = \"esmda\" or \"lm\" and the tables esmda = {{ ... }} and lm = {{ ... }}")
    method = method or spec.method.get("name", "esmda")
    if not isinstance(method, str) or method not in SETTINGS:
        raise SpecError(f"{spec.path}: method {method!r}: one of {', '.join(SETTINGS)}")
    settings = {m: _settings(spec, m) for m in SETTINGS if m in spec.method or m == method}[method]
    if method == "esmda" and settings["members"] < len(spec.parameters) + 2:
        raise SpecError(f"{spec.path}: [method] esmda.members = {settings['members']}: give at least the parameters + 2 = {len(spec.parameters) + 2}")
    for p in spec.parameters:
        if math.isnan(p.mean):
            raise SpecError(f"{spec.path}: parameter '{p.label}' has only values (a sweep's grid); a calibration needs prior = {{ mean, sd }} or bounds = [lo, hi]")
    observations = Observations(spec)
    model = Model(str(master), str(spec.scene), str(fmu_dir), spec.sets, spec.engine.get("timeout"))
    start = np.array([p.mean if p.start is None else p.start for p in spec.parameters])
    refused = model.check(point_values(spec.parameters, start))
    if refused:
        raise SpecError(f"{spec.path}: the master refuses the scene at the parameters' starting values: {refused}")
    return method, settings, observations, model


def calibrate(spec, out, prepared, workers=2, scheduler=None, quiet=False, fail_runs=()):
    method, settings, observations, model = prepared
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    start = time.time()
    engine = Engine(workers=workers, scheduler=scheduler, quiet=quiet)
    reason = f"{settings.get('iterations')} updates ({settings.get('iterations', 0) + 1} passes), as set" if method == "esmda" else ""
    try:
        problem = Problem(spec, observations, model, engine, out, fail_runs)
        if method == "esmda":
            history = esmda(problem, **settings)
            last = history[-1]
            members = last["Z"][last["ok"]]
            mean, cov = members.mean(axis=0), np.atleast_2d(np.cov(members, rowvar=False))
        else:
            history, cov, reason = lm(problem, **settings)
            mean = history[-1]["z"]
        final = run_member(model, out / "estimate", problem.values(mean), observations.columns(), keep=True)
    finally:
        engine.close()
    result = {
        "method": method, "settings": settings, "stopped": reason, "engine": engine.where, "runs": problem.runs + 1,
        "failed_runs": len(problem.failures), "wall_time_s": time.time() - start,
        "misfit": [h["misfit"] for h in history],
        "evaluations": problem.evaluations,
        "parameters": [],
        "estimate_run": {"folder": str(out / "estimate"), "status": final["status"], "message": final["message"]},
    }
    if final["status"] == "ok":
        result["estimate_run"]["misfit"] = problem.misfit(observations.predict(final["series"])[None, :])
    for k, p in enumerate(spec.parameters):
        sd = float(np.sqrt(cov[k, k]))
        entry = {"name": p.name, "names": p.names, "label": p.label, "scale": "log10" if p.log else "linear",
                 "prior_mean": p.mean, "prior_sd": p.sd, "estimate": float(mean[k]), "sd": sd,
                 "value": p.to_model(float(mean[k])), "identified": bool(sd < 0.5 * p.sd)}
        if p.truth is not None:
            entry["truth"] = p.truth
            entry["error"] = float(mean[k] - p.truth)
        result["parameters"].append(entry)
    (out / "estimate.json").write_text(json.dumps(result, indent=1))
    report.write(out, spec, observations, result, history, final, method)
    return result
