"""A calibration or sweep specification (TOML): the scene, the parameters, the observations,
the method and the engine. Every error names the key and says what would be accepted."""

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


class SpecError(ValueError):
    pass


@dataclass
class Parameter:
    """A scene value named as in `--set` (or several, which all take its value), estimated in
    log10 (scale = "log") or as is. Its prior is Gaussian in that scale: `prior = { mean, sd }`,
    or `bounds = [lo, hi]` (the mean in the middle, sd a quarter of the width; points are
    clipped to the bounds before they run). `start` (the least-squares method's first point;
    else the prior mean), `truth` (a twin experiment's value, for the report) and `values` (a
    sweep's grid) are in the scene's units."""
    names: list
    label: str
    log: bool
    mean: float
    sd: float
    bounds: tuple = (-math.inf, math.inf)
    start: float | None = None
    values: list = field(default_factory=list)
    truth: float | None = None

    @property
    def name(self):
        return self.names[0]

    def to_model(self, z):
        """The value the scene gets for the estimated coordinate z (already within bounds)."""
        return 10.0**z if self.log else z

    def to_scale(self, value):
        return math.log10(value) if self.log else value


@dataclass
class Spec:
    path: Path
    scene: Path
    sets: list
    parameters: list
    observations: dict
    targets: list
    method: dict
    engine: dict
    sweep: dict


def clip(parameters, Z):
    """Points (rows of Z, in the estimation scale) moved inside the parameters' bounds."""
    lo = [p.bounds[0] for p in parameters]
    hi = [p.bounds[1] for p in parameters]
    return np.clip(Z, lo, hi)


def point_values(parameters, z):
    """The `--set` values of one point z (estimation scale, within bounds): {key: value}."""
    return {n: p.to_model(float(v)) for p, v in zip(parameters, z) for n in p.names}


