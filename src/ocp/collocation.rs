//! Collocation nodes, quadrature weights, Lagrange and Hermite matrices: the
//! numerical pieces of Dymos' two pseudospectral transcriptions.
//!
//! * Gauss nodes: Legendre–Gauss (LG), Legendre–Gauss–Radau (LGR, includes −1) and
//!   Legendre–Gauss–Lobatto (LGL, includes ±1), found by Newton iteration on the
//!   Legendre polynomials (three-term recurrence) from Chebyshev-type initial guesses
//!   and symmetrised where the node set is symmetric; accurate to a few ulp.
//!   Weights from the closed forms in Abramowitz & Stegun 25.4.29–31 / Canuto et al.
//!   (2006) §2.2.
//! * Lagrange interpolation in barycentric form (Berrut & Trefethen 2004, "Barycentric
//!   Lagrange interpolation", SIAM Review 46(3)).
//! * [`RadauSegment`]: Radau pseudospectral segment (Garg et al. 2010, "A unified
//!   framework for the numerical solution of optimal control problems using
//!   pseudospectral methods", Automatica 46), in Dymos' layout.
//! * [`LobattoSegment`]: high-order Gauss–Lobatto segment (Herman & Conway 1996,
//!   "Direct optimization using collocation based on high-order Gauss–Lobatto
//!   quadrature rules", JGCD 19(3)), with Dymos' generalised Hermite matrices.
//!
//! Everything here lives on the segment's normalised time `stau ∈ [-1, 1]`;
//! `dt/dstau = (segment duration in time) / 2`.

use nalgebra::DMatrix;
use thiserror::Error;

/// Bad input to a node or matrix constructor.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum CollocationError {
    #[error("{what} needs at least {min} nodes, got {got}")]
    TooFewNodes {
        what: &'static str,
        min: usize,
        got: usize,
    },
    #[error("Gauss–Lobatto segments need an odd number of nodes (>= 3), got {0}")]
    EvenLobattoOrder(usize),
    #[error("node {index} is not finite ({value})")]
    NonFiniteNode { index: usize, value: f64 },
    #[error("interpolation nodes {i} and {j} coincide (at {value})")]
    DuplicateNodes { i: usize, j: usize, value: f64 },
    #[error("evaluation point {index} is not finite ({value})")]
    NonFinitePoint { index: usize, value: f64 },
}

/// Nodes (ascending) and quadrature weights of a Gauss-type rule on [-1, 1].
#[derive(Clone, Debug, PartialEq)]
pub struct NodesWeights {
    pub nodes: Vec<f64>,
    pub weights: Vec<f64>,
}

/// `(P_n(x), P_{n-1}(x), P_n'(x), P_{n-1}'(x))` by the three-term recurrence
/// `(k+1) P_{k+1} = (2k+1) x P_k − k P_{k-1}` and `P'_{k+1} = P'_{k-1} + (2k+1) P_k`
/// (no division by `1 − x²`, so valid at ±1). For `n = 0`, `P_{-1} := 0`.
pub fn legendre(n: usize, x: f64) -> (f64, f64, f64, f64) {
    if n == 0 {
        return (1.0, 0.0, 0.0, 0.0);
    }
    let (mut p_prev, mut p) = (1.0, x);
    let (mut dp_prev, mut dp) = (0.0, 1.0);
    for k in 1..n {
        let kf = k as f64;
        let p_next = ((2.0 * kf + 1.0) * x * p - kf * p_prev) / (kf + 1.0);
        let dp_next = dp_prev + (2.0 * kf + 1.0) * p;
        p_prev = p;
        p = p_next;
        dp_prev = dp;
        dp = dp_next;
    }
    (p, p_prev, dp, dp_prev)
}

/// Newton iteration `x ← x − g(x)/g'(x)` until the step is below 1e-16 (then one
/// more step), at most 100 iterations.
fn newton_root(mut x: f64, g: impl Fn(f64) -> (f64, f64)) -> f64 {
    for _ in 0..100 {
        let (v, d) = g(x);
        if d == 0.0 || !v.is_finite() || !d.is_finite() {
            break;
        }
        let dx = v / d;
        x -= dx;
        if dx.abs() <= 1e-16 * x.abs().max(1.0) {
            let (v, d) = g(x);
            if d != 0.0 && v.is_finite() && d.is_finite() {
                x -= v / d;
            }
            break;
        }
    }
    x
}

