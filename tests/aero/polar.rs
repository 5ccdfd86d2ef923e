//! The two-point polar fit (explorer.md §2, paper eqs. 5–13) and its accuracy study
//! (paper §4.3) on the Explorer baseline wing (20 × 2 tip-clustered mesh).

use crate::baseline;
use mdl::aero::*;

/// The fit reproduces its two defining analyses exactly (1e-12 relative: they are the
/// equations it was solved from), and the eqs. 5–13 coefficients are printed.
#[test]
fn polar_fit_interpolates_its_two_analyses() {
    let vlm = baseline(20);
    let (a1, a2) = (2f64.to_radians(), 6f64.to_radians());
    let fit = PolarFit::from_vlm(&vlm, a1, a2, EXPLORER_CD_PAR).unwrap();
    println!(
        "CL_alpha {:.6} /rad, CL0 {:.6}, k {:.6}, CD0_vlm {:.4e}, CD_par {}",
        fit.cl_alpha, fit.cl0, fit.k, fit.cd0_vlm, fit.cd_par
    );
    for a in [a1, a2] {
        let s = vlm.analyse(a).unwrap();
        assert!((fit.cl(a) - s.cl).abs() < 1e-12 * s.cl.abs());
        assert!((fit.cd_vlm(s.cl) - s.cdi).abs() < 1e-12 * s.cdi.abs());
        assert!((fit.cd(s.cl) - s.cdi - EXPLORER_CD_PAR).abs() < 1e-12);
    }
    // Forces: L = ½ρv²S CL, D = ½ρv²S CD (checked against the formula written out).
    let (rho, v, s) = (1.1, 30.0, vlm.area());
    let (l, d) = fit.forces(rho, v, s, a2);
    let q = 0.5 * rho * v * v;
    assert!((l - q * s * fit.cl(a2)).abs() < 1e-12 * l);
    assert!((d - q * s * fit.cd(fit.cl(a2))).abs() < 1e-12 * d);
}

/// Accuracy sweep α = −2..14 deg in 1-deg steps: relative errors of the fitted CL and of the
/// fitted CD (with and without CD_par) against the VLM. Expected (explorer.md §2): about
/// 0.5 % in CL at the ends of the sweep with the exact sin α boundary condition, < 1 % in CD
/// away from CL = 0. Asserted: CL error < 1 % at every angle with |CL| > 0.1, total-CD
/// error < 1 % everywhere, induced-drag error < 2 % wherever CL > 0.3.
#[test]
fn polar_fit_accuracy_sweep() {
    let vlm = baseline(20);
    let fit =
        PolarFit::from_vlm(&vlm, 2f64.to_radians(), 6f64.to_radians(), EXPLORER_CD_PAR).unwrap();
    println!("alpha   CL_vlm    CL_fit   err_CL%   CDi_vlm    CDi_fit  err_CDi%  err_CD%");
    let (mut max_cl, mut max_cd, mut max_cdi) = (0.0f64, 0.0f64, 0.0f64);
    for deg in -2..=14 {
        let a = (deg as f64).to_radians();
        let s = vlm.analyse(a).unwrap();
        let cl_fit = fit.cl(a);
        let cdi_fit = fit.cd_vlm(cl_fit);
        let e_cl = (cl_fit - s.cl) / s.cl;
        let e_cdi = (cdi_fit - s.cdi) / s.cdi;
        let e_cd = (fit.cd(cl_fit) - (s.cdi + EXPLORER_CD_PAR)) / (s.cdi + EXPLORER_CD_PAR);
        println!(
            "{deg:4}  {:9.5} {cl_fit:9.5} {:8.3} {:10.6} {cdi_fit:10.6} {:8.3} {:8.3}",
            s.cl,
            100.0 * e_cl,
            s.cdi,
            100.0 * e_cdi,
            100.0 * e_cd
        );
        if s.cl.abs() > 0.1 {
            max_cl = max_cl.max(e_cl.abs());
            assert!(e_cl.abs() < 0.01, "CL error {e_cl} at {deg} deg");
        }
        if s.cl > 0.3 {
            max_cdi = max_cdi.max(e_cdi.abs());
            assert!(e_cdi.abs() < 0.02, "CDi error {e_cdi} at {deg} deg");
        }
        max_cd = max_cd.max(e_cd.abs());
        assert!(e_cd.abs() < 0.01, "CD error {e_cd} at {deg} deg");
    }
    println!(
        "max |error|: CL {:.3} % (|CL| > 0.1), CDi {:.3} % (CL > 0.3), CD incl. CD_par {:.3} %",
        100.0 * max_cl,
        100.0 * max_cdi,
        100.0 * max_cd
    );
}

/// An undetermined fit is an error, not a NaN.
#[test]
fn polar_fit_rejects_degenerate_points() {
    let p = (0.1, 0.5, 0.01);
    assert!(matches!(
        PolarFit::from_points(p, p, 0.012),
        Err(AeroError::PolarFit(_))
    ));
    let q = (0.2, -0.5, 0.02); // CL² equal: k undetermined
    assert!(matches!(
        PolarFit::from_points(p, q, 0.012),
        Err(AeroError::PolarFit(_))
    ));
    let r = (0.2, f64::NAN, 0.02);
    assert!(matches!(
        PolarFit::from_points(p, r, 0.012),
        Err(AeroError::NonFinite { .. })
    ));
}
