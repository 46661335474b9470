"""The aorta's results, with and without tissue support, from two run folders (scenes/aorta.toml
and scenes/aorta-nosupport.toml): pressures and flows at each outlet, the cycle-to-cycle change,
the wall displacement per region (peak, RMS, oscillation), and two plots.

    python aorta_report.py RUN_WITH RUN_WITHOUT OUT_DIR [--stem aorta-ports]
    python aorta_report.py --cycles RUN [RUN ...]

writes OUT_DIR/aorta-results.md (tables), OUT_DIR/aorta-outlets.png and OUT_DIR/aorta-displacement.png
(with --stem S: S-results.md and so on, for scenes/S.toml and scenes/S-nosupport.toml).
`cargo xtask aorta` runs both scenes and this script into docs/. With --cycles it prints, per
run of any aorta scene (rigid included), the cycle-to-cycle change, the mean pressure drop from
the brachiocephalic port to the descending outlet per cycle, how much of the last cycle the
descending outlet's flow is reversed, and per outlet its last cycle's systolic/diastolic
pressure, share of the outflow and least flow."""

import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from run_output import read_series  # noqa: E402

PERIOD = 60.0 / 67.0
MMHG = 1333.22
# Rp + Rd of the four outlets (Table 1), in the order of OUTLETS: over a periodic cycle each
# carries its mean pressure over this.
RESISTANCES = [500.0 + 8500.0, 1900.0 + 32200.0, 750.0 + 12500.0, 150.0 + 2500.0]
OUTLETS = ["brachiocephalic (port 1)", "left carotid (port 2)", "left subclavian (port 3)", "descending aorta (outlet 4)"]
FLOWS = ["fluid.port1.flow", "fluid.port2.flow", "fluid.port3.flow", "fluid.outlet.flow"]
PRESSURES = [f"outlet{k}.pressure" for k in range(1, 5)]
REGIONS = ["ascending aorta and arch", "opposite to spine", "spine vicinity", "spine"]


def cycles(s):
    """Index ranges of the complete cycles."""
    t = s["time"]
    n = int(round(t[-1] / PERIOD + 1e-6))
    edges = [int(np.argmin(np.abs(t - k * PERIOD))) for k in range(n + 1)]
    return [range(edges[k], edges[k + 1] + 1) for k in range(n)]


def change(s, c1, c2):
    """Largest change of any outlet pressure between two cycles, against its range, in %."""
    worst = 0.0
    for p in PRESSURES:
        a, b = s[p][list(c1)], s[p][list(c2)]
        m = min(len(a), len(b))
        worst = max(worst, np.max(np.abs(a[:m] - b[:m])) / (np.max(b) - np.min(b)))
    return 100 * worst


def oscillation(t, y):
    """RMS of y minus its moving average over 1/50 of a cycle: the part no heartbeat explains."""
    dt = t[1] - t[0]
    w = max(3, int(round(PERIOD / 50 / dt)) | 1)
    smooth = np.convolve(y, np.ones(w) / w, mode="same")
    core = slice(w, len(y) - w)
    return np.sqrt(np.mean((y - smooth)[core] ** 2))


def volume_mismatch(s):
    """Largest |fluid volume change − wall swept volume| against the largest swept volume: the
    fluid's change is ∫ (inlet flow − the four outflows) dt by the trapezoidal rule."""
    net = s["fluid.probe[1].flow"] - sum(s[f] for f in FLOWS)
    fluid = np.concatenate([[0.0], np.cumsum(0.5 * np.diff(s["time"]) * (net[1:] + net[:-1]))])
    swept = s["wall.wall.swept_volume"]
    return np.max(np.abs(fluid - swept)) / np.max(np.abs(swept))


