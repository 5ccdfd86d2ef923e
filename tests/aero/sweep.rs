//! The accuracy study of the polar fit (spec/explorer.md §2, paper §4.3) on the Explorer
//! baseline (20 × 2 panels, tip-clustered spacing).
//!
//! References: (1) at the two fit angles the fit reproduces the VLM (1e-12 relative, both are
//! the same numbers up to rounding); (2) the VLM lift is exactly `CL(α) = A cos α + B sin α`
//! (the matrix does not depend on α, the boundary condition is `−V∞·n` with
//! `V∞ = (cos α, 0, sin α)`), so the CL error of the straight-line fit is known in closed
//! form from `A = CL(0)` and `B = CL(90°)`: checked to 1e-9 absolute; (3) the sweep's VLM
//! values equal the reference `Vlm` analysis (1e-12 relative). The largest errors are
//! printed (run with `--nocapture`) and bounded by the figures of explorer.md §2 (about
//! 0.5 % for CL at the sweep ends): CL < 1 %, CD < 2 % where |CL| ≥ 0.1.

use crate::baseline_mesh;
use mdl::aero::*;

#[test]
fn sweep_errors_on_the_baseline() {
    let sw = sweep(baseline_mesh(20), &SweepSettings::default()).unwrap();
    assert_eq!(sw.rows.len(), 17);
    assert_eq!(sw.rows[0].alpha_deg, -2.0);
    assert_eq!(sw.rows[16].alpha_deg, 14.0);
    for r in sw
        .rows
        .iter()
        .filter(|r| r.alpha_deg == 2.0 || r.alpha_deg == 6.0)
    {
        assert!(
            r.cl_rel_err.abs() < 1e-12 && r.cd_rel_err.abs() < 1e-12,
            "{r:?}"
        );
    }
    // (2) closed-form CL error of the fit.
    let vlm = FastVlm::new(baseline_mesh(20)).unwrap();
    let (a, b) = (
        vlm.analyse(0.0).unwrap().cl,
        vlm.analyse(std::f64::consts::FRAC_PI_2).unwrap().cl,
    );
    let cl = |al: f64| a * al.cos() + b * al.sin();
    let (a1, a2) = (2f64.to_radians(), 6f64.to_radians());
    let slope = (cl(a2) - cl(a1)) / (a2 - a1);
    for r in &sw.rows {
        let al = r.alpha_deg.to_radians();
        let fit = cl(a1) + slope * (al - a1);
        assert!((r.cl_vlm - cl(al)).abs() < 1e-9, "{r:?}");
        assert!((r.cl_fit - fit).abs() < 1e-9, "{r:?}");
    }
    // (3) the reference analysis.
    let slow = Vlm::new(baseline_mesh(20)).unwrap();
    for r in [&sw.rows[0], &sw.rows[10], &sw.rows[16]] {
        let s = slow.analyse(r.alpha_deg.to_radians()).unwrap();
        assert!((r.cl_vlm - s.cl).abs() < 1e-12 * s.cl.abs());
        assert!((r.cd_vlm - s.cdi - EXPLORER_CD_PAR).abs() < 1e-12 * r.cd_vlm);
    }
    for r in &sw.rows {
        println!(
            "alpha {:5.1}  CL {:.6} fit {:.6} ({:+.4} %)  CD {:.6} fit {:.6} ({:+.4} %)",
            r.alpha_deg,
            r.cl_vlm,
            r.cl_fit,
            100.0 * r.cl_rel_err,
            r.cd_vlm,
            r.cd_fit,
            100.0 * r.cd_rel_err
        );
    }
    let (ecl, ecd) = (sw.max_cl_error(0.1).unwrap(), sw.max_cd_error(0.1).unwrap());
    println!(
        "max |CL err| {:.4} % at {} deg, max |CD err| {:.4} % at {} deg (|CL| >= 0.1)",
        100.0 * ecl.cl_rel_err.abs(),
        ecl.alpha_deg,
        100.0 * ecd.cd_rel_err.abs(),
        ecd.alpha_deg
    );
    assert!(ecl.cl_rel_err.abs() < 0.01, "{ecl:?}");
    assert!(ecd.cd_rel_err.abs() < 0.02, "{ecd:?}");
}

#[test]
fn sweep_csv_and_svg() {
    let sw = sweep(baseline_mesh(20), &SweepSettings::default()).unwrap();
    let csv = sw.to_csv();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 18);
    assert_eq!(
        lines[0],
        "alpha_deg,cl_vlm,cd_vlm,cl_fit,cd_fit,cl_rel_err,cd_rel_err"
    );
    // The CSV round-trips the values (10 significant digits).
    for (line, r) in lines[1..].iter().zip(&sw.rows) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(v.len(), 7);
        assert_eq!(v[0], r.alpha_deg);
        assert!((v[1] - r.cl_vlm).abs() <= 1e-9 * r.cl_vlm.abs());
        assert!((v[4] - r.cd_fit).abs() <= 1e-9 * r.cd_fit.abs());
    }
    let svg = sw.svg();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    // Three frames plus two series per panel.
    assert_eq!(svg.matches("<polyline").count(), 9);
    assert!(!svg.contains("NaN") && !svg.contains("inf"));
    let dir = std::env::temp_dir().join(format!("mdl_aero_sweep_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    sw.write_csv(&dir.join("sweep.csv")).unwrap();
    sw.write_svg(&dir.join("sweep.svg")).unwrap();
    assert_eq!(std::fs::read_to_string(dir.join("sweep.csv")).unwrap(), csv);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sweep_rejects_bad_settings() {
    for s in [
        SweepSettings {
            alpha_step: 0.0,
            ..SweepSettings::default()
        },
        SweepSettings {
            alpha_end: -5.0,
            ..SweepSettings::default()
        },
        SweepSettings {
            alpha_start: f64::NAN,
            ..SweepSettings::default()
        },
        SweepSettings {
            alpha_fit: (4.0, 4.0),
            ..SweepSettings::default()
        },
    ] {
        assert!(sweep(baseline_mesh(20), &s).is_err(), "{s:?}");
    }
}
