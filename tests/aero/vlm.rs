//! Vortex-lattice checks against published and analytic references (benchmarks.md B4).

use crate::baseline;
use mdl::aero::*;
use std::f64::consts::PI;

fn sections(
    eta: &[f64],
    half_span: f64,
    chord: impl Fn(f64) -> f64,
    x_le: impl Fn(f64) -> f64,
) -> Sections<f64> {
    Sections {
        y: eta.iter().map(|e| e * half_span).collect(),
        x_le: eta.iter().map(|&e| x_le(e)).collect(),
        chord: eta.iter().map(|&e| chord(e)).collect(),
        twist: vec![0.0; eta.len()],
    }
}

/// Bertin & Smith, "Aerodynamics for Engineers" (2nd ed., 1989, §7.4, the worked
/// vortex-lattice example, pp. 271–276): a 45° swept, untapered, untwisted wing of aspect
/// ratio 5 with four horseshoe vortices on the semispan (bound vortex at the quarter chord,
/// control points at the three-quarter chord, legs parallel to x) gives
/// Γ_n / (4π b U∞ α) = 0.0273, 0.0287, 0.0286, 0.0250 and CL_α = 3.443 /rad.
/// The same discretisation must reproduce those printed values: Γ to their last printed
/// digit (±6e-5), CL_α to 0.1 %.
#[test]
fn bertin_smith_swept_wing_example() {
    let eta = Spacing::Uniform.stations(4);
    let (c, half_span) = (1.0, 2.5); // b = 5 c: AR 5 with S = b c
    let s = sections(&eta, half_span, |_| c, |e| e * half_span); // tan 45° = 1
    let vlm = Vlm::new(Mesh::from_sections(&s, 1).unwrap()).unwrap();
    let alpha = 1e-3;
    let sol = vlm.analyse(alpha).unwrap();
    let cla = sol.cl / alpha;
    println!("Bertin & Smith wing: CL_alpha = {cla:.5} /rad (book 3.443)");
    assert!((cla - 3.443).abs() / 3.443 < 1e-3, "CL_alpha = {cla}");
    let book = [0.0273, 0.0287, 0.0286, 0.0250];
    for (g, b) in sol.circulation.iter().zip(book) {
        let g = g / (4.0 * PI * 2.0 * half_span * alpha);
        println!("  Gamma/(4 pi b U alpha) = {g:.5} (book {b})");
        assert!((g - b).abs() < 6e-5, "{g} vs {b}");
    }
}

/// An elliptic planform (c = c0 sqrt(1 − eta²), straight quarter-chord line, AR 12, 80
/// tip-clustered × 4 chordwise panels) carries an elliptic load: e = CL²/(π AR CDi) within
/// 2 % of 1 (benchmarks.md B4; Prandtl's lifting-line theory and Munk's minimum-induced-drag
/// theorem). The near-field induced drag agrees with the Trefftz value to 2 %.
#[test]
fn elliptic_wing_span_efficiency() {
    let ar = 12.0;
    let c0 = 1.0;
    let half_span = ar * PI * c0 / 8.0; // S = π b c0 / 4, AR = b²/S = 4 b /(π c0)
    let eta = Spacing::SineTip.stations(80);
    let chord = |e: f64| c0 * (1.0 - e * e).max(0.0).sqrt();
    let s = sections(&eta, half_span, chord, |e| 0.25 * (c0 - chord(e)));
    let vlm = Vlm::new(Mesh::from_sections(&s, 4).unwrap()).unwrap();
    let sol = vlm.analyse(4f64.to_radians()).unwrap();
    let nf = vlm.near_field_cdi(&sol);
    let ar_mesh = vlm.mesh().aspect_ratio();
    println!(
        "elliptic AR {ar_mesh:.4}: CL {:.5} CDi {:.6} e {:.5}, near field {nf:.6} ({:+.3} %)",
        sol.cl,
        sol.cdi,
        sol.span_efficiency,
        100.0 * (nf / sol.cdi - 1.0)
    );
    assert!((ar_mesh - ar).abs() / ar < 2e-3);
    assert!(
        (sol.span_efficiency - 1.0).abs() < 0.02,
        "e = {}",
        sol.span_efficiency
    );
    assert!((nf / sol.cdi - 1.0).abs() < 0.02);
    // The spanwise load is elliptic: cl·c within 3 % of the elliptic one of the same CL
    // inboard of eta = 0.9 (the tip strips are where the discretisation error sits).
    let b = vlm.mesh().span();
    let c_ell0 = 4.0 * sol.cl * vlm.area() / (PI * b);
    for st in sol.strips.iter().filter(|st| st.y / half_span < 0.9) {
        let ell = c_ell0 * (1.0 - (st.y / half_span).powi(2)).sqrt();
        assert!(
            (st.cl_c - ell).abs() / ell < 0.03,
            "y {} cl_c {} elliptic {}",
            st.y,
            st.cl_c,
            ell
        );
    }
}

