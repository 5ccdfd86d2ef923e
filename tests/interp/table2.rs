//! 2-D tables: exact reproduction of bilinear functions, agreement of the tensor-product
//! spline with 1-D natural splines on grid lines, derivatives against central differences,
//! Clamp/Extrapolate and input errors.

use mdl::interp::{Extrapolation, Method1, Method2, Table1D, Table2D, TableError};
use num_dual::{second_derivative, Dual2_64, Dual64, HyperDual64};

const XS: [f64; 5] = [0.0, 0.4, 1.5, 2.0, 3.1];
const YS: [f64; 4] = [-1.0, 0.0, 0.3, 2.0];

fn grid(f: impl Fn(f64, f64) -> f64) -> Vec<f64> {
    XS.iter()
        .flat_map(|&x| YS.iter().map(move |&y| (x, y)))
        .map(|(x, y)| f(x, y))
        .collect()
}

fn wavy(x: f64, y: f64) -> f64 {
    (1.3 * x).sin() * (0.7 * y).cos() + 0.2 * x * y * y
}

fn table(z: Vec<f64>, m: Method2, e: Extrapolation) -> Table2D {
    Table2D::new(XS.to_vec(), YS.to_vec(), z, m, e).unwrap()
}

/// f = a + b x + c y + d x y is reproduced exactly by both methods, inside and (with
/// Extrapolate) outside the grid: natural splines reproduce lines, so their tensor product
/// reproduces products of lines (analytic). Tolerance 1e-12 relative.
#[test]
fn bilinear_functions_are_reproduced() {
    let f = |x: f64, y: f64| 1.5 - 2.0 * x + 0.7 * y + 0.3 * x * y;
    for m in [Method2::Bilinear, Method2::Bicubic] {
        let t = table(grid(f), m, Extrapolation::Extrapolate);
        for i in 0..=20 {
            for j in 0..=20 {
                let x = -1.0 + 5.0 * i as f64 / 20.0;
                let y = -2.0 + 5.0 * j as f64 / 20.0;
                let v = t.eval(x, y);
                assert!(
                    (v - f(x, y)).abs() < 1e-12 * (1.0 + f(x, y).abs()),
                    "{m:?} ({x}, {y})"
                );
            }
        }
    }
}

/// Bilinear, hand-computed: at the centre of a cell the value is the mean of its corners.
/// Tolerance 1e-14 absolute.
#[test]
fn bilinear_cell_centre() {
    let z = grid(wavy);
    let t = table(z.clone(), Method2::Bilinear, Extrapolation::Clamp);
    let (i, j) = (2, 1);
    let ny = YS.len();
    let mean =
        (z[i * ny + j] + z[i * ny + j + 1] + z[(i + 1) * ny + j] + z[(i + 1) * ny + j + 1]) / 4.0;
    let v = t.eval(0.5 * (XS[i] + XS[i + 1]), 0.5 * (YS[j] + YS[j + 1]));
    assert!((v - mean).abs() < 1e-14);
}

/// Bicubic interpolates the grid and, along each grid line, equals the 1-D natural cubic
/// spline through that line's values (tensor-product property; independent 1-D code path).
/// Tolerance 1e-12 relative.
#[test]
fn bicubic_matches_natural_splines_on_grid_lines() {
    let z = grid(wavy);
    let ny = YS.len();
    let t = table(z.clone(), Method2::Bicubic, Extrapolation::Extrapolate);
    for (i, &x) in XS.iter().enumerate() {
        for (j, &y) in YS.iter().enumerate() {
            assert!((t.eval(x, y) - z[i * ny + j]).abs() < 1e-12);
        }
        let row = Table1D::new(
            YS.to_vec(),
            z[i * ny..(i + 1) * ny].to_vec(),
            Method1::NaturalCubic,
            Extrapolation::Extrapolate,
        )
        .unwrap();
        for k in 0..=30 {
            let y = -1.5 + 4.0 * k as f64 / 30.0;
            let (a, b) = (t.eval(x, y), row.eval(y));
            assert!(
                (a - b).abs() < 1e-12 * (1.0 + b.abs()),
                "row {i} at y = {y}: {a} vs {b}"
            );
        }
    }
    for (j, &y) in YS.iter().enumerate() {
        let col: Vec<f64> = (0..XS.len()).map(|i| z[i * ny + j]).collect();
        let col = Table1D::new(
            XS.to_vec(),
            col,
            Method1::NaturalCubic,
            Extrapolation::Extrapolate,
        )
        .unwrap();
        for k in 0..=30 {
            let x = -0.5 + 4.0 * k as f64 / 30.0;
            let (a, b) = (t.eval(x, y), col.eval(x));
            assert!(
                (a - b).abs() < 1e-12 * (1.0 + b.abs()),
                "column {j} at x = {x}: {a} vs {b}"
            );
        }
    }
}

