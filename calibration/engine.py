"""The ensemble engine: Dask distributed. By default a local cluster of worker processes on
this machine (one thread each: a member is a master process of its own); with a scheduler
address the same members go to that cluster's workers, which must see the same paths (the
master, the packaged FMUs, the scene and the run folder) and this package (PYTHONPATH)."""

import sys
import time

from .runner import run_member


class Engine:
    def __init__(self, workers=2, scheduler=None, quiet=False):
        from dask.distributed import Client, LocalCluster
        self.quiet = quiet
        if scheduler:
            self.cluster = None
            self.client = Client(scheduler)
        else:
            self.cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                        dashboard_address=None, silence_logs=40)
            self.client = Client(self.cluster)
        self.where = scheduler or f"a local cluster of {workers} workers"

    def run(self, model, jobs, columns, title=""):
        """Run `jobs` = [(out folder, {name: value})]; the results in the same order. A member
        whose task raised or whose worker died comes back with status 'failed' and the reason."""
        from dask.distributed import as_completed
        if not jobs:
            return []
        futures = [self.client.submit(run_member, model, out, values, columns, pure=False) for out, values in jobs]
        index = {f.key: k for k, f in enumerate(futures)}
        results = [None] * len(jobs)
        done, failed, start = 0, 0, time.time()
        for future in as_completed(futures):
            k = index[future.key]
            try:
                results[k] = future.result()
            except Exception as e:  # the task or its worker died: the member failed, the ensemble goes on
                results[k] = {"values": jobs[k][1], "out": str(jobs[k][0]), "status": "failed", "series": None,
                              "message": f"{type(e).__name__}: {e}", "wall_time_s": float("nan")}
            done += 1
            failed += results[k]["status"] != "ok"
            line = f"{title}: {done}/{len(jobs)} runs, {failed} failed, {time.time() - start:.0f} s"
            if not self.quiet and sys.stderr.isatty():
                bar = "#" * (20 * done // len(jobs))
                sys.stderr.write(f"\r[{bar:<20}] {line}")
                sys.stderr.flush()
        if not self.quiet:
            sys.stderr.write(("\n" if sys.stderr.isatty() else f"{line}\n"))
        return results

    def close(self):
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()