/// Flat rectangular wing of aspect ratio 6 against lifting-surface theory: Tuck (1993),
/// "Some accurate solutions of the lifting surface integral equation", J. Austral. Math.
/// Soc. Ser. B 35, 127–144, fits his accurate solutions for rectangular flat plates by
/// CL_α = 2π − (π/A)(ln A + 2.5620) + (1.404/A²)(ln A + 3.645), i.e. 4.2156 /rad at A = 6
/// (formula as quoted by Branlard, "Wind Turbine Aerodynamics and Vorticity-Based Methods",
/// Springer 2017, ch. 45). Tolerance 2 % on the 40 × 4 and 80 × 8 meshes (uniform spacing).
/// Also: the lattice converges (successive differences shrink, the finest two within 0.5 %).
/// Helmbold's (1942) formula 2πA/(2 + sqrt(A² + 4)) = 4.529 /rad, derived for elliptic
/// wings, is printed for comparison only.
#[test]
fn rectangular_ar6_lift_slope() {
    let meshes = [(10, 1), (20, 2), (40, 4), (80, 8)];
    let cla: Vec<f64> = meshes
        .iter()
        .map(|&(ns, nc)| {
            let eta = Spacing::Uniform.stations(ns);
            let s = sections(&eta, 3.0, |_| 1.0, |_| 0.0);
            let vlm = Vlm::new(Mesh::from_sections(&s, nc).unwrap()).unwrap();
            assert!((vlm.mesh().aspect_ratio() - 6.0).abs() < 1e-12);
            vlm.analyse(1e-3).unwrap().cl / 1e-3
        })
        .collect();
    let a: f64 = 6.0;
    let tuck = 2.0 * PI - PI / a * (a.ln() + 2.5620) + 1.404 / (a * a) * (a.ln() + 3.645);
    let helmbold = 2.0 * PI * a / (2.0 + (a * a + 4.0).sqrt());
    for (m, c) in meshes.iter().zip(&cla) {
        println!(
            "rectangular AR 6, {}x{}: CL_alpha = {c:.5} /rad, Tuck {tuck:.4} ({:+.2} %), Helmbold {helmbold:.4}",
            m.0,
            m.1,
            100.0 * (c / tuck - 1.0)
        );
    }
    for c in &cla[2..] {
        assert!((c - tuck).abs() / tuck < 0.02, "{c} vs Tuck {tuck}");
    }
    let d: Vec<f64> = cla.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    assert!(d.windows(2).all(|w| w[1] < w[0]), "differences {d:?}");
    assert!(d[2] / cla[3] < 5e-3);
}