/// Make a node set exactly symmetric about 0: `x_k = −x_{n−1−k}` (averaging the two
/// computed halves), middle node exactly 0 for odd n.
fn symmetrise(x: &mut [f64]) {
    let n = x.len();
    for k in 0..n / 2 {
        let a = 0.5 * (x[n - 1 - k] - x[k]);
        x[k] = -a;
        x[n - 1 - k] = a;
    }
    if n % 2 == 1 {
        x[n / 2] = 0.0;
    }
}

/// Legendre–Gauss nodes (the roots of `P_n`) and weights `2 / ((1 − x²) P_n'(x)²)`.
/// Exact for polynomials of degree `2n − 1`.
pub fn lg(n: usize) -> Result<NodesWeights, CollocationError> {
    if n < 1 {
        return Err(CollocationError::TooFewNodes {
            what: "Legendre–Gauss",
            min: 1,
            got: n,
        });
    }
    let nf = n as f64;
    let mut nodes: Vec<f64> = (0..n)
        .map(|k| {
            // Chebyshev-type guess, ascending (Tricomi's first-order approximation).
            let guess = -(std::f64::consts::PI * (k as f64 + 0.75) / (nf + 0.5)).cos();
            newton_root(guess, |x| {
                let (p, _, dp, _) = legendre(n, x);
                (p, dp)
            })
        })
        .collect();
    symmetrise(&mut nodes);
    let weights = nodes
        .iter()
        .map(|&x| {
            let (_, _, dp, _) = legendre(n, x);
            2.0 / ((1.0 - x * x) * dp * dp)
        })
        .collect();
    Ok(NodesWeights { nodes, weights })
}

/// Legendre–Gauss–Radau nodes on [-1, 1): `−1` and the roots of
/// `(P_{n−1} + P_n)/(1 + x)`; weights `w_0 = 2/n²`,
/// `w_k = (1 − x_k) / (n² P_{n−1}(x_k)²)`. Exact for polynomials of degree `2n − 2`.
pub fn lgr(n: usize) -> Result<NodesWeights, CollocationError> {
    if n < 1 {
        return Err(CollocationError::TooFewNodes {
            what: "Legendre–Gauss–Radau",
            min: 1,
            got: n,
        });
    }
    let nf = n as f64;
    let mut nodes = vec![-1.0];
    for k in 1..n {
        // Chebyshev–Gauss–Radau guess.
        let guess = -(2.0 * std::f64::consts::PI * k as f64 / (2.0 * nf - 1.0)).cos();
        nodes.push(newton_root(guess, |x| {
            let (p, pm, dp, dpm) = legendre(n, x);
            (p + pm, dp + dpm)
        }));
    }
    let weights = nodes
        .iter()
        .enumerate()
        .map(|(k, &x)| {
            if k == 0 {
                2.0 / (nf * nf)
            } else {
                let (_, pm, _, _) = legendre(n, x);
                (1.0 - x) / (nf * nf * pm * pm)
            }
        })
        .collect();
    Ok(NodesWeights { nodes, weights })
}

/// Legendre–Gauss–Lobatto nodes: `±1` and the roots of `P'_{n−1}`; weights
/// `2 / (N (N+1) P_N(x)²)` with `N = n − 1`. Exact for polynomials of degree `2n − 3`.
pub fn lgl(n: usize) -> Result<NodesWeights, CollocationError> {
    if n < 2 {
        return Err(CollocationError::TooFewNodes {
            what: "Legendre–Gauss–Lobatto",
            min: 2,
            got: n,
        });
    }
    let big_n = n - 1;
    let nn = big_n as f64;
    let mut nodes = vec![-1.0];
    for k in 1..big_n {
        let guess = -(std::f64::consts::PI * k as f64 / nn).cos();
        nodes.push(newton_root(guess, |x| {
            let (p, _, dp, _) = legendre(big_n, x);
            // Legendre's equation: (1 − x²) P'' = 2x P' − N(N+1) P.
            let d2p = (2.0 * x * dp - nn * (nn + 1.0) * p) / (1.0 - x * x);
            (dp, d2p)
        }));
    }
    nodes.push(1.0);
    symmetrise(&mut nodes);
    let weights = nodes
        .iter()
        .map(|&x| {
            let (p, _, _, _) = legendre(big_n, x);
            2.0 / (nn * (nn + 1.0) * p * p)
        })
        .collect();
    Ok(NodesWeights { nodes, weights })
}

fn check_nodes(nodes: &[f64]) -> Result<(), CollocationError> {
    if nodes.is_empty() {
        return Err(CollocationError::TooFewNodes {
            what: "Lagrange interpolation",
            min: 1,
            got: 0,
        });
    }
    for (i, &x) in nodes.iter().enumerate() {
        if !x.is_finite() {
            return Err(CollocationError::NonFiniteNode { index: i, value: x });
        }
        for (j, &y) in nodes.iter().enumerate().skip(i + 1) {
            if x == y {
                return Err(CollocationError::DuplicateNodes { i, j, value: x });
            }
        }
    }
    Ok(())
}

