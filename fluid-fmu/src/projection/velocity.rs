//! Step 1: the velocity's advection–diffusion matrix (one scalar matrix for the three
//! components) and right-hand sides, with pⁿ explicit. Rows of Dirichlet nodes go to the
//! reaction store; the matrix gets identity rows there.

use linalg::parallel::{self, split_rows};

use super::{Projection, STRIDE};
use crate::three_d::element::{dot, mass, ElementState, StepCoefficients, Tet};
use crate::three_d::Point;

/// What every element's terms read: the mesh, the step's coefficients and the explicit
/// fields.
#[derive(Clone, Copy)]
struct Inputs<'a> {
    tets: &'a [[usize; 4]],
    geometry: &'a [Tet],
    convection: &'a [Point],
    history: &'a [Point],
    p: &'a [f64],
    c: StepCoefficients,
}

/// One element's state, its four history loads (ρ(h, φ_a) + τ(ρh, ū·∇φ_a)) and ∇pⁿ.
#[inline(always)]
fn element_terms(inputs: &Inputs<'_>, e: usize) -> (ElementState, [Point; 4], Point) {
    let (t, tet) = (&inputs.tets[e], &inputs.geometry[e]);
    let es = ElementState::new(tet, t.map(|i| inputs.convection[i]), &inputs.c);
    let hist = t.map(|i| inputs.history[i]);
    let grad_p: Point = [0, 1, 2].map(|k| (0..4).map(|b| inputs.p[t[b]] * tet.grad[b][k]).sum());
    let loads = es.history_loads(tet, inputs.c.rho, &hist);
    (es, loads, grad_p)
}

/// The assembly's blocks: block b owns the free (non-Dirichlet) rows `rows[b]..rows[b + 1]`
/// of the matrix and right-hand sides, and the reaction rows of the Dirichlet nodes
/// `dirichlet[b]..dirichlet[b + 1]` (in Dirichlet order, which need not follow the nodes'),
/// and runs over the elements that touch either, in their order.
pub(super) struct AssemblyBlocks {
    rows: Vec<usize>,
    dirichlet: Vec<usize>,
    elements: Vec<Vec<u32>>,
}

impl AssemblyBlocks {
    /// Blocks of the rows `rows` (the pattern's blocks) and as many of the Dirichlet nodes.
    pub(super) fn new(rows: &[usize], tets: &[[usize; 4]], dirichlet_index: &[u32]) -> AssemblyBlocks {
        let blocks = rows.len() - 1;
        let nd = dirichlet_index.iter().filter(|&&d| d != u32::MAX).count();
        let dirichlet: Vec<usize> = (0..=blocks).map(|b| nd * b / blocks).collect();
        let block_of = |bounds: &[usize], i: usize| bounds.partition_point(|&b| b <= i) - 1;
        let mut elements = vec![Vec::new(); blocks];
        let mut touched = Vec::with_capacity(4);
        for (e, t) in tets.iter().enumerate() {
            touched.clear();
            touched.extend(t.iter().map(|&i| match dirichlet_index[i] {
                u32::MAX => block_of(rows, i),
                d => block_of(&dirichlet, d as usize),
            }));
            touched.sort_unstable();
            touched.dedup();
            touched.iter().for_each(|&b| elements[b].push(e as u32));
        }
        AssemblyBlocks { rows: rows.to_vec(), dirichlet, elements }
    }
}

/// One block's share of the assembly's outputs.
struct AssemblyPart<'a> {
    values: &'a mut [f64],
    rhs: [&'a mut [f64]; 3],
    reactions: &'a mut [f64],
    reaction_rhs: &'a mut [Point],
}

