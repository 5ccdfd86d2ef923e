//! Power and thermal management graphs (`mdl::ptms`): incidence and assembly of small
//! graphs, thermal RC networks against closed forms, the Explorer PTMS from the graph
//! builder, and graphs written in the language.

// Index loops over parallel arrays read like the formulas; ranges are
// written as the tolerances are stated.
#![allow(
    clippy::needless_range_loop,
    clippy::manual_range_contains,
    clippy::inconsistent_digit_grouping
)]

#[path = "../common/mod.rs"]
mod common;

mod explorer;
mod incidence;
mod lang;
mod rc;

/// `θ(t) = θ_ss + V e^{Λ t} V⁻¹ (θ0 − θ_ss)` for `θ' = A θ + b`, with the eigenvalues and
/// eigenvectors of the 2×2 `A` by hand (real, distinct: `A` is similar to a symmetric matrix).
fn closed_form(a: [[f64; 2]; 2], b: [f64; 2], x0: [f64; 2], t: f64) -> [f64; 2] {
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    // Steady state: A θ_ss = −b.
    let ss = [
        (-b[0] * a[1][1] + b[1] * a[0][1]) / det,
        (-b[1] * a[0][0] + b[0] * a[1][0]) / det,
    ];
    let tr = a[0][0] + a[1][1];
    let disc = (0.25 * tr * tr - det).sqrt();
    let lam = [0.5 * tr + disc, 0.5 * tr - disc];
    // Eigenvector of λ: (a01, λ − a00).
    let v = [[a[0][1], a[0][1]], [lam[0] - a[0][0], lam[1] - a[0][0]]];
    let vdet = v[0][0] * v[1][1] - v[0][1] * v[1][0];
    let d = [x0[0] - ss[0], x0[1] - ss[1]];
    // c = V⁻¹ d.
    let c = [
        (v[1][1] * d[0] - v[0][1] * d[1]) / vdet,
        (-v[1][0] * d[0] + v[0][0] * d[1]) / vdet,
    ];
    let e = [(lam[0] * t).exp() * c[0], (lam[1] * t).exp() * c[1]];
    [
        ss[0] + v[0][0] * e[0] + v[0][1] * e[1],
        ss[1] + v[1][0] * e[0] + v[1][1] * e[1],
    ]
}