fn check_points(points: &[f64]) -> Result<(), CollocationError> {
    match points.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(CollocationError::NonFinitePoint {
            index,
            value: points[index],
        }),
        None => Ok(()),
    }
}

/// Barycentric weights `w_j = 1 / Π_{k≠j} (x_j − x_k)` (Berrut & Trefethen 2004,
/// eq. 3.2), rescaled so that `max |w_j| = 1` (only their ratios matter).
pub fn barycentric_weights(nodes: &[f64]) -> Result<Vec<f64>, CollocationError> {
    check_nodes(nodes)?;
    let mut w: Vec<f64> = nodes
        .iter()
        .enumerate()
        .map(|(j, &xj)| {
            let prod: f64 = nodes
                .iter()
                .enumerate()
                .filter(|&(k, _)| k != j)
                .map(|(_, &xk)| xj - xk)
                .product();
            1.0 / prod
        })
        .collect();
    let scale = w.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    w.iter_mut().for_each(|v| *v /= scale);
    Ok(w)
}

/// `L` (`to.len() × from.len()`): values of the Lagrange interpolant through
/// `from` at the points `to`, `p(to_i) = Σ_j L_ij p(from_j)`. Second
/// (true) barycentric formula, Berrut & Trefethen 2004 eq. 4.2; a point equal to a
/// node gives the unit row. Exact for polynomials of degree `< from.len()`.
pub fn interpolation_matrix(from: &[f64], to: &[f64]) -> Result<DMatrix<f64>, CollocationError> {
    let w = barycentric_weights(from)?;
    check_points(to)?;
    let m = from.len();
    let mut l = DMatrix::zeros(to.len(), m);
    for (i, &x) in to.iter().enumerate() {
        if let Some(k) = from.iter().position(|&xk| xk == x) {
            l[(i, k)] = 1.0;
            continue;
        }
        let terms: Vec<f64> = (0..m).map(|j| w[j] / (x - from[j])).collect();
        let denom: f64 = terms.iter().sum();
        for j in 0..m {
            l[(i, j)] = terms[j] / denom;
        }
    }
    Ok(l)
}

/// Nodal differentiation matrix on `nodes` (square): `D_ij = (w_j/w_i)/(x_i − x_j)`
/// for `i ≠ j`, `D_ii = −Σ_{j≠i} D_ij` (Berrut & Trefethen 2004 §9, with the
/// negative-sum trick for the diagonal).
fn nodal_differentiation(nodes: &[f64]) -> Result<DMatrix<f64>, CollocationError> {
    let w = barycentric_weights(nodes)?;
    let m = nodes.len();
    let mut d = DMatrix::zeros(m, m);
    for i in 0..m {
        let mut diag = 0.0;
        for j in 0..m {
            if i != j {
                let v = (w[j] / w[i]) / (nodes[i] - nodes[j]);
                d[(i, j)] = v;
                diag -= v;
            }
        }
        d[(i, i)] = diag;
    }
    Ok(d)
}

/// `D` (`to.len() × from.len()`): derivatives of the Lagrange interpolant through
/// `from` at the points `to`, `p'(to_i) = Σ_j D_ij p(from_j)`. Computed as
/// `L(from → to) · D_nodal(from)`, which is exact because the derivative of the
/// interpolant (degree `m − 2`) is itself interpolated exactly on the `m` nodes.
pub fn differentiation_matrix(from: &[f64], to: &[f64]) -> Result<DMatrix<f64>, CollocationError> {
    let d = nodal_differentiation(from)?;
    Ok(interpolation_matrix(from, to)? * d)
}

/// Second-derivative matrix: `p''(to_i) = Σ_j D2_ij p(from_j)`, as
/// `L(from → to) · D_nodal² `.
pub fn second_differentiation_matrix(
    from: &[f64],
    to: &[f64],
) -> Result<DMatrix<f64>, CollocationError> {
    let d = nodal_differentiation(from)?;
    Ok(interpolation_matrix(from, to)? * (&d * &d))
}

