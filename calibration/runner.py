"""One model evaluation: a `master run` of the scene with the member's `--set` overrides into a
run folder of its own. It returns plain data (so a Dask worker can send it back): the status
of the run, the columns asked for, and what went wrong if it failed. A failed run's folder is
kept for diagnosis; a good one is removed unless asked to keep it."""

import json
import os
import shutil
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

from .observations import read_csv


@dataclass
class Model:
    """How to run the scene: the master binary, the folder of packaged components, the
    overrides every run gets, and how long a run may take (s; None: no limit)."""
    master: str
    scene: str
    fmu_dir: str
    sets: list
    timeout: float | None = None

    def _overrides(self, values):
        args = []
        for s in list(self.sets) + [f"{name}={value!r}" for name, value in values.items()]:
            args += ["--set", s]
        return args

    def check(self, values):
        """`master check` of the scene with these values: the master's message if it refuses
        them (a misspelt parameter, a value out of range), else None."""
        try:
            done = subprocess.run([self.master, "check", self.scene, "--fmu-dir", self.fmu_dir] + self._overrides(values), capture_output=True, text=True)
        except OSError as e:
            return f"cannot start the master {self.master}: {e}"
        return None if done.returncode == 0 else done.stderr.strip()

    def command(self, out, values):
        return [self.master, "run", self.scene, "--out", str(out), "--fmu-dir", self.fmu_dir, "--quiet"] + self._overrides(values)


def _read_columns(path, columns):
    """`columns` of a run's series.csv (None: all), with its first column as 'time'."""
    data = read_csv(path)
    t = data.pop(next(iter(data)))
    columns = list(data) if columns is None else columns
    missing = [c for c in columns if c not in data]
    if missing:
        raise KeyError(f"series.csv has no column(s) {missing}; add them to the scene's [output] variables")
    return {"time": t, **{c: data[c] for c in columns}}


def run_member(model, out, values, columns, keep=False):
    """Run one member into `out` and read `columns` of its series (None: all). Returns
    {status, series, message, wall_time_s, out}; status is the master's ('ok', 'diverged',
    'error', 'stopped') or 'failed' when the process gave no final summary (crashed, killed,
    timed out, not started)."""
    out = Path(out)
    if out.exists():
        shutil.rmtree(out)
    start = time.time()
    try:
        # Members run side by side, one per worker (a core each): a member's fluid keeps to one
        # thread unless FSI_THREADS says otherwise (its results do not depend on it).
        env = {**os.environ, "FSI_THREADS": os.environ.get("FSI_THREADS", "1")}
        done = subprocess.run(model.command(out, values), capture_output=True, text=True, timeout=model.timeout, env=env)
        code, stderr = done.returncode, done.stderr
    except subprocess.TimeoutExpired:
        code, stderr = None, f"killed after the engine's timeout of {model.timeout} s"
    except OSError as e:
        code, stderr = None, f"cannot start the master: {e}"
    result = {"values": values, "out": str(out), "wall_time_s": time.time() - start, "series": None}
    summary = out / "summary.json"
    if code is None or not summary.exists():  # killed, not started, or crashed before its summary
        result.update(status="failed", message=stderr.strip()[-800:] if code is None else f"no summary.json (exit code {code}): {stderr.strip()[-800:]}")
        return result
    info = json.loads(summary.read_text())
    status = info.get("status", "error")
    if status == "running":  # the master died mid-run: its summary is the one written at start
        status = "failed"
    if status != "ok":
        reason = info.get("message") or info.get("error") or stderr.strip()[-800:]
        result.update(status=status, message=f"the run ended '{status}': {reason}")
        return result
    try:
        result["series"] = _read_columns(out / "series.csv", columns)
    except (KeyError, ValueError, OSError) as e:
        result.update(status="failed", message=f"{out / 'series.csv'}: {e.args[0] if isinstance(e, KeyError) else e}")
        return result
    result.update(status="ok", message="")
    if not keep:
        shutil.rmtree(out, ignore_errors=True)
    return result
