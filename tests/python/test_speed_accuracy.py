"""The chart command end to end on two small meshes (the real runs, fewer and coarser): it
writes its table and plot, and the coarser 3D mesh and the 1D model have finite, non-zero
errors against the finer 3D mesh."""

import math

from speed_accuracy import main


def test_the_chart_command_writes_its_table_and_plot(tmp_path):
    main(tmp_path, meshes={"coarse": (8, 2, 10), "fine": (12, 3, 20)})
    rows = [line.split("|") for line in (tmp_path / "speed-accuracy.md").read_text().splitlines() if line.startswith("| 1D") or line.startswith("| 3D")]
    assert len(rows) == 1 + 3 + 1  # 1D, the coarse mesh with three schemes, the reference
    for row in rows[:-1]:
        assert row[3].strip() == "ok"
        errors = [float(x) for x in row[5:8]]
        assert all(math.isfinite(e) and 0 < e < 2 for e in errors), row
    assert (tmp_path / "speed-accuracy.png").stat().st_size > 10_000
