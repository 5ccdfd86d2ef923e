//! The node layout of one phase: segments, nodes in normalised time, which nodes
//! carry states, collocation defects and controls, and the phase quadrature.
//! The layout is Dymos' `GridData` with `compressed = True`.
//!
//! # Times
//! * phase tau `τ ∈ [-1, 1]`: `t = t0 + (τ + 1)/2 · duration`, `dt/dτ = duration/2`.
//! * segment tau `σ ∈ [-1, 1]` inside segment `s = [τ_a, τ_b]`:
//!   `τ = τ_a + (σ + 1)/2 · (τ_b − τ_a)`; `dτ/dσ = fraction_s = (τ_b − τ_a)/2`, the
//!   segment's fraction of the phase duration; `dt/dσ = duration · fraction_s / 2`
//!   (= segment duration / 2, the `dt/dstau` of [`crate::ocp::collocation`]).
//!
//! # Nodes
//! Nodes are numbered segment by segment, **uncompressed**: every segment has
//! consecutive nodes (its order fixes how many), and a boundary between segments appears
//! twice (last node of segment s and first node of segment s + 1, same τ).
//! * Radau order n: `n + 1` nodes a segment (n LGR nodes, then σ = +1). State
//!   discretisation: all n + 1; collocation: the first n; control input: the first n.
//! * Gauss–Lobatto order n (odd): n LGL nodes. State discretisation: even local
//!   indices; collocation: odd local indices; control input: all n.
//!
//! # Compressed variables
//! A state has one NLP value per *state input*: the state discretisation nodes with
//! the duplicate at each segment boundary merged (so `num_state_inputs =
//! S·(per-segment disc nodes − 1) + 1`). `state_input_of_node[i]` gives the input
//! carried by node i (`None` for nodes that are not state discretisation nodes).
//! Controls likewise: Gauss–Lobatto control inputs are merged at boundaries (value
//! continuity automatic), Radau control inputs never coincide (the σ = +1 node is
//! not an input), so Radau needs explicit value-continuity constraints
//! (see [`crate::ocp::controls`]).

use std::ops::Range;

use nalgebra::DMatrix;
use thiserror::Error;

use crate::ir::TranscriptionKind;
use crate::ocp::collocation::{
    interpolation_matrix, CollocationError, LobattoSegment, RadauSegment,
};

/// Smallest and largest order accepted (Dymos has no hard limit; above ~20 the
/// Lagrange matrices lose accuracy for no practical gain).
pub const MIN_ORDER: usize = 2;
pub const MAX_ORDER: usize = 20;

