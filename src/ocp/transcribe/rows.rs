//! A phase's rows on its node block: the collocation defects (and the
//! Gauss–Lobatto interpolation rows), the DAE residuals and the path and
//! boundary constraints, each row scaled by its reference.

use super::phase::Layout;
use super::{RowGroup, RowKind};
use crate::ir::{Phase, State, Where};
use crate::ocp::collocation::{LobattoSegment, RadauSegment};
use crate::ocp::grid::SegmentScheme;
use crate::ocp::node_fn::NodeOutputs;
use crate::ocp::structured::{Assembly, InputMap};

/// Where a phase's rows read the node function: its block and outputs.
pub(super) struct PhaseRows<'a> {
    pub(super) pi: usize,
    pub(super) phase: &'a Phase,
    pub(super) layout: &'a Layout,
    pub(super) block: usize,
    pub(super) out: &'a NodeOutputs,
}

/// One state's collocation rows: what they read and the rows so far.
struct StateRows<'a> {
    st: &'a State,
    /// The state's maps at every node.
    maps: &'a [InputMap],
    /// The defects' reference.
    dref: f64,
    /// The node-function output of the state's scaled rate.
    g: usize,
    rows: Vec<usize>,
    nodes: Vec<usize>,
    irows: Vec<usize>,
    inodes: Vec<usize>,
}