def main(with_run, without_run, out, stem="aorta"):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    runs = {"with support": read_series(with_run), "without support": read_series(without_run)}
    title = "The thoracic aorta" if stem == "aorta" else f"The thoracic aorta ({stem})"
    lines = [f"# {title}, with and without tissue support", ""]
    regenerate = "`cargo xtask aorta`" if stem == "aorta" else f"`cargo xtask run` of both scenes, then `python tests/python/aorta_report.py RUN_WITH RUN_WITHOUT docs --stem {stem}`"
    lines += [f"Runs: `{Path(with_run).name}` (scenes/{stem}.toml) and `{Path(without_run).name}` (scenes/{stem}-nosupport.toml); "
              f"regenerate with {regenerate}. Values over the last complete cycle.", ""]
    for (label, s), run in zip(runs.items(), [with_run, without_run]):
        summary = json.loads((Path(run) / "summary.json").read_text())
        cs = cycles(s)
        last = list(cs[-1])
        lines += [f"## {label}", ""]
        changes = [change(s, cs[k], cs[k + 1]) for k in range(len(cs) - 1)]
        lines += [f"{len(cs)} cycles; cycle-to-cycle change of the outlet pressures (largest over the outlets, against the "
                  f"pressure range): " + ", ".join(f"{c:.2f}%" for c in changes) + ".", ""]
        lines += ["Per cycle: systolic pressure at the descending outlet " + ", ".join(f"{np.max(s[PRESSURES[3]][list(c)]) / MMHG:.1f}" for c in cs)
                  + " mmHg; wall swept volume at the cycle's end " + ", ".join(f"{s['wall.wall.swept_volume'][c[-1]]:.2f}" for c in cs) + " cm³.", ""]
        lines += [f"Fluid volume change against the wall's swept volume: {volume_mismatch(s):.1e} of the largest swept volume. "
                  f"{summary['steps']} steps, {summary['iterations_mean']:.2f} coupling iterations per step, {summary['wall_time_s']:.0f} s.", ""]
        lines += ["| outlet | systolic (mmHg) | diastolic (mmHg) | mean flow (mL/s) | share of the outflow |", "|---|---|---|---|---|"]
        means = [np.mean(s[f][last]) for f in FLOWS]
        for name, p, q in zip(OUTLETS, PRESSURES, means):
            lines.append(f"| {name} | {np.max(s[p][last]) / MMHG:.1f} | {np.min(s[p][last]) / MMHG:.1f} | {q:.2f} | {100 * q / sum(means):.1f}% |")
        lines += ["", f"Inflow {np.mean(s['inflow.flow'][last]):.2f} mL/s mean; outflow {sum(means):.2f} mL/s.", ""]
    lines += ["## Wall displacement per region (mean radial displacement from the diastolic reference, cm)", ""]
    lines += ["| region | peak with | peak without | RMS with | RMS without | oscillation with | oscillation without |", "|---|---|---|---|---|---|---|"]
    for k, region in enumerate(REGIONS):
        col = f"wall.region[{k + 1}].displacement"
        row = [region]
        values = {}
        for label, s in runs.items():
            last = list(cycles(s)[-1])
            y = s[col][last]
            values[label] = (np.max(np.abs(y)), np.sqrt(np.mean(y**2)), oscillation(s["time"][last], y))
        for i in range(3):
            row += [f"{values['with support'][i]:.3e}", f"{values['without support'][i]:.3e}"]
        lines.append("| " + " | ".join(row) + " |")
    lines += ["", "Oscillation: the RMS of the displacement minus its moving average over 1/50 of a cycle.", ""]
    (out / f"{stem}-results.md").write_text("\n".join(lines) + "\n")

    fig, axes = plt.subplots(2, 4, figsize=(16, 6), sharex=True)
    for label, s in runs.items():
        last = list(cycles(s)[-1])
        t = s["time"][last] - s["time"][last[0]]
        for k in range(4):
            axes[0, k].plot(t, s[PRESSURES[k]][last] / MMHG, label=label)
            axes[1, k].plot(t, s[FLOWS[k]][last], label=label)
            axes[0, k].set_title(OUTLETS[k])
    axes[0, 0].set_ylabel("pressure (mmHg)")
    axes[1, 0].set_ylabel("flow (mL/s)")
    for a in axes[1]:
        a.set_xlabel("time in the last cycle (s)")
    axes[0, 0].legend()
    fig.tight_layout()
    fig.savefig(out / f"{stem}-outlets.png", dpi=100)

    fig, axes = plt.subplots(1, 4, figsize=(16, 3.5), sharex=True)
    for label, s in runs.items():
        last = list(cycles(s)[-1])
        t = s["time"][last] - s["time"][last[0]]
        for k, region in enumerate(REGIONS):
            axes[k].plot(t, 10 * s[f"wall.region[{k + 1}].displacement"][last], label=label)
            axes[k].set_title(region)
            axes[k].set_xlabel("time in the last cycle (s)")
    axes[0].set_ylabel("mean radial displacement (mm)")
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(out / f"{stem}-displacement.png", dpi=100)
    print(f"wrote {out / f'{stem}-results.md'}, {out / f'{stem}-outlets.png'}, {out / f'{stem}-displacement.png'}")


def print_cycles(run):
    s = read_series(run)
    cs = cycles(s)
    changes = ", ".join(f"{change(s, cs[k], cs[k + 1]):.2f}%" for k in range(len(cs) - 1))
    drops = ", ".join(f"{(np.mean(s[PRESSURES[0]][list(c)]) - np.mean(s[PRESSURES[3]][list(c)])) / MMHG:.2f}" for c in cs)
    last = list(cs[-1])
    q = s[FLOWS[3]][last]
    print(f"{run}: {len(cs)} cycles; change {changes}; mean drop port 1 to outlet 4 per cycle {drops} mmHg; "
          f"last cycle: descending flow reversed {100 * np.mean(q < 0):.0f}% of the time, least {q.min():.1f} mL/s")
    means = [np.mean(s[f][last]) for f in FLOWS]
    for name, p, f, m in zip(OUTLETS, PRESSURES, FLOWS, means):
        print(f"  {name}: {np.max(s[p][last]) / MMHG:.1f}/{np.min(s[p][last]) / MMHG:.1f} mmHg, "
              f"{100 * m / sum(means):.2f}% of the outflow, least flow {np.min(s[f][last]):.1f} mL/s")


if __name__ == "__main__":
    if len(sys.argv) >= 3 and sys.argv[1] == "--cycles":
        for run in sys.argv[2:]:
            print_cycles(run)
    elif len(sys.argv) == 4:
        main(*sys.argv[1:])
    elif len(sys.argv) == 6 and sys.argv[4] == "--stem":
        main(*sys.argv[1:4], stem=sys.argv[5])
    else:
        sys.exit(__doc__)