#[derive(Clone, Debug, PartialEq, Error)]
pub enum GridError {
    #[error("a phase needs at least one segment")]
    NoSegments,
    #[error("transcription order {order} is outside [{min}, {max}]")]
    OrderOutOfRange {
        order: usize,
        min: usize,
        max: usize,
    },
    #[error("Gauss–Lobatto order must be odd (it is the number of LGL nodes), got {0}")]
    EvenLobattoOrder(usize),
    #[error("segment_ends needs {expected} values (segments + 1), got {got}")]
    SegmentEndsLength { expected: usize, got: usize },
    #[error("segment end {index} is not finite")]
    SegmentEndNotFinite { index: usize },
    #[error("segment ends must be strictly increasing (ends {index} and {})", index + 1)]
    SegmentEndsNotIncreasing { index: usize },
    #[error("segment ends must span [-1, 1], got [{first}, {last}]")]
    SegmentEndsSpan { first: f64, last: f64 },
    #[error("interpolation point {index} (tau = {tau}) is outside [-1, 1]")]
    PointOutsidePhase { index: usize, tau: f64 },
    #[error(transparent)]
    Collocation(#[from] CollocationError),
}

/// The collocation scheme of a segment.
#[derive(Clone, Debug)]
pub enum SegmentScheme {
    Radau(RadauSegment),
    Lobatto(LobattoSegment),
}

/// One segment's scheme in segment tau: nodes, quadrature weights and the
/// local indices of the state discretisation, collocation and control
/// input nodes.
struct LocalScheme {
    scheme: SegmentScheme,
    nodes: Vec<f64>,
    weights: Vec<f64>,
    disc: Vec<usize>,
    col: Vec<usize>,
    ctrl: Vec<usize>,
}

impl LocalScheme {
    fn new(kind: TranscriptionKind, order: usize) -> Result<Self, GridError> {
        Ok(match kind {
            TranscriptionKind::Radau => {
                let seg = RadauSegment::new(order)?;
                let nodes = seg.nodes.clone();
                let mut weights = seg.weights.clone();
                weights.push(0.0);
                let col: Vec<usize> = (0..order).collect();
                LocalScheme {
                    scheme: SegmentScheme::Radau(seg),
                    nodes,
                    weights,
                    disc: (0..=order).collect(),
                    ctrl: col.clone(),
                    col,
                }
            }
            TranscriptionKind::GaussLobatto => {
                let seg = LobattoSegment::new(order)?;
                LocalScheme {
                    nodes: seg.nodes.clone(),
                    weights: seg.weights.clone(),
                    disc: seg.disc.clone(),
                    col: seg.col.clone(),
                    ctrl: (0..order).collect(),
                    scheme: SegmentScheme::Lobatto(seg),
                }
            }
        })
    }
}

/// Node indices (into the phase's node list) of one segment.
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentLayout {
    /// All nodes of the segment (consecutive).
    pub nodes: Range<usize>,
    /// State discretisation nodes, in the order of the local Radau `d` columns /
    /// Lobatto `disc` list.
    pub state_disc: Vec<usize>,
    /// Collocation nodes (the rows of the defects).
    pub col: Vec<usize>,
    /// Control input nodes.
    pub control_input: Vec<usize>,
}

/// A phase grid; see the module documentation for the conventions. Segments
/// may differ in order (mesh refinement raises the order segment by segment).
#[derive(Clone, Debug)]
pub struct Grid {
    pub kind: TranscriptionKind,
    pub num_segments: usize,
    /// The largest segment order.
    pub order: usize,
    /// The order of every segment.
    pub orders: Vec<usize>,
    /// Segment boundaries in phase tau, `num_segments + 1` values from −1 to 1.
    pub segment_ends: Vec<f64>,
    /// `(τ_b − τ_a)/2` per segment: the fraction of the phase duration, and `dτ/dσ`.
    pub segment_fractions: Vec<f64>,
    /// The collocation scheme of every segment (nodes in σ, matrices).
    pub schemes: Vec<SegmentScheme>,
    /// Phase tau of every node.
    pub tau: Vec<f64>,
    /// Segment tau of every node.
    pub stau: Vec<f64>,
    pub segment_of_node: Vec<usize>,
    pub segments: Vec<SegmentLayout>,
    /// All state discretisation nodes (with the boundary duplicates), ascending.
    pub state_disc: Vec<usize>,
    /// All collocation nodes, ascending.
    pub col: Vec<usize>,
    /// All control input nodes (Gauss–Lobatto: boundary duplicates listed once, at
    /// their first occurrence), ascending; `control_input[k]` is the node of input k.
    pub control_input: Vec<usize>,
    /// Compressed state index at each node, `None` off the state discretisation nodes.
    pub state_input_of_node: Vec<Option<usize>>,
    /// `state_input_nodes[k]`: the first node carrying state input k.
    pub state_input_nodes: Vec<usize>,
    /// Control input index at each node, `None` where the control is interpolated.
    pub control_input_of_node: Vec<Option<usize>>,
    /// Phase quadrature: `∫_{t0}^{tf} g dt ≈ (duration/2) Σ_i quadrature_weights[i] g_i`
    /// over all nodes (weights sum to 2). Radau: LGR weight × fraction at the
    /// collocation nodes, 0 at the σ = +1 nodes; Gauss–Lobatto: LGL weight × fraction
    /// at every node.
    pub quadrature_weights: Vec<f64>,
}

impl Grid {
    /// Build the grid of `segments` segments of `order` (Radau: number of LGR
    /// collocation nodes; Gauss–Lobatto: number of LGL nodes, odd), with
    /// `segment_ends` in phase tau (`segments + 1` strictly increasing values from −1
    /// to 1; ends within 1e-12 of ±1 are snapped), or equal segments if `None`.
    pub fn new(
        kind: TranscriptionKind,
        segments: usize,
        order: usize,
        segment_ends: Option<&[f64]>,
    ) -> Result<Grid, GridError> {
        Grid::with_orders(kind, &vec![order; segments], segment_ends)
    }

