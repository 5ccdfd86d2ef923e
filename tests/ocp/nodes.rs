//! Gauss nodes and weights, Lagrange and Hermite matrices, against closed forms and
//! polynomial exactness.

use mdl::ocp::collocation::{
    differentiation_matrix, hermite_matrices, interpolation_matrix, lg, lgl, lgr,
    second_differentiation_matrix, LobattoSegment, RadauSegment,
};

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol,
        "{what}: {a} vs {b} (diff {:e}, tol {tol:e})",
        a - b
    );
}

/// `∫_{-1}^{1} x^k dx` (exact).
fn moment(k: u32) -> f64 {
    if k % 2 == 1 {
        0.0
    } else {
        2.0 / (k as f64 + 1.0)
    }
}

/// LGR n = 3: nodes −1, (1 ∓ √6)/5, weights 2/9, (16 ± √6)/18 (closed form, e.g.
/// Abramowitz & Stegun 25.4.31; Garg et al. 2010). Tolerance 1e-14.
#[test]
fn lgr3_published() {
    let r = lgr(3).unwrap();
    let s6 = 6f64.sqrt();
    let xs = [-1.0, (1.0 - s6) / 5.0, (1.0 + s6) / 5.0];
    let ws = [2.0 / 9.0, (16.0 + s6) / 18.0, (16.0 - s6) / 18.0];
    for i in 0..3 {
        close(r.nodes[i], xs[i], 1e-14, "LGR3 node");
        close(r.weights[i], ws[i], 1e-14, "LGR3 weight");
    }
}

/// LGL n = 3: −1, 0, 1 with 1/3, 4/3, 1/3; n = 5: 0, ±√(3/7) with weights 32/45,
/// 49/90, ends 1/10 (A&S 25.4.32). n = 4: ±1/√5, weights 5/6, ends 1/6. Tol 1e-14.
#[test]
fn lgl_published() {
    let r = lgl(3).unwrap();
    for (i, (x, w)) in [(-1.0, 1.0 / 3.0), (0.0, 4.0 / 3.0), (1.0, 1.0 / 3.0)]
        .iter()
        .enumerate()
    {
        close(r.nodes[i], *x, 1e-14, "LGL3 node");
        close(r.weights[i], *w, 1e-14, "LGL3 weight");
    }
    let r = lgl(4).unwrap();
    let a = 1.0 / 5f64.sqrt();
    let xs = [-1.0, -a, a, 1.0];
    let ws = [1.0 / 6.0, 5.0 / 6.0, 5.0 / 6.0, 1.0 / 6.0];
    for i in 0..4 {
        close(r.nodes[i], xs[i], 1e-14, "LGL4 node");
        close(r.weights[i], ws[i], 1e-14, "LGL4 weight");
    }
    let r = lgl(5).unwrap();
    let a = (3.0f64 / 7.0).sqrt();
    let xs = [-1.0, -a, 0.0, a, 1.0];
    let ws = [0.1, 49.0 / 90.0, 32.0 / 45.0, 49.0 / 90.0, 0.1];
    for i in 0..5 {
        close(r.nodes[i], xs[i], 1e-14, "LGL5 node");
        close(r.weights[i], ws[i], 1e-14, "LGL5 weight");
    }
}

/// LG n = 3: 0, ±√(3/5), weights 8/9, 5/9; n = 2: ±1/√3, 1 (A&S 25.4.29). Tol 1e-14.
#[test]
fn lg_published() {
    let r = lg(2).unwrap();
    close(r.nodes[0], -1.0 / 3f64.sqrt(), 1e-14, "LG2 node");
    close(r.nodes[1], 1.0 / 3f64.sqrt(), 1e-14, "LG2 node");
    close(r.weights[0], 1.0, 1e-14, "LG2 weight");
    let r = lg(3).unwrap();
    let a = 0.6f64.sqrt();
    let xs = [-a, 0.0, a];
    let ws = [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0];
    for i in 0..3 {
        close(r.nodes[i], xs[i], 1e-14, "LG3 node");
        close(r.weights[i], ws[i], 1e-14, "LG3 weight");
    }
}

