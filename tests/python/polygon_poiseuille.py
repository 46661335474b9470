"""Poiseuille flow in a regular polygon against the circle of the same area: the reference
that fluid-fmu's Poiseuille test (`poiseuille_gradient_centreline_and_mass_on_refined_meshes`)
needs, since its mesh's section is the inscribed polygon of `around` sides.

Solves −Δu = 1, u = 0 on the boundary, by P1 elements on polar rings of the polygon (dense,
numpy only), at 32 and 48 rings, and extrapolates (second order). Prints the centreline
velocity over 2Q/A and the flow over A²/(8π), both 1 for a circle.

    python polygon_poiseuille.py [sides]     (64 by default; about a minute)"""

import sys

import numpy as np


def solve(sides, rings):
    pts = [(0.0, 0.0)]
    for k in range(1, rings + 1):
        for j in range(sides):
            a = 2 * np.pi * j / sides
            pts.append((k / rings * np.cos(a), k / rings * np.sin(a)))
    pts = np.array(pts)

    def node(k, j):
        return 0 if k == 0 else 1 + (k - 1) * sides + j % sides

    tris = [(0, node(1, j), node(1, j + 1)) for j in range(sides)]
    for k in range(1, rings):
        for j in range(sides):
            a, b, c, d = node(k, j), node(k, j + 1), node(k + 1, j), node(k + 1, j + 1)
            tris += [(a, c, d), (a, d, b)]
    n = len(pts)
    stiffness, load = np.zeros((n, n)), np.zeros(n)
    for t in tris:
        p = pts[list(t)]
        jac = np.array([[p[1, 0] - p[0, 0], p[2, 0] - p[0, 0]], [p[1, 1] - p[0, 1], p[2, 1] - p[0, 1]]])
        area = abs(np.linalg.det(jac)) / 2
        grad = np.linalg.inv(jac).T @ np.array([[-1, 1, 0], [-1, 0, 1]])
        stiffness[np.ix_(t, t)] += area * grad.T @ grad
        load[list(t)] += area / 3
    free = np.arange(n - sides)  # the outer ring is the wall
    u = np.zeros(n)
    u[free] = np.linalg.solve(stiffness[np.ix_(free, free)], load[free])
    flow = load @ u  # exact ∫u for P1
    area = sides / 2 * np.sin(2 * np.pi / sides)
    return np.array([u[0] / (2 * flow / area), flow / (area**2 / (8 * np.pi))])


def main(args):
    sides = int(args[0]) if args else 64
    coarse, fine = solve(sides, 32), solve(sides, 48)
    limit = fine + (fine - coarse) * 32**2 / (48**2 - 32**2)
    print(f"{sides}-gon: centreline / (2Q/A) = {limit[0]:.5f}, Q / (A²G/(8πμ)) = {limit[1]:.5f} (48 rings: {fine[0]:.5f}, {fine[1]:.5f})")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
