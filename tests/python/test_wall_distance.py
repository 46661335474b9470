"""The regional wall distance (wall_distance.py): the closest point of a triangle against a
dense sampling of it, a plate against itself moved by δ (δ in every region, exactly), and the
errors that name what is missing."""

import numpy as np
import pytest

from wall_distance import closest_on_triangles, measure, summary


def test_the_closest_point_of_a_triangle_is_no_farther_than_any_sample_of_it():
    rng = np.random.default_rng(1)
    a, b, c = np.array([0.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]), np.array([0.2, 0.9, 0.0])
    p = rng.uniform(-1.0, 2.0, (400, 3))  # points in every Voronoi region of the triangle
    n = len(p)
    q = closest_on_triangles(p, np.tile(a, (n, 1)), np.tile(b, (n, 1)), np.tile(c, (n, 1)))
    d = np.linalg.norm(p - q, axis=1)
    u = np.linspace(0.0, 1.0, 201)
    s, t = np.meshgrid(u, u)
    inside = s + t <= 1.0
    samples = a + s[inside][:, None] * (b - a) + t[inside][:, None] * (c - a)
    brute = np.sqrt(((p[:, None, :] - samples[None]) ** 2).sum(axis=2)).min(axis=1)
    # The closest point is on the triangle, so never farther than the best sample, and the
    # samples are 1/200 apart: at most that much closer.
    assert (d <= brute + 1e-12).all()
    assert np.abs(d - brute).max() < 5e-3


def plate(folder, name, shift, regions=True, displacement=True):
    """A 1 cm square plate of 8 × 8 cells in two regions (x < 0.5, x > 0.5), as a one-snapshot
    series at t = 0 and t = 0.1; `shift` moves it along z."""
    import meshio

    g = np.linspace(0.0, 1.0, 9)
    x, y = np.meshgrid(g, g)
    points = np.column_stack([x.ravel(), y.ravel(), np.zeros(81)])
    tri = []
    for j in range(8):
        for i in range(8):
            k = 9 * j + i
            tri += [[k, k + 1, k + 10], [k, k + 10, k + 9]]
    tri = np.array(tri)
    region = np.where(points[tri].mean(axis=1)[:, 0] < 0.5, 1, 2)
    entries = []
    for step, t in enumerate([0.0, 0.1]):
        data = {"displacement": np.tile([0.0, 0.0, shift], (81, 1))} if displacement else {}
        points_here = points if displacement else points + [0.0, 0.0, shift]
        mesh = meshio.Mesh(points_here, [("triangle", tri)], point_data=data, cell_data={"region": [region]} if regions else {})
        file = f"{name}-{step:05}.vtu"
        mesh.write(folder / file)
        entries.append(f'<DataSet timestep="{t!r}" group="" part="0" file="{file}"/>')
    pvd = folder / f"{name}.pvd"
    pvd.write_text('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1"><Collection>\n' + "\n".join(entries) + "\n</Collection></VTKFile>\n")
    return pvd


def test_a_plate_moved_by_delta_is_delta_from_itself_in_every_region(tmp_path):
    run = plate(tmp_path, "run", 0.0)
    assert all(linf == 0.0 and l2 == 0.0 for _, _, linf, l2 in measure(run, run))
    # The reference given deformed (no displacement field), 0.01 cm off the plane.
    reference = plate(tmp_path, "reference", 0.01, regions=False, displacement=False)
    rows = measure(run, reference)
    assert [(t, name) for t, name, _, _ in rows] == [(0.0, "region 1"), (0.0, "region 2"), (0.1, "region 1"), (0.1, "region 2")]
    for _, _, linf, l2 in rows:
        assert linf == pytest.approx(0.01, rel=1e-12) and l2 == pytest.approx(0.01, rel=1e-12)
    assert summary(rows)["region 2"] == pytest.approx((0.01, 0.01), rel=1e-12)


def test_a_missing_time_or_region_field_is_named(tmp_path):
    run = plate(tmp_path, "run", 0.0)
    other = plate(tmp_path, "other", 0.0)
    other.write_text(other.read_text().replace('timestep="0.1"', 'timestep="0.2"'))
    with pytest.raises(SystemExit, match=r"other.pvd: no surface at t = 0.1"):
        measure(run, other)
    bare = plate(tmp_path, "bare", 0.0, regions=False)
    with pytest.raises(SystemExit, match=r"bare-00000.vtu: no 'region' cell field"):
        measure(bare, run)