def is_number(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def check_keys(table, allowed, where):
    """`table` must be a table whose keys are all in `allowed`: a misspelt key is an error."""
    if not isinstance(table, dict):
        raise SpecError(f"{where}: expected a table, got {table!r}")
    unknown = sorted(set(table) - set(allowed))
    if unknown:
        raise SpecError(f"{where}: unknown key(s) {', '.join(unknown)}; the keys are {', '.join(sorted(allowed))}")
    return table


def _get(table, key, kind, where, default=None, required=False):
    if key not in table:
        if required:
            raise SpecError(f"{where}: '{key}' is missing")
        return default
    value = table[key]
    if kind is float:
        if not is_number(value):
            raise SpecError(f"{where}.{key} = {value!r}: expected a finite number")
        return float(value)
    if not isinstance(value, kind) or isinstance(value, bool) and kind is not bool:
        raise SpecError(f"{where}.{key} = {value!r}: expected {getattr(kind, '__name__', kind)}")
    return value


PARAMETER_KEYS = {"name", "label", "scale", "prior", "bounds", "start", "truth", "values"}


def _parameter(k, table, file):
    where = f"{file}: parameters[{k}]"
    check_keys(table, PARAMETER_KEYS, where)
    raw = table.get("name")
    names = [raw] if isinstance(raw, str) else raw
    if not (isinstance(names, list) and names and all(isinstance(n, str) and n for n in names)):
        raise SpecError(f"{where}: give name = \"<key as for --set>\", or a list of keys that all take the value")
    scale = _get(table, "scale", str, where, "log")
    if scale not in ("log", "linear"):
        raise SpecError(f"{where}.scale = '{scale}': give \"log\" (estimated as log10) or \"linear\"")
    p = Parameter(names, _get(table, "label", str, where, names[0]), scale == "log", math.nan, math.nan)

    def scene_value(key, value):
        if not is_number(value) or (p.log and not value > 0):
            raise SpecError(f"{where}.{key} = {value!r}: give a number in the scene's units" + (" (positive: the scale is log)" if p.log else ""))
        return p.to_scale(float(value))

    for v in _get(table, "values", list, where, []):
        scene_value("values", v)  # checked; a grid keeps the scene's units
        p.values.append(float(v))
    if "prior" in table and "bounds" in table:
        raise SpecError(f"{where}: give prior or bounds, not both")
    if "prior" in table:
        prior = check_keys(table["prior"], {"mean", "sd"}, where + ".prior")
        p.mean = _get(prior, "mean", float, where + ".prior", required=True)
        p.sd = _get(prior, "sd", float, where + ".prior", required=True)
        if not p.sd > 0:
            raise SpecError(f"{where}.prior.sd = {p.sd}: must be positive")
    elif "bounds" in table:
        b = table["bounds"]
        if not (isinstance(b, list) and len(b) == 2):
            raise SpecError(f"{where}.bounds = {b!r}: give [lo, hi]")
        p.bounds = (scene_value("bounds", b[0]), scene_value("bounds", b[1]))
        if not p.bounds[0] < p.bounds[1]:
            raise SpecError(f"{where}.bounds = {b}: lo must be below hi")
        p.mean, p.sd = 0.5 * (p.bounds[0] + p.bounds[1]), 0.25 * (p.bounds[1] - p.bounds[0])
    elif not p.values:
        raise SpecError(f"{where} ('{p.label}'): give prior = {{ mean, sd }} (in log10 units for scale = \"log\"), bounds = [lo, hi] or values = [...]")
    if any(not p.bounds[0] <= p.to_scale(v) <= p.bounds[1] for v in p.values):
        raise SpecError(f"{where}.values: {p.values} reach outside the bounds")
    if "start" in table:
        p.start = scene_value("start", table["start"])
        if not p.bounds[0] <= p.start <= p.bounds[1]:
            raise SpecError(f"{where}.start = {table['start']}: outside the bounds")
    if "truth" in table:
        p.truth = scene_value("truth", table["truth"])
    return p


def load(path):
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except OSError as e:
        raise SpecError(f"{path}: cannot read it ({e.strerror})")
    except tomllib.TOMLDecodeError as e:
        raise SpecError(f"{path}: not valid TOML: {e}")
    where = str(path)
    check_keys(data, {"scene", "set", "parameters", "observations", "targets", "method", "engine", "sweep"}, where)
    scene = path.parent / _get(data, "scene", str, where, required=True)
    if not scene.is_file():
        raise SpecError(f"{where}: scene = '{data['scene']}': there is no {scene} (the path is relative to the spec file)")
    sets = _get(data, "set", list, where, [])
    if not all(isinstance(s, str) and "=" in s for s in sets):
        raise SpecError(f"{where}: set = {sets}: give overrides as strings \"key=value\", as for --set")
    tables = _get(data, "parameters", list, where, required=True)
    if not tables:
        raise SpecError(f"{where}: parameters is empty; give at least one [[parameters]] table")
    parameters = [_parameter(k, t, path) for k, t in enumerate(tables)]
    names = [n for p in parameters for n in p.names]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise SpecError(f"{where}: {twice} named by more than one parameter")
    engine = check_keys(data.get("engine", {}), {"workers", "scheduler", "timeout"}, where + ": [engine]")
    if "workers" in engine and not (isinstance(engine["workers"], int) and not isinstance(engine["workers"], bool) and engine["workers"] >= 1):
        raise SpecError(f"{where}: [engine] workers = {engine['workers']!r}: give an integer of at least 1")
    if "scheduler" in engine and not isinstance(engine["scheduler"], str):
        raise SpecError(f"{where}: [engine] scheduler = {engine['scheduler']!r}: give an address such as \"tcp://host:8786\"")
    if "timeout" in engine and not (is_number(engine["timeout"]) and engine["timeout"] > 0):
        raise SpecError(f"{where}: [engine] timeout = {engine['timeout']!r}: give the seconds a run may take (> 0)")
    return Spec(path, scene.resolve(), sets, parameters,
                _get(data, "observations", dict, where, {}), _get(data, "targets", list, where, []),
                _get(data, "method", dict, where, {}), engine, _get(data, "sweep", dict, where, {}))