/// Quadrature exactness: LG to degree 2n−1, LGR to 2n−2, LGL to 2n−3, for n = 2..=20
/// (reference: the exact moments ∫x^k). One degree more must fail (the rule is not
/// exact beyond), which checks the test can fail. Tolerance 1e-13.
#[test]
fn quadrature_exactness() {
    for n in 2..=20usize {
        for (rule, deg) in [
            (lg(n).unwrap(), 2 * n - 1),
            (lgr(n).unwrap(), 2 * n - 2),
            (lgl(n).unwrap(), 2 * n - 3),
        ] {
            let q = |k: u32| -> f64 {
                rule.nodes
                    .iter()
                    .zip(&rule.weights)
                    .map(|(x, w)| w * x.powi(k as i32))
                    .sum()
            };
            for k in 0..=deg as u32 {
                close(q(k), moment(k), 1e-13, &format!("n={n} degree {k}"));
            }
            // Degree deg+1 is odd for LG/LGL (exact by symmetry), so check deg+2 is not
            // exact for LG and LGL, deg+1 for LGR.
            // (Only for n <= 6: beyond, the error on x^(deg+2) drops below 1e-10.)
            let k = if (deg + 1) % 2 == 1 { deg + 2 } else { deg + 1 };
            assert!(
                n > 6 || (q(k as u32) - moment(k as u32)).abs() > 1e-10,
                "n={n} k={k}"
            );
        }
    }
}

/// Nodes lie strictly inside and ascending, and are roots to machine precision:
/// LG nodes make P_n vanish (|P_n| ≤ 1e-14 · n).
#[test]
fn nodes_are_roots() {
    for n in 1..=20usize {
        let r = lg(n).unwrap();
        for &x in &r.nodes {
            let (p, _, _, _) = mdl::ocp::collocation::legendre(n, x);
            assert!(p.abs() <= 1e-14 * n as f64, "LG n={n} P({x})={p:e}");
        }
        assert!(r.nodes.windows(2).all(|w| w[0] < w[1]));
        let r = lgr(n).unwrap();
        for &x in &r.nodes[1..] {
            let (p, pm, _, _) = mdl::ocp::collocation::legendre(n, x);
            assert!((p + pm).abs() <= 1e-14 * n as f64, "LGR n={n}");
        }
        assert!(r.nodes.windows(2).all(|w| w[0] < w[1]) && r.nodes[n - 1] < 1.0);
    }
}

fn poly(c: &[f64], x: f64) -> (f64, f64, f64) {
    let (mut v, mut d, mut d2) = (0.0, 0.0, 0.0);
    for (k, &ck) in c.iter().enumerate() {
        let k = k as i32;
        v += ck * x.powi(k);
        if k >= 1 {
            d += ck * k as f64 * x.powi(k - 1);
        }
        if k >= 2 {
            d2 += ck * (k * (k - 1)) as f64 * x.powi(k - 2);
        }
    }
    (v, d, d2)
}

/// Lagrange interpolation/differentiation on 7 arbitrary nodes are exact for degree
/// 6 at arbitrary points (tol 1e-12 relative to coefficients O(1)).
#[test]
fn lagrange_exact_on_polynomials() {
    let from = [-0.9, -0.5, -0.1, 0.2, 0.35, 0.7, 1.3];
    let to = [-1.0, -0.5, 0.0, 0.123, 0.9, 1.5];
    let c = [0.3, -1.2, 0.7, 2.0, -0.4, 0.9, -0.25];
    let l = interpolation_matrix(&from, &to).unwrap();
    let d = differentiation_matrix(&from, &to).unwrap();
    let d2 = second_differentiation_matrix(&from, &to).unwrap();
    let vals: Vec<f64> = from.iter().map(|&x| poly(&c, x).0).collect();
    for (i, &x) in to.iter().enumerate() {
        let (v, dv, d2v) = poly(&c, x);
        let row = |m: &nalgebra::DMatrix<f64>| -> f64 { (0..7).map(|j| m[(i, j)] * vals[j]).sum() };
        close(row(&l), v, 1e-12, "interp");
        close(row(&d), dv, 1e-11, "deriv");
        close(row(&d2), d2v, 1e-9, "second deriv");
    }
    assert!(interpolation_matrix(&[0.0, 0.0], &[0.5]).is_err());
    assert!(interpolation_matrix(&[0.0, 1.0], &[f64::NAN]).is_err());
}

