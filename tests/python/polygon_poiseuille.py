"""Poiseuille flow in a regular polygon against the circle of the same area: the reference
that fluid-fmu's Poiseuille test (`poiseuille_gradient_centreline_and_mass_on_refined_meshes`)
needs, since its mesh's section is the inscribed polygon of `around` sides.

Solves −Δu = 1, u = 0 on the boundary, by P1 elements on the polygon: rings of `sides × k`
nodes spaced evenly along each ring's polygon edges (so that the mesh is refined around as
well as across; with one node per corner only, the discrete solution would be constant along
each ring's edges, a one-dimensional problem), conjugate gradients on a sparse matrix in numpy.
Two meshes, (rings, k) = (48, 4) and (96, 8), extrapolated at second order. Prints the centreline
velocity over 2Q/A and the flow over A²/(8π), both 1 for a circle.

    python polygon_poiseuille.py [sides]     (64 by default; about a minute)"""

import sys

import numpy as np


def mesh(sides, rings, k):
    """Nodes and triangles: the centre, then `rings` scaled copies of the polygon, each with
    sides·k nodes evenly along its edges; the centre is fanned to the first."""
    per = sides * k
    corners = np.array([(np.cos(2 * np.pi * j / sides), np.sin(2 * np.pi * j / sides)) for j in range(sides + 1)])
    ring = np.array([corners[j // k] + (corners[j // k + 1] - corners[j // k]) * (j % k) / k for j in range(per)])
    pts = [np.zeros(2)] + [ring * (r / rings) for r in range(1, rings + 1)]
    pts = np.vstack(pts)

    def node(r, j):
        return 0 if r == 0 else 1 + (r - 1) * per + j % per

    tris = [(0, node(1, j), node(1, j + 1)) for j in range(per)]
    for r in range(1, rings):
        for j in range(per):
            a, b, c, d = node(r, j), node(r, j + 1), node(r + 1, j), node(r + 1, j + 1)
            tris += [(a, c, d), (a, d, b)]
    return pts, np.array(tris), per


def solve(sides, rings, k):
    pts, tris, per = mesh(sides, rings, k)
    n = len(pts)
    x, y = pts[tris, 0], pts[tris, 1]  # (t, 3) each
    det = (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (x[:, 2] - x[:, 0]) * (y[:, 1] - y[:, 0])
    area = np.abs(det) / 2
    # ∇φ_a = (y_b − y_c, x_c − x_b) / det for (a, b, c) a cyclic order.
    nxt, prv = [1, 2, 0], [2, 0, 1]
    gx = (y[:, nxt] - y[:, prv]) / det[:, None]
    gy = (x[:, prv] - x[:, nxt]) / det[:, None]
    local = area[:, None, None] * (gx[:, :, None] * gx[:, None, :] + gy[:, :, None] * gy[:, None, :])
    rows, cols = np.repeat(tris, 3, axis=1).ravel(), np.tile(tris, 3).ravel()
    vals = local.ravel()
    load = np.zeros(n)
    np.add.at(load, tris.ravel(), np.repeat(area / 3, 3))
    free = np.ones(n, bool)
    free[n - per:] = False  # the outer ring is the wall

    def apply(x):
        y = np.bincount(rows, weights=vals * x[cols], minlength=n)
        y[~free] = 0.0
        return y

    u, r = np.zeros(n), load * free
    d, rr = r.copy(), r @ r
    for _ in range(20 * n):
        q = apply(d)
        alpha = rr / (d @ q)
        u += alpha * d
        r -= alpha * q
        new = r @ r
        if np.sqrt(new) < 1e-13 * np.sqrt(load @ load):
            break
        d, rr = r + new / rr * d, new
    flow = load @ u  # exact ∫u for P1
    polygon = sides / 2 * np.sin(2 * np.pi / sides)
    return np.array([u[0] / (2 * flow / polygon), flow / (polygon**2 / (8 * np.pi))])


def main(args):
    sides = int(args[0]) if args else 64
    coarse, fine = solve(sides, 48, 4), solve(sides, 96, 8)
    limit = fine + (fine - coarse) / 3
    print(f"{sides}-gon: centreline / (2Q/A) = {limit[0]:.6f}, Q / (A²G/(8πμ)) = {limit[1]:.6f} "
          f"(meshes (48, 4): {coarse[0]:.6f}, {coarse[1]:.6f}; (96, 8): {fine[0]:.6f}, {fine[1]:.6f})")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