/// Integration matrix on `nodes` (square): `I_jk = ∫_{nodes[0]}^{nodes[j]} l_k(σ) dσ`
/// for the Lagrange basis `l_k` on the nodes, so `∫_{nodes[0]}^{nodes[j]} p = Σ_k
/// I_jk p(nodes[k])` for every polynomial of degree `< nodes.len()`. Each integral is
/// an `m`-point Legendre–Gauss rule on `[nodes[0], nodes[j]]` (exact to degree
/// `2m − 1`).
pub fn integration_matrix(nodes: &[f64]) -> Result<DMatrix<f64>, CollocationError> {
    let m = nodes.len();
    let gauss = lg(m.max(1))?;
    let mut out = DMatrix::zeros(m, m);
    for j in 1..m {
        let (a, b) = (nodes[0], nodes[j]);
        let half = 0.5 * (b - a);
        let points: Vec<f64> = gauss.nodes.iter().map(|&x| a + half * (x + 1.0)).collect();
        let l = interpolation_matrix(nodes, &points)?;
        for (q, w) in gauss.weights.iter().enumerate() {
            for k in 0..m {
                out[(j, k)] += half * w * l[(q, k)];
            }
        }
    }
    Ok(out)
}

/// Generalised Hermite interpolation matrices through the values and first
/// derivatives at `m` given nodes (degree `2m − 1`), evaluated at other points, as
/// Dymos' `hermite_matrices` defines them (Herman & Conway 1996). With the Lagrange
/// basis `l_j` on the given nodes and `c_j = l_j'(x_j)`:
///
/// * `H_j(x) = (1 − 2 c_j (x − x_j)) l_j(x)²`, `K_j(x) = (x − x_j) l_j(x)²`,
/// * `p(x) = Σ_j H_j(x) p(x_j) + K_j(x) p'(x_j)`.
///
/// `ai[(e, j)] = H_j(x_e)`, `bi = K_j(x_e)`, `ad = H_j'(x_e)`, `bd = K_j'(x_e)`;
/// derivatives are with respect to the same variable as the nodes (segment tau).
#[derive(Clone, Debug)]
pub struct HermiteMatrices {
    pub ai: DMatrix<f64>,
    pub bi: DMatrix<f64>,
    pub ad: DMatrix<f64>,
    pub bd: DMatrix<f64>,
}

/// See [`HermiteMatrices`].
pub fn hermite_matrices(given: &[f64], eval: &[f64]) -> Result<HermiteMatrices, CollocationError> {
    let l = interpolation_matrix(given, eval)?;
    let dl = differentiation_matrix(given, eval)?;
    let dn = nodal_differentiation(given)?;
    let (ne, m) = (eval.len(), given.len());
    let mut out = HermiteMatrices {
        ai: DMatrix::zeros(ne, m),
        bi: DMatrix::zeros(ne, m),
        ad: DMatrix::zeros(ne, m),
        bd: DMatrix::zeros(ne, m),
    };
    for e in 0..ne {
        for j in 0..m {
            let c = dn[(j, j)];
            let dx = eval[e] - given[j];
            let (lj, dlj) = (l[(e, j)], dl[(e, j)]);
            out.ai[(e, j)] = (1.0 - 2.0 * c * dx) * lj * lj;
            out.bi[(e, j)] = dx * lj * lj;
            out.ad[(e, j)] = -2.0 * c * lj * lj + (1.0 - 2.0 * c * dx) * 2.0 * lj * dlj;
            out.bd[(e, j)] = lj * lj + 2.0 * dx * lj * dlj;
        }
    }
    Ok(out)
}

/// One Radau pseudospectral segment of order `n` (Garg et al. 2010; Dymos
/// `radau_pseudospectral_subsets_and_nodes`).
///
/// * `nodes` (n + 1, segment tau): the n LGR nodes (`nodes[0] = −1`) and the right
///   end `+1`. All n + 1 are state discretisation nodes; the first n are the
///   collocation nodes.
/// * `d` (n × (n + 1)): `d[(i, j)] = l_j'(nodes[i])` for the Lagrange basis on all
///   n + 1 nodes, i.e. `(dx/dstau)(nodes[i]) = Σ_j d[(i,j)] x_j`; exact for
///   polynomials of degree ≤ n.
/// * Defect at collocation node i (Dymos' form, in state units):
///   `defect_i = Σ_j d[(i,j)] x_j − (dt/dstau) f_i`, `dt/dstau = segment duration / 2`.
/// * `weights` (n): LGR weights at the collocation nodes,
///   `∫_{-1}^{1} g dstau ≈ Σ_i weights[i] g(nodes[i])` (exact for degree ≤ 2n − 2);
///   the weight of the end node is zero.
#[derive(Clone, Debug)]
pub struct RadauSegment {
    pub order: usize,
    pub nodes: Vec<f64>,
    pub weights: Vec<f64>,
    pub d: DMatrix<f64>,
}