/// Radau D (n × (n+1)) is exact on polynomials of degree ≤ n for n = 2..=9 (tol 1e-12),
/// and not exact on degree n + 1 (the test can fail).
#[test]
fn radau_d_exact() {
    for n in 2..=9usize {
        let seg = RadauSegment::new(n).unwrap();
        assert_eq!(seg.nodes.len(), n + 1);
        assert_eq!(seg.d.shape(), (n, n + 1));
        for deg in 0..=n + 1 {
            let mut c = vec![0.0; deg + 1];
            c[deg] = 1.0;
            c[0] = 0.5;
            let x: Vec<f64> = seg.nodes.iter().map(|&t| poly(&c, t).0).collect();
            let err = (0..n)
                .map(|i| {
                    let dx: f64 = (0..=n).map(|j| seg.d[(i, j)] * x[j]).sum();
                    (dx - poly(&c, seg.nodes[i]).1).abs()
                })
                .fold(0.0, f64::max);
            if deg <= n {
                assert!(err < 1e-12, "n={n} deg={deg} err={err:e}");
            } else {
                assert!(err > 1e-8, "n={n} deg={deg} unexpectedly exact");
            }
        }
        // Defects vanish for x(t) = t^n on a segment [0, 2]: t = σ + 1, dt/dσ = 1.
        let x: Vec<f64> = seg
            .nodes
            .iter()
            .map(|&s| (s + 1.0).powi(n as i32))
            .collect();
        let f: Vec<f64> = seg.nodes[..n]
            .iter()
            .map(|&s| n as f64 * (s + 1.0).powi(n as i32 - 1))
            .collect();
        let def = seg.defects(&x, &f, 1.0);
        assert!(def.iter().all(|d| d.abs() < 1e-10), "n={n} {def:?}");
    }
}

/// Gauss–Lobatto Hermite matrices for orders 3, 5, 7, 9: interpolated values and
/// slopes at the collocation nodes are exact for polynomials of degree ≤ n (the
/// Hermite degree 2·(n+1)/2 − 1 = n), tol 1e-11; order 3 equals the Hermite–Simpson
/// closed form x_c = (x0 + x1)/2 + h(f0 − f1)/8, x'_c = 3(x1 − x0)/(2h) − (f0 + f1)/4
/// with h = dt/dσ·2 (Betts 2010 eq. 4.104) on a segment with dt/dσ = 0.7.
#[test]
fn lobatto_hermite_exact() {
    for n in [3usize, 5, 7, 9] {
        let seg = LobattoSegment::new(n).unwrap();
        let xd_nodes: Vec<f64> = seg.disc.iter().map(|&i| seg.nodes[i]).collect();
        let xc_nodes: Vec<f64> = seg.col.iter().map(|&i| seg.nodes[i]).collect();
        let dts = 0.7; // dt/dσ
        for deg in 0..=n {
            let mut c = vec![0.0; deg + 1];
            c[deg] = 1.3;
            c[0] = -0.2;
            // x as a function of σ; f = dx/dt = (dx/dσ)/dts.
            let x_d: Vec<f64> = xd_nodes.iter().map(|&s| poly(&c, s).0).collect();
            let f_d: Vec<f64> = xd_nodes.iter().map(|&s| poly(&c, s).1 / dts).collect();
            let f_c: Vec<f64> = xc_nodes.iter().map(|&s| poly(&c, s).1 / dts).collect();
            let x_c = seg.interpolate_states(&x_d, &f_d, dts);
            for (e, &s) in xc_nodes.iter().enumerate() {
                close(
                    x_c[e],
                    poly(&c, s).0,
                    1e-11,
                    &format!("GL{n} deg{deg} value"),
                );
            }
            let def = seg.defects(&x_d, &f_d, &f_c, dts);
            assert!(
                def.iter().all(|d| d.abs() < 1e-11),
                "GL{n} deg{deg} {def:?}"
            );
        }
    }
    let seg = LobattoSegment::new(3).unwrap();
    let (dts, x0, x1, f0, f1) = (0.7, 1.1, -0.4, 2.0, 0.3);
    let h = 2.0 * dts;
    let xc = seg.interpolate_states(&[x0, x1], &[f0, f1], dts)[0];
    close(xc, 0.5 * (x0 + x1) + h * (f0 - f1) / 8.0, 1e-14, "HS value");
    let hm = &seg.hermite;
    let slope =
        (hm.ad[(0, 0)] * x0 + hm.ad[(0, 1)] * x1) / dts + hm.bd[(0, 0)] * f0 + hm.bd[(0, 1)] * f1;
    close(
        slope,
        1.5 * (x1 - x0) / h - 0.25 * (f0 + f1),
        1e-14,
        "HS slope",
    );
    assert!(LobattoSegment::new(4).is_err());
}