    /// [`Grid::new`] with an order per segment (`orders.len()` segments).
    pub fn with_orders(
        kind: TranscriptionKind,
        orders: &[usize],
        segment_ends: Option<&[f64]>,
    ) -> Result<Grid, GridError> {
        let segments = orders.len();
        if segments == 0 {
            return Err(GridError::NoSegments);
        }
        let (min, max) = match kind {
            TranscriptionKind::Radau => (MIN_ORDER, MAX_ORDER),
            TranscriptionKind::GaussLobatto => (3, MAX_ORDER - 1),
        };
        for &order in orders {
            if order < min || order > max {
                return Err(GridError::OrderOutOfRange { order, min, max });
            }
            if kind == TranscriptionKind::GaussLobatto && order.is_multiple_of(2) {
                return Err(GridError::EvenLobattoOrder(order));
            }
        }
        let ends = check_segment_ends(segments, segment_ends)?;
        let fractions: Vec<f64> = ends.windows(2).map(|w| 0.5 * (w[1] - w[0])).collect();
        // One scheme per distinct order, cloned into the segments.
        let mut by_order: Vec<(usize, LocalScheme)> = vec![];
        for &order in orders {
            if !by_order.iter().any(|(o, _)| *o == order) {
                by_order.push((order, LocalScheme::new(kind, order)?));
            }
        }
        let local = |order: usize| -> &LocalScheme {
            &by_order
                .iter()
                .find(|(o, _)| *o == order)
                .expect("a scheme for every order")
                .1
        };
        let n_all: usize = orders.iter().map(|&o| local(o).nodes.len()).sum();
        let mut g = Grid {
            kind,
            num_segments: segments,
            order: orders.iter().copied().max().unwrap_or(0),
            orders: orders.to_vec(),
            segment_ends: ends.clone(),
            segment_fractions: fractions.clone(),
            schemes: Vec::with_capacity(segments),
            tau: Vec::with_capacity(n_all),
            stau: Vec::with_capacity(n_all),
            segment_of_node: Vec::with_capacity(n_all),
            segments: Vec::with_capacity(segments),
            state_disc: Vec::new(),
            col: Vec::new(),
            control_input: Vec::new(),
            state_input_of_node: vec![None; n_all],
            state_input_nodes: Vec::new(),
            control_input_of_node: vec![None; n_all],
            quadrature_weights: Vec::with_capacity(n_all),
        };
        let shared_control = kind == TranscriptionKind::GaussLobatto;
        let mut base = 0;
        for (s, &order) in orders.iter().enumerate() {
            let ls = local(order);
            let npseg = ls.nodes.len();
            g.schemes.push(ls.scheme.clone());
            for (k, &sigma) in ls.nodes.iter().enumerate() {
                g.stau.push(sigma);
                let tau = if k == 0 {
                    ends[s]
                } else if k == npseg - 1 && sigma == 1.0 {
                    ends[s + 1]
                } else {
                    ends[s] + 0.5 * (sigma + 1.0) * (ends[s + 1] - ends[s])
                };
                g.tau.push(tau);
                g.segment_of_node.push(s);
                g.quadrature_weights.push(ls.weights[k] * fractions[s]);
            }
            let layout = SegmentLayout {
                nodes: base..base + npseg,
                state_disc: ls.disc.iter().map(|&k| base + k).collect(),
                col: ls.col.iter().map(|&k| base + k).collect(),
                control_input: ls.ctrl.iter().map(|&k| base + k).collect(),
            };
            base += npseg;
            for (j, &node) in layout.state_disc.iter().enumerate() {
                g.state_disc.push(node);
                let shared = s > 0 && j == 0;
                let idx = if shared {
                    // The segment's first disc node is the previous segment's last.
                    g.state_input_nodes.len() - 1
                } else {
                    g.state_input_nodes.push(node);
                    g.state_input_nodes.len() - 1
                };
                g.state_input_of_node[node] = Some(idx);
            }
            for (j, &node) in layout.control_input.iter().enumerate() {
                let idx = if shared_control && s > 0 && j == 0 {
                    g.control_input.len() - 1
                } else {
                    g.control_input.push(node);
                    g.control_input.len() - 1
                };
                g.control_input_of_node[node] = Some(idx);
            }
            g.col.extend_from_slice(&layout.col);
            g.segments.push(layout);
        }
        Ok(g)
    }

    /// Number of nodes of segment `s`.
    pub fn nodes_in(&self, s: usize) -> usize {
        self.segments[s].nodes.len()
    }

    pub fn num_nodes(&self) -> usize {
        self.tau.len()
    }

    pub fn num_state_inputs(&self) -> usize {
        self.state_input_nodes.len()
    }

    pub fn num_control_inputs(&self) -> usize {
        self.control_input.len()
    }

    /// Time at every node: `t0 + (τ + 1)/2 · duration`.
    pub fn times(&self, t0: f64, duration: f64) -> Vec<f64> {
        self.tau
            .iter()
            .map(|&tau| t0 + 0.5 * (tau + 1.0) * duration)
            .collect()
    }