impl RadauSegment {
    /// Segment of order `n ≥ 1` (n collocation nodes).
    pub fn new(n: usize) -> Result<Self, CollocationError> {
        let NodesWeights { mut nodes, weights } = lgr(n)?;
        nodes.push(1.0);
        let d = differentiation_matrix(&nodes, &nodes[..n])?;
        Ok(RadauSegment {
            order: n,
            nodes,
            weights,
            d,
        })
    }

    /// Dymos' Radau defects `D x − (dt/dstau) f` for one state component, with `x`
    /// at the n + 1 nodes and `f = dx/dt` at the n collocation nodes.
    pub fn defects(&self, x: &[f64], f: &[f64], dt_dstau: f64) -> Vec<f64> {
        (0..self.order)
            .map(|i| {
                let dx: f64 = (0..=self.order).map(|j| self.d[(i, j)] * x[j]).sum();
                dx - dt_dstau * f[i]
            })
            .collect()
    }
}

/// One high-order Gauss–Lobatto segment of odd order `n` (Herman & Conway 1996;
/// Dymos `gauss_lobatto_subsets_and_nodes`). Order 3 is Hermite–Simpson.
///
/// * `nodes` (n LGL nodes, segment tau), `weights` the LGL weights.
/// * `disc` = even indices `0, 2, …, n−1` (state discretisation nodes, (n+1)/2 of
///   them), `col` = odd indices `1, 3, …, n−2` (collocation nodes, (n−1)/2).
/// * Hermite matrices (`col × disc`, see [`HermiteMatrices`]), with `f = dx/dt`:
///   - interpolated state: `x_c = ai x_d + (dt/dstau) bi f_d`,
///   - interpolated slope: `x'_c = ad x_d / (dt/dstau) + bd f_d` (time derivative),
///   - defect (Dymos' form, state units):
///     `defect = (x'_c − f_c)·(dt/dstau) = ad x_d + (dt/dstau)(bd f_d − f_c)`,
///     where `f_c` is the ODE evaluated at `(x_c, u_c, t_c)`.
///
///   The Hermite polynomial has degree n, so all of this is exact for state
///   trajectories that are polynomials of degree ≤ n.
#[derive(Clone, Debug)]
pub struct LobattoSegment {
    pub order: usize,
    pub nodes: Vec<f64>,
    pub weights: Vec<f64>,
    pub disc: Vec<usize>,
    pub col: Vec<usize>,
    pub hermite: HermiteMatrices,
}

impl LobattoSegment {
    /// Segment with `n` LGL nodes; `n` must be odd and ≥ 3.
    pub fn new(n: usize) -> Result<Self, CollocationError> {
        if n < 3 || n.is_multiple_of(2) {
            return Err(CollocationError::EvenLobattoOrder(n));
        }
        let NodesWeights { nodes, weights } = lgl(n)?;
        let disc: Vec<usize> = (0..n).step_by(2).collect();
        let col: Vec<usize> = (1..n).step_by(2).collect();
        let xd: Vec<f64> = disc.iter().map(|&i| nodes[i]).collect();
        let xc: Vec<f64> = col.iter().map(|&i| nodes[i]).collect();
        let hermite = hermite_matrices(&xd, &xc)?;
        Ok(LobattoSegment {
            order: n,
            nodes,
            weights,
            disc,
            col,
            hermite,
        })
    }

    /// Interpolated states at the collocation nodes, one state component:
    /// `x_c = ai x_d + (dt/dstau) bi f_d`.
    pub fn interpolate_states(&self, x_d: &[f64], f_d: &[f64], dt_dstau: f64) -> Vec<f64> {
        let h = &self.hermite;
        (0..self.col.len())
            .map(|e| {
                (0..self.disc.len())
                    .map(|j| h.ai[(e, j)] * x_d[j] + dt_dstau * h.bi[(e, j)] * f_d[j])
                    .sum()
            })
            .collect()
    }

    /// Dymos' Gauss–Lobatto defects `ad x_d + (dt/dstau)(bd f_d − f_c)`.
    pub fn defects(&self, x_d: &[f64], f_d: &[f64], f_c: &[f64], dt_dstau: f64) -> Vec<f64> {
        let h = &self.hermite;
        (0..self.col.len())
            .map(|e| {
                let s: f64 = (0..self.disc.len())
                    .map(|j| h.ad[(e, j)] * x_d[j] + dt_dstau * h.bd[(e, j)] * f_d[j])
                    .sum();
                s - dt_dstau * f_c[e]
            })
            .collect()
    }
}