impl Projection {
    /// A thread per block (`AssemblyBlocks`): each adds only into the rows it owns, so every
    /// entry still sums its elements in their order, the same bits as one block. An element
    /// that touches two blocks' rows is computed by both.
    pub(super) fn assemble_velocity(&mut self, dt: f64, a0: f64, explicit: &[Point]) {
        let n = self.nodes.len();
        self.velocity_values.fill(0.0);
        self.velocity_rhs.fill(0.0);
        self.reaction_values.fill(0.0);
        for r in &mut self.reaction_rhs {
            *r = [0.0; 3];
        }
        let rho = self.params.rho;
        let inputs = Inputs {
            tets: &self.tets,
            geometry: &self.geometry,
            convection: &self.convection,
            history: &self.history,
            p: &self.state.p,
            c: StepCoefficients { rho, mu: self.params.mu, dt, a0 },
        };
        let (pattern, slots, dirichlet_index, reaction_start) = (&*self.pattern, &self.slots[..], &self.dirichlet_index[..], &self.reaction_start[..]);
        let blocks = &self.assembly_blocks;
        let (rows, dirichlet) = (&blocks.rows[..], &blocks.dirichlet[..]);
        let row_ptr = pattern.row_ptr();
        let slot_bounds: Vec<usize> = rows.iter().map(|&i| row_ptr[i]).collect();
        let reaction_bounds: Vec<usize> = dirichlet.iter().map(|&d| reaction_start[d]).collect();
        let mut rhs: Vec<_> = self.velocity_rhs.chunks_mut(n).map(|column| split_rows(column, 1, rows).into_iter()).collect();
        let mut reactions = split_rows(&mut self.reaction_values, 1, &reaction_bounds).into_iter();
        let mut reaction_rhs = split_rows(&mut self.reaction_rhs, 1, dirichlet).into_iter();
        let parts: Vec<AssemblyPart<'_>> = split_rows(&mut self.velocity_values, 1, &slot_bounds)
            .into_iter()
            .map(|values| AssemblyPart {
                values,
                rhs: [0, 1, 2].map(|k| rhs[k].next().expect("a part per block")),
                reactions: reactions.next().expect("a part per block"),
                reaction_rhs: reaction_rhs.next().expect("a part per block"),
            })
            .collect();
        parallel::run(parts, |block, part| {
            let (own_rows, own_dirichlet) = (rows[block]..rows[block + 1], dirichlet[block]..dirichlet[block + 1]);
            let (first_slot, first_reaction) = (slot_bounds[block], reaction_bounds[block]);
            for &e in &blocks.elements[block] {
                let e = e as usize;
                let (t, tet) = (&inputs.tets[e], &inputs.geometry[e]);
                let (es, loads, grad_p) = element_terms(&inputs, e);
                let v4 = tet.volume / 4.0;
                for a in 0..4 {
                    let ia = t[a];
                    let d = dirichlet_index[ia];
                    if d == u32::MAX && own_rows.contains(&ia) {
                        for k in 0..3 {
                            // (∂_k pⁿ, φ_a) + τ(∂_k pⁿ, ū·∇φ_a), moved to the right. The
                            // gradient form leaves μ∂ũ/∂n = 0 on traction boundaries, whose
                            // pressure the projection imposes: a jump of the boundary pressure
                            // then enters through the pressure step as a potential flow, not
                            // as an impulse on the boundary's layer of cells (which, at the
                            // wall, made the inlet corner ring with 10× the flow's speed).
                            let pressure = -(v4 + es.tau * tet.volume * es.streamline[a]) * grad_p[k];
                            part.rhs[k][ia - own_rows.start] += loads[a][k] + pressure;
                        }
                        for b in 0..4 {
                            part.values[slots[e][4 * a + b] as usize - first_slot] += es.pair_k(tet, &inputs.c, a, b);
                        }
                    } else if d != u32::MAX && own_dirichlet.contains(&(d as usize)) {
                        let d = d as usize;
                        for k in 0..3 {
                            part.reaction_rhs[d - own_dirichlet.start][k] += loads[a][k];
                        }
                        let row = pattern.row_start(ia);
                        for b in 0..4 {
                            let pair = es.pair(tet, &inputs.c, a, b);
                            let at = reaction_start[d] + STRIDE * (slots[e][4 * a + b] as usize - row) - first_reaction;
                            part.reactions[at] += pair.k;
                            for k in 0..3 {
                                part.reactions[at + 1 + k] += pair.g[k];
                            }
                            part.reactions[at + 4] += mass(tet, a, b);
                        }
                    }
                }
            }
        });
        self.assemble_backflow(rho);
        // Dirichlet rows: identity, the start-of-step velocity on the right.
        for (d, &i) in self.dirichlet.iter().enumerate() {
            let own = self.pattern.diagonal_slot(i);
            let start = self.pattern.row_start(i);
            self.velocity_values[start..start + self.pattern.row(i).len()].fill(0.0);
            self.velocity_values[own] = 1.0;
            for k in 0..3 {
                self.velocity_rhs[k * n + i] = explicit[d][k];
            }
        }
    }

    /// Backflow stabilization on the traction boundaries, −βρ ∫ (u*·n)₋ φ_b φ_a where the
    /// convecting flow enters. (Their load −P ∫ φ_a n goes to the reactions in `finish_step`:
    /// step 1 itself does not read the traction pressures.)
    fn assemble_backflow(&mut self, rho: f64) {
        let beta = self.params.backflow;
        if beta == 0.0 {
            return;
        }
        for boundary in self.traction.iter().filter(|b| b.backflow) {
            for (t, av) in boundary.triangles.iter().zip(&boundary.area_vectors) {
                let mean: Point = [0, 1, 2].map(|k| t.iter().map(|&i| self.convection[i][k]).sum::<f64>() / 3.0);
                let inflow = dot(mean, *av).min(0.0); // (u*·n)₋ times the area
                if inflow == 0.0 {
                    continue;
                }
                for &ia in t {
                    for &ib in t {
                        let term = -beta * rho * inflow / 12.0 * if ia == ib { 2.0 } else { 1.0 };
                        let slot = self.pattern.slot(ia, ib);
                        match self.dirichlet_index[ia] {
                            u32::MAX => self.velocity_values[slot] += term,
                            d => self.reaction_values[self.reaction_start[d as usize] + STRIDE * (slot - self.pattern.row_start(ia))] += term,
                        }
                    }
                }
            }
        }
    }
}