    /// The segment containing phase tau `tau` (a boundary belongs to the later
    /// segment, `tau = 1` to the last); `None` outside [-1, 1] or for NaN.
    pub fn segment_of_tau(&self, tau: f64) -> Option<usize> {
        if !(-1.0..=1.0).contains(&tau) {
            return None;
        }
        let s = self.segment_ends[1..self.num_segments]
            .iter()
            .take_while(|&&e| e <= tau)
            .count();
        Some(s)
    }

    /// `points × num_nodes` matrix interpolating values given at every node to the
    /// phase-tau `points`: Lagrange polynomial through all nodes of the segment that
    /// contains the point ([`Grid::segment_of_tau`]). Exact for anything that is a
    /// polynomial of degree < the segment's number of nodes: node-wise controls, Radau
    /// states (degree n); for Gauss–Lobatto states (Hermite degree n, n nodes) it is
    /// the degree n − 1 interpolant through the disc and collocation values.
    pub fn interpolation_matrix(&self, points: &[f64]) -> Result<SparseMatrix, GridError> {
        let mut entries = Vec::new();
        for (index, &tau) in points.iter().enumerate() {
            let s = self
                .segment_of_tau(tau)
                .ok_or(GridError::PointOutsidePhase { index, tau })?;
            let (a, b) = (self.segment_ends[s], self.segment_ends[s + 1]);
            let sigma = (2.0 * (tau - a) / (b - a) - 1.0).clamp(-1.0, 1.0);
            let nodes = self.segments[s].nodes.clone();
            let l = interpolation_matrix(&self.stau[nodes.clone()], &[sigma])?;
            for (k, node) in nodes.enumerate() {
                if l[(0, k)] != 0.0 {
                    entries.push((index, node, l[(0, k)]));
                }
            }
        }
        Ok(SparseMatrix {
            nrows: points.len(),
            ncols: self.num_nodes(),
            entries,
        })
    }

    /// `dt/dσ` of segment `s` for a phase of `duration`: `duration · fraction_s / 2`.
    pub fn dt_dstau(&self, s: usize, duration: f64) -> f64 {
        0.5 * duration * self.segment_fractions[s]
    }
}

/// A sparse matrix as (row, column, value) triplets, sorted by row then column, no
/// duplicate positions, exact zeros dropped. The pattern is fixed (the values are
/// constants of the grid).
#[derive(Clone, Debug, PartialEq)]
pub struct SparseMatrix {
    pub nrows: usize,
    pub ncols: usize,
    pub entries: Vec<(usize, usize, f64)>,
}

impl SparseMatrix {
    /// From dense rows, dropping exact zeros.
    pub fn from_dense(m: &DMatrix<f64>) -> Self {
        let mut entries = Vec::new();
        for i in 0..m.nrows() {
            for j in 0..m.ncols() {
                if m[(i, j)] != 0.0 {
                    entries.push((i, j, m[(i, j)]));
                }
            }
        }
        SparseMatrix {
            nrows: m.nrows(),
            ncols: m.ncols(),
            entries,
        }
    }

    pub fn to_dense(&self) -> DMatrix<f64> {
        let mut m = DMatrix::zeros(self.nrows, self.ncols);
        for &(i, j, v) in &self.entries {
            m[(i, j)] += v;
        }
        m
    }

    /// `y = A x` (`x.len()` must be `ncols`; missing entries read as 0).
    pub fn mul_vec(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.nrows];
        for &(i, j, v) in &self.entries {
            y[i] += v * x.get(j).copied().unwrap_or(0.0);
        }
        y
    }
}

fn check_segment_ends(segments: usize, ends: Option<&[f64]>) -> Result<Vec<f64>, GridError> {
    let Some(ends) = ends else {
        return Ok((0..=segments)
            .map(|i| {
                if i == segments {
                    1.0
                } else {
                    -1.0 + 2.0 * i as f64 / segments as f64
                }
            })
            .collect());
    };
    if ends.len() != segments + 1 {
        return Err(GridError::SegmentEndsLength {
            expected: segments + 1,
            got: ends.len(),
        });
    }
    if let Some(index) = ends.iter().position(|e| !e.is_finite()) {
        return Err(GridError::SegmentEndNotFinite { index });
    }
    if let Some(index) = ends.windows(2).position(|w| w[1] <= w[0]) {
        return Err(GridError::SegmentEndsNotIncreasing { index });
    }
    let (first, last) = (ends[0], ends[segments]);
    if (first + 1.0).abs() > 1e-12 || (last - 1.0).abs() > 1e-12 {
        return Err(GridError::SegmentEndsSpan { first, last });
    }
    let mut v = ends.to_vec();
    v[0] = -1.0;
    v[segments] = 1.0;
    Ok(v)
}