impl PhaseRows<'_> {
    /// The collocation defects of every state at every collocation node.
    pub(super) fn defects(
        &self,
        states: &[Vec<InputMap>],
        asm: &mut Assembly,
        groups: &mut Vec<RowGroup>,
    ) {
        for (i, st) in self.phase.states.iter().enumerate() {
            let dref = if st.defect_ref > 0.0 {
                st.defect_ref
            } else {
                st.reference
            };
            let mut s = StateRows {
                st,
                maps: &states[i],
                dref,
                g: self.out.scaled_rates[i],
                rows: vec![],
                nodes: vec![],
                irows: vec![],
                inodes: vec![],
            };
            for j in 0..self.layout.nseg {
                match &self.layout.grid.schemes[j] {
                    SegmentScheme::Radau(rs) => self.radau_segment(j, rs, &mut s, asm),
                    SegmentScheme::Lobatto(lo) => self.lobatto_segment(j, lo, &mut s, asm),
                }
            }
            groups.push(RowGroup {
                label: format!("der {}", st.name),
                phase: Some(self.pi),
                kind: RowKind::Defect,
                rows: s.rows,
                nodes: s.nodes,
            });
            if !s.irows.is_empty() {
                groups.push(RowGroup {
                    label: format!("{} interpolation", st.name),
                    phase: Some(self.pi),
                    kind: RowKind::Interpolation,
                    rows: s.irows,
                    nodes: s.inodes,
                });
            }
        }
    }

    /// Radau defects of segment `j`: `D x − g = 0` at its collocation nodes.
    fn radau_segment(&self, j: usize, rs: &RadauSegment, s: &mut StateRows, asm: &mut Assembly) {
        let (pname, layout, dref) = (&self.phase.name, self.layout, s.dref);
        for l in 0..rs.order {
            let k = layout.node_of(j, l);
            let row = asm.add_row(
                format!("{pname}: defect of {} at node {k}", s.st.name),
                0.0,
                0.0,
            );
            for m in 0..layout.grid.nodes_in(j) {
                add_map(asm, row, &s.maps[layout.node_of(j, m)], rs.d[(l, m)] / dref);
            }
            asm.couple(row, self.block, k, s.g, -1.0 / dref);
            s.rows.push(row);
            s.nodes.push(k);
        }
    }

    /// Gauss–Lobatto rows of segment `j`: at each collocation node, the
    /// Hermite interpolation of the state and the defect.
    fn lobatto_segment(
        &self,
        j: usize,
        lo: &LobattoSegment,
        s: &mut StateRows,
        asm: &mut Assembly,
    ) {
        let (pname, layout, dref) = (&self.phase.name, self.layout, s.dref);
        let (block, g) = (self.block, s.g);
        let h = &lo.hermite;
        for (e, &l) in lo.col.iter().enumerate() {
            let k = layout.node_of(j, l);
            // Interpolation: x_c − Ai x_d − Bi g_d = 0 (scaled by the state ref).
            let row = asm.add_row(
                format!("{pname}: interpolation of {} at node {k}", s.st.name),
                0.0,
                0.0,
            );
            let r = s.st.reference;
            add_map(asm, row, &s.maps[k], 1.0 / r);
            for (m, &ld) in lo.disc.iter().enumerate() {
                let kd = layout.node_of(j, ld);
                add_map(asm, row, &s.maps[kd], -h.ai[(e, m)] / r);
                asm.couple(row, block, kd, g, -h.bi[(e, m)] / r);
            }
            s.irows.push(row);
            s.inodes.push(k);
            // Defect: Ad x_d + Bd g_d − g_c = 0.
            let row = asm.add_row(
                format!("{pname}: defect of {} at node {k}", s.st.name),
                0.0,
                0.0,
            );
            for (m, &ld) in lo.disc.iter().enumerate() {
                let kd = layout.node_of(j, ld);
                add_map(asm, row, &s.maps[kd], h.ad[(e, m)] / dref);
                asm.couple(row, block, kd, g, h.bd[(e, m)] / dref);
            }
            asm.couple(row, block, k, g, -1.0 / dref);
            s.rows.push(row);
            s.nodes.push(k);
        }
    }

    /// The DAE residual of every algebraic variable at every node.
    pub(super) fn residuals(&self, asm: &mut Assembly, groups: &mut Vec<RowGroup>) {
        let pname = &self.phase.name;
        let nn = self.layout.nodes.len();
        for (a, alg) in self.phase.algebraics.iter().enumerate() {
            let rr = if alg.residual_ref > 0.0 {
                alg.residual_ref
            } else {
                1.0
            };
            let mut rows = vec![];
            for k in 0..nn {
                let row = asm.add_row(
                    format!("{pname}: residual of {} at node {k}", alg.name),
                    0.0,
                    0.0,
                );
                asm.couple(row, self.block, k, self.out.residuals[a], 1.0 / rr);
                rows.push(row);
            }
            groups.push(RowGroup {
                label: format!("solve {}", alg.name),
                phase: Some(self.pi),
                kind: RowKind::Residual,
                rows,
                nodes: (0..nn).collect(),
            });
        }
    }

    /// The path constraints at `path_nodes` and the boundary constraints
    /// at the first or last node.
    pub(super) fn constraints(
        &self,
        path_nodes: &[usize],
        asm: &mut Assembly,
        groups: &mut Vec<RowGroup>,
    ) {
        let pname = &self.phase.name;
        let nn = self.layout.nodes.len();
        for (ci, con) in self.phase.constraints.iter().enumerate() {
            let cref = if con.reference > 0.0 {
                con.reference
            } else {
                1.0
            };
            let (lo, hi) = (con.bounds.lower / cref, con.bounds.upper / cref);
            let (kind, at): (RowKind, Vec<usize>) = match con.at {
                Where::Path => (RowKind::Path, path_nodes.to_vec()),
                Where::Initial => (RowKind::Initial, vec![0]),
                Where::Final => (RowKind::Final, vec![nn - 1]),
            };
            let mut rows = vec![];
            for &k in &at {
                let row = asm.add_row(format!("{pname}: {} at node {k}", con.label), lo, hi);
                asm.couple(row, self.block, k, self.out.constraints[ci], 1.0 / cref);
                rows.push(row);
            }
            groups.push(RowGroup {
                label: con.label.clone(),
                phase: Some(self.pi),
                kind,
                rows,
                nodes: at,
            });
        }
    }
}

/// `row += factor · map` (the map's constant goes into the row's bounds).
fn add_map(asm: &mut Assembly, row: usize, map: &InputMap, factor: f64) {
    for &(j, c) in &map.terms {
        asm.linear(row, j, c * factor);
    }
    if map.constant != 0.0 {
        let shift = map.constant * factor;
        let r = &mut asm.rows[row];
        r.lower -= shift;
        r.upper -= shift;
    }
}
