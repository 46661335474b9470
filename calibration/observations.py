"""What a run is compared with: time series read from a CSV (first column time, then scene
output columns) and scalar targets (the max, min or mean of a column over a window, or its
mean as a share of another column's). Both become one vector y with standard deviations sd,
and `predict` maps a run's series onto the same vector."""

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .spec import SpecError, check_keys, is_number

STATISTICS = ("max", "min", "mean", "share")


def read_csv(path):
    """A CSV with a header row as {column: array}."""
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        raise SpecError(f"{path}: cannot read it ({e.strerror})")
    if len(rows) < 2:
        raise SpecError(f"{path}: needs a header row and at least one row of numbers")
    try:
        data = np.array([[float(x) for x in r] for r in rows[1:]])
    except ValueError as e:
        raise SpecError(f"{path}: {e}")
    return {name: data[:, k] for k, name in enumerate(rows[0])}


@dataclass
class Block:
    """One stretch of y: a column's samples at `times`, or one target statistic."""
    label: str
    column: str
    times: np.ndarray | None = None
    statistic: str | None = None
    of: str | None = None
    window: tuple = (-np.inf, np.inf)


def _window(table, where):
    w = table.get("window", [-np.inf, np.inf])
    if not (isinstance(w, list) and len(w) == 2 and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in w) and w[0] < w[1]):
        raise SpecError(f"{where}.window = {w!r}: give [t0, t1] in seconds, t0 < t1")
    return (float(w[0]), float(w[1]))


class Observations:
    def __init__(self, spec):
        self.blocks, ys, sds = [], [], []
        obs = spec.observations
        if obs:
            where = f"{spec.path}: observations"
            check_keys(obs, {"file", "columns", "noise", "window"}, where)
            if not isinstance(obs.get("file"), str):
                raise SpecError(f"{where}: give file = \"<csv>\" (time, then scene output columns), relative to the spec")
            data = read_csv(spec.path.parent / obs["file"])
            time_name = next(iter(data))
            t = data.pop(time_name)
            lo, hi = _window(obs, where)
            keep = (t >= lo) & (t <= hi)
            if not keep.any():
                raise SpecError(f"{where}.window = [{lo}, {hi}]: no row of {obs['file']} lies in it")
            columns = obs.get("columns", list(data))
            if not (isinstance(columns, list) and columns and all(isinstance(c, str) for c in columns)):
                raise SpecError(f"{where}.columns = {columns!r}: give a list of the file's column names")
            missing = [c for c in columns if c not in data]
            if missing:
                raise SpecError(f"{where}.columns: {missing} not in {obs['file']} (its columns: {list(data)})")
            noise = obs.get("noise")
            for c in columns:
                y = data[c][keep]
                rel = noise.get(c) if isinstance(noise, dict) else noise
                if not is_number(rel) or not rel > 0:
                    raise SpecError(f"{where}.noise: give a relative noise level > 0 (sd = noise x max |y| of the column's observations), one number or {{ \"<column>\" = level }} for every column; '{c}' has {rel!r}")
                if not np.max(np.abs(y)) > 0:
                    raise SpecError(f"{where}: column '{c}' is zero throughout, so a relative noise level gives it no sd")
                self.blocks.append(Block(c, c, times=t[keep]))
                ys.append(y)
                sds.append(np.full(len(y), rel * np.max(np.abs(y))))
        for k, tg in enumerate(spec.targets):
            where = f"{spec.path}: targets[{k}]"
            check_keys(tg, {"label", "column", "statistic", "of", "window", "value", "sd"}, where)
            stat = tg.get("statistic")
            if stat not in STATISTICS:
                raise SpecError(f"{where}.statistic = {stat!r}: one of {', '.join(STATISTICS)}")
            if not isinstance(tg.get("column"), str):
                raise SpecError(f"{where}: give column = \"<scene output column>\"")
            if stat == "share" and not isinstance(tg.get("of"), str):
                raise SpecError(f"{where}: a share needs of = \"<column>\", the column it is a share of")
            for key in ("value", "sd"):
                if not is_number(tg.get(key)):
                    raise SpecError(f"{where}: give {key} = <number>")
            if not tg["sd"] > 0:
                raise SpecError(f"{where}.sd = {tg['sd']}: must be positive")
            label = tg.get("label", f"{stat}({tg['column']})")
            self.blocks.append(Block(label, tg["column"], statistic=stat, of=tg.get("of"), window=_window(tg, where)))
            ys.append(np.array([float(tg["value"])]))
            sds.append(np.array([float(tg["sd"])]))
        if not self.blocks:
            raise SpecError(f"{spec.path}: nothing to compare with; give [observations] (a CSV of series) or [[targets]]")
        self.y, self.sd = np.concatenate(ys), np.concatenate(sds)
        self.sizes = [len(v) for v in ys]

    def columns(self):
        """The scene output columns a run must provide."""
        cols = {b.column for b in self.blocks} | {b.of for b in self.blocks if b.of}
        return sorted(cols)

    def predict(self, series):
        """A run's series ({column: array}, with 'time') as the vector that y observes."""
        t = series["time"]
        out = []
        for b in self.blocks:
            for c in (b.column, b.of):
                if c and c not in series:
                    raise KeyError(f"the run has no column '{c}'; add it to the scene's [output] variables")
            if b.times is not None:
                if b.times[0] < t[0] - 1e-12 or b.times[-1] > t[-1] + 1e-12:
                    raise KeyError(f"the observations of '{b.column}' span t = {b.times[0]:g} to {b.times[-1]:g} s, the run {t[0]:g} to {t[-1]:g} s; give a window within the run or run longer")
                out.append(np.interp(b.times, t, series[b.column]))
                continue
            sel = (t >= b.window[0]) & (t <= b.window[1])
            if not sel.any():
                raise KeyError(f"target {b.label}: the run has no samples in the window {b.window}")
            v = series[b.column][sel]
            if b.statistic == "share":
                value = np.mean(v) / np.mean(series[b.of][sel])
            else:
                value = {"max": np.max, "min": np.min, "mean": np.mean}[b.statistic](v)
            out.append(np.array([value]))
        return np.concatenate(out)

    def split(self, vector):
        """`vector` (like y) cut into its blocks: [(block, piece)]."""
        edges = np.cumsum([0] + self.sizes)
        return [(b, vector[edges[k]:edges[k + 1]]) for k, b in enumerate(self.blocks)]
