//! Property tests (proptest, 128 cases each): derivatives of random tables against central
//! differences, monotonicity of Pchip on random monotone data, partition of unity of random
//! B-spline bases.

use mdl::interp::{BSplineBasis, Extrapolation, Method1, Method2, Table1D, Table2D};
use num_dual::{Dual2_64, Dual64};
use proptest::prelude::*;

fn axis(steps: &[f64]) -> Vec<f64> {
    let mut x = vec![-1.0];
    for s in steps {
        let last = *x.last().unwrap();
        x.push(last + s);
    }
    x
}

fn method() -> impl Strategy<Value = Method1> {
    prop_oneof![
        Just(Method1::Linear),
        Just(Method1::Akima),
        Just(Method1::Pchip),
        Just(Method1::NaturalCubic)
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// Dual64 slope and Dual2_64 curvature of a random table at a random point (kept 1e-4
    /// from nodes, where derivatives may jump) against central differences, h = 1e-6;
    /// tolerance 1e-6 relative plus 1e-6 times the data scale. Points beyond the axis
    /// included (Extrapolate).
    #[test]
    fn table1_derivatives(
        steps in prop::collection::vec(0.05f64..2.0, 2..9),
        ys in prop::collection::vec(-10.0f64..10.0, 10),
        m in method(),
        u in -0.2f64..1.2,
    ) {
        let x = axis(&steps);
        let y = ys[..x.len()].to_vec();
        let t = Table1D::new(x.clone(), y, m, Extrapolation::Extrapolate).unwrap();
        let v = x[0] + u * (x[x.len() - 1] - x[0]);
        prop_assume!(x.iter().all(|&xi| (xi - v).abs() > 1e-4));
        let h = 1e-6;
        let d = t.eval(Dual64::new(v, 1.0)).eps;
        let fd = (t.eval(v + h) - t.eval(v - h)) / (2.0 * h);
        prop_assert!((d - fd).abs() <= 1e-6 * (d.abs() + 10.0), "{:?} f' {} vs {}", m, d, fd);
        let d2 = t.eval(Dual2_64::new(v, 1.0, 0.0)).v2;
        let fd2 = (t.eval(Dual64::new(v + h, 1.0)).eps - t.eval(Dual64::new(v - h, 1.0)).eps) / (2.0 * h);
        prop_assert!((d2 - fd2).abs() <= 1e-6 * (d2.abs() + 10.0), "{:?} f'' {} vs {}", m, d2, fd2);
    }

    /// Pchip keeps random non-decreasing data non-decreasing and inside each segment's data
    /// range (Fritsch–Carlson); 200 samples, tolerance 1e-12 times the data scale.
    #[test]
    fn pchip_monotone(
        steps in prop::collection::vec(0.05f64..2.0, 2..9),
        rises in prop::collection::vec(prop_oneof![Just(0.0), 0.0f64..5.0], 9),
    ) {
        let x = axis(&steps);
        let mut y = vec![0.0];
        for r in &rises[..x.len() - 1] {
            let last = *y.last().unwrap();
            y.push(last + r);
        }
        let t = Table1D::new(x.clone(), y.clone(), Method1::Pchip, Extrapolation::Clamp).unwrap();
        let tol = 1e-12 * (1.0 + y[y.len() - 1]);
        let mut prev = f64::NEG_INFINITY;
        for k in 0..=200 {
            let v = x[0] + (x[x.len() - 1] - x[0]) * k as f64 / 200.0;
            let f = t.eval(v);
            prop_assert!(f >= prev - tol);
            let i = x.partition_point(|&a| a <= v).clamp(1, x.len() - 1) - 1;
            prop_assert!(f >= y[i] - tol && f <= y[i + 1] + tol);
            prev = f;
        }
    }

    /// Random 2-D grids: the bicubic gradient (Dual64 per direction) against central
    /// differences, h = 1e-6, tolerance 1e-6 relative plus 1e-6 times the data scale.
    #[test]
    fn table2_gradient(
        sx in prop::collection::vec(0.1f64..2.0, 2..6),
        sy in prop::collection::vec(0.1f64..2.0, 2..6),
        zs in prop::collection::vec(-10.0f64..10.0, 36),
        u in -0.2f64..1.2,
        w in -0.2f64..1.2,
    ) {
        let (x, y) = (axis(&sx), axis(&sy));
        let z = zs[..x.len() * y.len()].to_vec();
        let t = Table2D::new(x.clone(), y.clone(), z, Method2::Bicubic, Extrapolation::Extrapolate).unwrap();
        let a = x[0] + u * (x[x.len() - 1] - x[0]);
        let b = y[0] + w * (y[y.len() - 1] - y[0]);
        let h = 1e-6;
        let gx = t.eval(Dual64::new(a, 1.0), Dual64::from(b)).eps;
        let gy = t.eval(Dual64::from(a), Dual64::new(b, 1.0)).eps;
        let fx = (t.eval(a + h, b) - t.eval(a - h, b)) / (2.0 * h);
        let fy = (t.eval(a, b + h) - t.eval(a, b - h)) / (2.0 * h);
        prop_assert!((gx - fx).abs() <= 1e-6 * (gx.abs() + 10.0), "{} vs {}", gx, fx);
        prop_assert!((gy - fy).abs() <= 1e-6 * (gy.abs() + 10.0), "{} vs {}", gy, fy);
    }

    /// Random clamped knot vectors: basis values are non-negative and sum to 1 (analytic);
    /// tolerance 1e-13.
    #[test]
    fn bspline_partition_of_unity(
        interior in prop::collection::vec(0.0f64..1.0, 0..6),
        order in 1usize..5,
        t in -0.1f64..1.1,
    ) {
        let mut inner = interior.clone();
        inner.sort_by(f64::total_cmp);
        let mut knots = vec![0.0; order];
        knots.extend(inner);
        knots.extend(std::iter::repeat_n(1.0, order));
        let b = BSplineBasis::new(knots, order).unwrap();
        let v = b.eval(t);
        prop_assert!(v.iter().all(|&a| a >= -1e-13));
        prop_assert!((v.iter().sum::<f64>() - 1.0).abs() < 1e-13);
    }
}
