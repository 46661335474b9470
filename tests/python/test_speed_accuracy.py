"""The chart command end to end on small meshes and short windows (the real runs, fewer and
coarser): it writes its table, plot and data; for both geometries the 1D model and the coarser 3D mesh
have finite, non-zero errors against the finer 3D mesh wherever their coupling converged, and the
other schemes on the finer mesh reach its solution. Both geometries take their own finer mesh as
the reference (the chart proper takes the mesh studies' finest runs)."""

import dataclasses
import math

from speed_accuracy import AORTA, AORTA_STEP, SCHEMES, TUBE, main

GEOMETRIES = {
    "tube": dataclasses.replace(TUBE, meshes={"coarse": (8, 2, 10), "fine": (12, 3, 20)}, reference=None),
    "aorta": dataclasses.replace(AORTA, meshes={"coarse": (8, 2, 32), "fine": (12, 3, 48)}, stop=22 * AORTA_STEP, reference=None),
}


def test_the_chart_command_writes_its_table_and_plot(tmp_path):
    main(tmp_path, GEOMETRIES)
    text = (tmp_path / "speed-accuracy.md").read_text()
    sections = text.split("\n## ")[1:]
    assert len(sections) == 2
    for section, g in zip(sections, GEOMETRIES.values()):
        rows = [line.split("|") for line in section.splitlines() if line.startswith("| 1D") or line.startswith("| 3D")]
        assert len(rows) == 3 * len(SCHEMES)  # 1D and both meshes, each with every scheme
        reference = 2 * len(SCHEMES)  # the finer mesh, serial IQN-ILS
        for k in [0, len(SCHEMES), reference]:
            assert rows[k][2].strip() == "serial IQN-ILS" and rows[k][3].strip() == "ok", rows[k]  # serial IQN-ILS converges
        assert all(float(e) == 0 for e in rows[reference][6 : 6 + len(g.quantities)])
        for row in rows[:reference]:
            if row[3].strip() == "ok":
                errors = [float(x) for x in row[6 : 6 + len(g.quantities)]]
                assert all(math.isfinite(e) and 0 < e < 3 for e in errors), row
            else:
                assert row[3].strip() == "diverged", row
        for row in rows[reference + 1 :]:  # the other schemes on the reference mesh reach its solution
            assert row[3].strip() == "diverged" or all(float(e) < 1e-3 for e in row[6 : 6 + len(g.quantities)]), row
    assert (tmp_path / "speed-accuracy.png").stat().st_size > 10_000
    assert (tmp_path / "speed-accuracy.json").stat().st_size > 1_000
