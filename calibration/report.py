"""The calibration report in the run folder: report.md (the estimate against the prior and,
in a twin experiment, the truth; runs, failures and misfit per pass), fit.png (the estimate's
series against the observations, with the last ensemble's 5-95% band) and parameters.png
(each parameter's path from prior to estimate)."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _fit_plot(out, observations, history, final, method):
    """The observations against the estimate's run: one panel per observed series, one for
    the scalar targets (relative to each target)."""
    predicted = observations.predict(final["series"])
    pieces = list(zip(observations.split(observations.y), observations.split(observations.sd), observations.split(predicted)))
    band = None
    if method == "esmda":
        last = history[-1]
        band = [observations.split(q) for q in np.percentile(last["D"][last["ok"]], [5, 95], axis=0)]
    series = [k for k, ((b, _), _, _) in enumerate(pieces) if b.times is not None]
    targets = [k for k, ((b, _), _, _) in enumerate(pieces) if b.times is None]
    panels = len(series) + (1 if targets else 0)
    fig, axes = plt.subplots(panels, 1, figsize=(8, 2.6 * panels), squeeze=False)
    for ax, k in zip(axes[:, 0], series):
        (b, y), _, (_, got) = pieces[k]
        ax.plot(b.times, y, ".", ms=3, color="0.4", label="observations")
        if band is not None:
            ax.fill_between(b.times, band[0][k][1], band[1][k][1], alpha=0.3, label="last ensemble, 5-95%")
        ax.plot(b.times, got, "C3", label="estimate")
        ax.set_title(b.label, fontsize=9)
        ax.legend(fontsize=7)
    if targets:
        ax = axes[-1, 0]
        x = np.arange(len(targets))
        values = np.array([pieces[k][0][1][0] for k in targets])
        sds = np.array([pieces[k][1][1][0] for k in targets])
        got = np.array([pieces[k][2][1][0] for k in targets])
        ax.errorbar(x, np.zeros(len(x)), yerr=2 * sds / np.abs(values), fmt="o", color="0.4", label="target, ±2 sd")
        ax.plot(x, got / values - 1, "C3x", label="estimate")
        ax.set_xticks(x, [pieces[k][0][0].label for k in targets], rotation=30, ha="right", fontsize=7)
        ax.set_ylabel("relative to target")
        ax.legend(fontsize=7)
    axes[-1, 0].set_xlabel("t (s)" if not targets else "")
    fig.tight_layout()
    fig.savefig(out / "fit.png", dpi=110)
    plt.close(fig)


def _parameter_plot(out, spec, result, history, method):
    n = len(spec.parameters)
    fig, axes = plt.subplots(1, n, figsize=(2.4 * n + 1, 3), squeeze=False)
    for j, (ax, p) in enumerate(zip(axes[0], spec.parameters)):
        if method == "esmda":
            for k, h in enumerate(history):
                z = h["Z"][:, j]
                ax.plot(np.full(len(z), k), z, ".", color="C0", alpha=0.4, ms=3)
            ax.set_xlabel("pass")
        else:
            ax.plot([h["z"][j] for h in history], "o-")
            ax.set_xlabel("iteration")
        e = result["parameters"][j]
        ax.axhline(e["estimate"], color="C3", lw=1, label="estimate")
        ax.axhspan(p.mean - 2 * p.sd, p.mean + 2 * p.sd, color="0.9", zorder=0, label="prior ±2 sd")
        if p.truth is not None:
            ax.axhline(p.truth, color="k", ls="--", lw=1, label="truth")
        ax.set_title(p.label, fontsize=9)
        ax.set_ylabel("log10" if p.log else "")
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "parameters.png", dpi=110)
    plt.close(fig)


def write(out, spec, observations, result, history, final, method):
    _parameter_plot(out, spec, result, history, method)
    if final["status"] == "ok":
        _fit_plot(out, observations, history, final, method)
    lines = [f"# Calibration of {spec.scene.name} ({method})", "",
             f"Spec: `{spec.path}`. Engine: {result['engine']}. {result['runs']} runs "
             f"({result['failed_runs']} failed, listed in `failures.json`), {result['wall_time_s']:.0f} s.", "",
             "| parameter | scale | prior | estimate ± sd | value | truth | error | sd / prior sd |",
             "|---|---|---|---|---|---|---|---|"]
    for e in result["parameters"]:
        truth = f"{e['truth']:.3f}" if "truth" in e else "–"
        error = f"{e['error']:+.3f}" if "error" in e else "–"
        lines.append(f"| {e['label']} | {e['scale']} | {e['prior_mean']:.3f} ± {e['prior_sd']:.3f} | "
                     f"{e['estimate']:.3f} ± {e['sd']:.3f} | {e['value']:.4g} | {truth} | {error} | "
                     f"{e['sd'] / e['prior_sd']:.2f}{'' if e['identified'] else ' (not seen: above 0.5)'} |")
    lines += ["", "Misfit (root-mean-square residual in noise sd, 1 at the noise level) per "
              + ("pass, ensemble mean" if method == "esmda" else "iteration") + ": "
              + ", ".join(f"{m:.3g}" for m in result["misfit"]) + f"; stopped: {result['stopped']}.", ""]
    run = result["estimate_run"]
    lines.append(f"The estimate, run once more: `{run['folder']}`, {run['status']}"
                 + (f", misfit {run['misfit']:.3g}." if "misfit" in run else f": {run['message']}"))
    lines += ["", "![parameters](parameters.png)", ""]
    if final["status"] == "ok":
        lines += ["![fit](fit.png)", ""]
    (out / "report.md").write_text("\n".join(lines))