/// The Explorer baseline wing (explorer.md §1): fitted chord control points (the spec quotes
/// about [1.0001, 1.0087, 0.8675, 0.6235, 0.3016]; checked to 1e-4), S about 15.74 m²
/// (1e-2 relative), CL and CDi at 2, 6, 10 deg printed with the near-field drag beside.
#[test]
fn explorer_baseline_wing() {
    let cp = explorer_baseline_chord().unwrap();
    println!("fitted chord control points: {cp:.5?}");
    for (c, s) in cp.iter().zip([1.0001, 1.0087, 0.8675, 0.6235, 0.3016]) {
        assert!((c - s).abs() < 1e-4);
    }
    let vlm = baseline(20);
    let m = vlm.mesh();
    println!(
        "S = {:.5} m2, b = {:.3} m, AR = {:.4}, MAC = {:.5} m",
        vlm.area(),
        m.span(),
        m.aspect_ratio(),
        m.mean_aerodynamic_chord()
    );
    assert!((vlm.area() - 15.74).abs() / 15.74 < 1e-2);
    for a in [2.0f64, 6.0, 10.0] {
        let sol = vlm.analyse(a.to_radians()).unwrap();
        let nf = vlm.near_field_cdi(&sol);
        println!(
            "alpha {a:4.1} deg: CL {:.6} CDi {:.7} e {:.4} | near field {nf:.7} ({:+.2} %)",
            sol.cl,
            sol.cdi,
            sol.span_efficiency,
            100.0 * (nf / sol.cdi - 1.0)
        );
        // Near field and Trefftz plane are two discretisations of the same drag.
        assert!((nf / sol.cdi - 1.0).abs() < 0.03);
    }
}

/// Mesh convergence of the baseline at 6 deg on 10, 20, 40, 80 spanwise panels (benchmarks.md
/// B4): CL and CDi change monotonically and their differences from the finest mesh shrink.
#[test]
fn explorer_baseline_convergence() {
    let alpha = 6f64.to_radians();
    let res: Vec<(usize, f64, f64)> = [10, 20, 40, 80]
        .iter()
        .map(|&n| {
            let s = baseline(n).analyse(alpha).unwrap();
            (n, s.cl, s.cdi)
        })
        .collect();
    let (_, cl_f, cd_f) = res[3];
    println!("n_span   CL        CDi        CL-CL80     CDi-CDi80");
    for (n, cl, cd) in &res {
        println!(
            "{n:5}  {cl:.6}  {cd:.7}  {:+.2e}  {:+.2e}",
            cl - cl_f,
            cd - cd_f
        );
    }
    for k in 0..2 {
        assert!((res[k + 1].1 - cl_f).abs() < (res[k].1 - cl_f).abs());
        assert!((res[k + 1].2 - cd_f).abs() < (res[k].2 - cd_f).abs());
    }
    let mono = |f: &dyn Fn(&(usize, f64, f64)) -> f64| {
        let d: Vec<f64> = res.windows(2).map(|w| f(&w[1]) - f(&w[0])).collect();
        d.iter().all(|x| *x > 0.0) || d.iter().all(|x| *x < 0.0)
    };
    assert!(mono(&|r| r.1) && mono(&|r| r.2));
}

/// The SVG drawings are well-formed and carry one polyline per mesh line (both halves), the
/// outline and quarter-chord line, and the VLM and elliptic curves; checked by counting
/// elements (the drawings themselves are for people).
#[test]
fn svg_drawings() {
    let vlm = baseline(20);
    let svg = planform_svg(vlm.mesh());
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    // (3 chordwise lines + 21 station lines + outline + quarter chord) per half.
    assert_eq!(svg.matches("<polyline").count(), 2 * (3 + 21 + 2));
    let sol = vlm.analyse(6f64.to_radians()).unwrap();
    let lift = lift_distribution_svg(&sol, vlm.mesh().span(), vlm.area());
    assert_eq!(lift.matches("<circle").count(), 20);
    assert_eq!(lift.matches("<polyline").count(), 4);
    assert!(!svg.contains("NaN") && !lift.contains("NaN"));
    let dir = std::env::temp_dir();
    std::fs::write(dir.join("aero_baseline_planform.svg"), &svg).unwrap();
    std::fs::write(dir.join("aero_baseline_lift.svg"), &lift).unwrap();
}