/// Gradient (Dual64 in each direction) against central differences of values, and the
/// Hessian (Dual2_64 for f_xx, f_yy; HyperDual64 for f_xy) against central differences of
/// gradients; h = 1e-6, tolerance 1e-6 relative (plus 1e-6 absolute). Off grid lines
/// (derivatives of Bilinear jump there), inside and outside the grid.
#[test]
fn derivatives_match_central_differences() {
    let h = 1e-6;
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-6 * (1.0 + b.abs());
    for m in [Method2::Bilinear, Method2::Bicubic] {
        let t = table(grid(wavy), m, Extrapolation::Extrapolate);
        let fx = |x: f64, y: f64| t.eval(Dual64::new(x, 1.0), Dual64::from(y)).eps;
        let fy = |x: f64, y: f64| t.eval(Dual64::from(x), Dual64::new(y, 1.0)).eps;
        for &(x, y) in &[
            (0.2, -0.5),
            (1.0, 0.1),
            (1.7, 1.1),
            (2.6, 1.9),
            (-0.4, 2.5),
            (3.5, -1.3),
        ] {
            let gx = (t.eval(x + h, y) - t.eval(x - h, y)) / (2.0 * h);
            let gy = (t.eval(x, y + h) - t.eval(x, y - h)) / (2.0 * h);
            assert!(
                close(fx(x, y), gx) && close(fy(x, y), gy),
                "{m:?} grad at ({x}, {y})"
            );
            let hd = t.eval(
                HyperDual64::new(x, 1.0, 0.0, 0.0),
                HyperDual64::new(y, 0.0, 1.0, 0.0),
            );
            assert!(close(hd.eps1, fx(x, y)) && close(hd.eps2, fy(x, y)));
            let fxy = (fx(x, y + h) - fx(x, y - h)) / (2.0 * h);
            assert!(
                close(hd.eps1eps2, fxy),
                "{m:?} f_xy at ({x}, {y}): {} vs {fxy}",
                hd.eps1eps2
            );
            let (_, _, fxx) = second_derivative(|v| t.eval(v, Dual2_64::from(y)), x);
            let (_, _, fyy) = second_derivative(|v| t.eval(Dual2_64::from(x), v), y);
            assert!(
                close(fxx, (fx(x + h, y) - fx(x - h, y)) / (2.0 * h)),
                "{m:?} f_xx"
            );
            assert!(
                close(fyy, (fy(x, y + h) - fy(x, y - h)) / (2.0 * h)),
                "{m:?} f_yy"
            );
        }
    }
}

/// Clamp holds each coordinate at the end of its axis (derivative 0 in that direction);
/// Extrapolate continues the end patches (continuous across the grid edge). Values from the
/// table itself at the edge; tolerance 1e-12 absolute.
#[test]
fn clamp_and_extrapolate() {
    let c = table(grid(wavy), Method2::Bicubic, Extrapolation::Clamp);
    let e = table(grid(wavy), Method2::Bicubic, Extrapolation::Extrapolate);
    let r = c.eval(Dual64::new(5.0, 1.0), Dual64::from(0.5));
    assert!((r.re - c.eval(3.1_f64, 0.5)).abs() < 1e-12 && r.eps == 0.0);
    let r = c.eval(Dual64::from(1.0), Dual64::new(-4.0, 1.0));
    assert!((r.re - c.eval(1.0_f64, -1.0)).abs() < 1e-12 && r.eps == 0.0);
    assert_eq!(c.eval(-3.0_f64, 9.0), c.eval(0.0_f64, 2.0));
    assert_eq!(c.eval(1.2_f64, 0.1), e.eval(1.2_f64, 0.1));
    let a = e.eval(Dual64::new(3.1 + 1e-9, 1.0), Dual64::from(0.5));
    let b = e.eval(Dual64::new(3.1 - 1e-9, 1.0), Dual64::from(0.5));
    assert!((a.re - b.re).abs() < 1e-8 && (a.eps - b.eps).abs() < 1e-6);
    assert!(
        (e.eval(3.5_f64, 0.5) - c.eval(3.5_f64, 0.5)).abs() > 1e-3,
        "extrapolation must differ from clamping here"
    );
}

/// Bad input gives errors naming the problem.
#[test]
fn errors() {
    let (b, e) = (Method2::Bilinear, Extrapolation::Clamp);
    let err = Table2D::new(vec![0.0, 1.0], vec![0.0, 1.0], vec![0.0; 3], b, e).unwrap_err();
    assert_eq!(
        err,
        TableError::GridMismatch {
            nx: 2,
            ny: 2,
            found: 3
        }
    );
    assert_eq!(err.to_string(), "a 2 x 2 grid needs 4 values, got 3");
    let err = Table2D::new(
        vec![0.0, 1.0],
        vec![0.0, 1.0],
        vec![0.0; 4],
        Method2::Bicubic,
        e,
    )
    .unwrap_err();
    assert!(matches!(
        err,
        TableError::TooFewPoints {
            needed: 3,
            found: 2,
            axis: "x",
            ..
        }
    ));
    let err = Table2D::new(vec![0.0, 1.0], vec![1.0, 0.5], vec![0.0; 4], b, e).unwrap_err();
    assert!(
        matches!(err, TableError::NotIncreasing { index: 1, .. })
            && err.to_string().contains("axis y")
    );
    let err = Table2D::new(
        vec![0.0, 1.0],
        vec![0.0, 1.0],
        vec![0.0, 1.0, f64::NAN, 0.0],
        b,
        e,
    )
    .unwrap_err();
    assert!(
        matches!(err, TableError::NonFinite { index: 2, .. })
            && err.to_string().starts_with("z[2]")
    );
}