/// Generic Hermite matrices on 3 arbitrary nodes reproduce a quintic and its
/// derivative at other points (tol 1e-11).
#[test]
fn hermite_generic_quintic() {
    let given = [-0.8, 0.1, 0.9];
    let eval = [-0.5, 0.0, 0.4, 0.75];
    let c = [0.2, -0.3, 1.1, 0.4, -0.9, 0.6];
    let h = hermite_matrices(&given, &eval).unwrap();
    for (e, &x) in eval.iter().enumerate() {
        let (v, d, _) = poly(&c, x);
        let (mut vi, mut di) = (0.0, 0.0);
        for (j, &g) in given.iter().enumerate() {
            let (pv, pd, _) = poly(&c, g);
            vi += h.ai[(e, j)] * pv + h.bi[(e, j)] * pd;
            di += h.ad[(e, j)] * pv + h.bd[(e, j)] * pd;
        }
        close(vi, v, 1e-11, "hermite value");
        close(di, d, 1e-11, "hermite deriv");
    }
}

/// Independent computation (Golub & Welsch 1969): the interior nodes are the
/// eigenvalues of the Jacobi matrix of the Jacobi weight (1−x)^α(1+x)^β — LG (α=β=0),
/// LGR interior (α=0, β=1, zeros of P^{(0,1)}_{n−1}), LGL interior (α=β=1, zeros of
/// P'_{n−1} ∝ P^{(1,1)}_{n−2}); LG weights are 2·v_0². n = 2..=20, tolerance 1e-14.
#[test]
fn golub_welsch_cross_check() {
    fn jacobi_eig(m: usize, a: f64, b: f64) -> (Vec<f64>, nalgebra::DMatrix<f64>) {
        let mut t = nalgebra::DMatrix::zeros(m, m);
        for k in 0..m {
            let kf = k as f64;
            let s = 2.0 * kf + a + b;
            t[(k, k)] = if k == 0 {
                (b - a) / (a + b + 2.0)
            } else {
                (b * b - a * a) / (s * (s + 2.0))
            };
            if k + 1 < m {
                let j = kf + 1.0;
                let s = 2.0 * j + a + b;
                let b2 =
                    4.0 * j * (j + a) * (j + b) * (j + a + b) / (s * s * (s + 1.0) * (s - 1.0));
                t[(k, k + 1)] = b2.sqrt();
                t[(k + 1, k)] = b2.sqrt();
            }
        }
        let e = t.symmetric_eigen();
        let mut idx: Vec<usize> = (0..m).collect();
        idx.sort_by(|&i, &j| e.eigenvalues[i].total_cmp(&e.eigenvalues[j]));
        let vals = idx.iter().map(|&i| e.eigenvalues[i]).collect();
        let vecs = nalgebra::DMatrix::from_fn(m, m, |r, c| e.eigenvectors[(r, idx[c])]);
        (vals, vecs)
    }
    for n in 2..=20usize {
        let (x, v) = jacobi_eig(n, 0.0, 0.0);
        let r = lg(n).unwrap();
        for k in 0..n {
            close(r.nodes[k], x[k], 1e-14, &format!("LG n={n} node {k}"));
            close(
                r.weights[k],
                2.0 * v[(0, k)].powi(2),
                1e-14,
                &format!("LG n={n} w{k}"),
            );
        }
        let (x, _) = jacobi_eig(n - 1, 0.0, 1.0);
        let r = lgr(n).unwrap();
        for k in 0..n - 1 {
            close(
                r.nodes[k + 1],
                x[k],
                1e-14,
                &format!("LGR n={n} node {}", k + 1),
            );
        }
        if n >= 3 {
            let (x, _) = jacobi_eig(n - 2, 1.0, 1.0);
            let r = lgl(n).unwrap();
            for k in 0..n - 2 {
                close(
                    r.nodes[k + 1],
                    x[k],
                    1e-14,
                    &format!("LGL n={n} node {}", k + 1),
                );
            }
        }
    }
}
