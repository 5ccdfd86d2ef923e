//! The accuracy study of the multi-fidelity model (the paper's §4.3 and figure 12,
//! `spec/explorer.md` §2): an angle-of-attack sweep with the vortex lattice against the
//! two-point polar fit ([`PolarFit`], eqs. 5–13) of the same lattice, with the relative
//! errors, a CSV writer and an SVG of the lift curve, the polar and the errors.
//!
//! Compared quantities at each angle α: `CL_vlm(α)` and `CD_vlm(α) = CDi(α) + CD_par`
//! against `CL_fit(α) = CL_α α + CL₀` and `CD_fit(α) = CD0_vlm + CD_par + k CL_fit(α)²` —
//! what a trajectory using the fit sees at that angle. Relative errors are
//! `(fit − vlm)/|vlm|`.

use std::fmt::Write;

use super::error::AeroError;
use super::fast_vlm::FastVlm;
use super::mesh::Mesh;
use super::polar::{PolarFit, EXPLORER_CD_PAR};
use super::svg::polyline;
use crate::syntax::limits::MAX_SWEEP_ANGLES;

/// The sweep and the fit (angles in degrees).
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSettings {
    /// First angle of the sweep (deg).
    pub alpha_start: f64,
    /// Last angle of the sweep (deg, included when on the step grid).
    pub alpha_end: f64,
    /// Step (deg, positive).
    pub alpha_step: f64,
    /// The two angles of the fit (deg).
    pub alpha_fit: (f64, f64),
    /// Parasite drag added to both the VLM and the fitted drag.
    pub cd_par: f64,
}

impl Default for SweepSettings {
    /// The study of `spec/explorer.md` §2: −2 to 14 deg in 1 deg steps, fit at 2 and 6 deg,
    /// `CD_par = 0.012`.
    fn default() -> Self {
        Self {
            alpha_start: -2.0,
            alpha_end: 14.0,
            alpha_step: 1.0,
            alpha_fit: (2.0, 6.0),
            cd_par: EXPLORER_CD_PAR,
        }
    }
}

/// One angle of the sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepRow {
    /// Angle of attack (deg).
    pub alpha_deg: f64,
    pub cl_vlm: f64,
    pub cd_vlm: f64,
    pub cl_fit: f64,
    pub cd_fit: f64,
    /// `(CL_fit − CL_vlm)/|CL_vlm|`.
    pub cl_rel_err: f64,
    /// `(CD_fit − CD_vlm)/|CD_vlm|`.
    pub cd_rel_err: f64,
}

/// The result of a sweep.
#[derive(Clone, Debug)]
pub struct Sweep {
    pub settings: SweepSettings,
    pub fit: PolarFit<f64>,
    pub rows: Vec<SweepRow>,
}

/// The number of angles of the sweep `start` to `end` in steps of `step` (deg).
///
/// Errors: an angle or step that is not finite, a step that is not positive, an end below
/// the start, more than [`MAX_SWEEP_ANGLES`] angles.
pub fn sweep_angles(start: f64, end: f64, step: f64) -> Result<usize, AeroError> {
    for (what, v) in [
        ("the first sweep angle", start),
        ("the last sweep angle", end),
        ("the sweep step", step),
    ] {
        if !v.is_finite() {
            return Err(AeroError::BadSweep(format!(
                "{what} is {v} deg; it must be a finite number"
            )));
        }
    }
    if step <= 0.0 {
        return Err(AeroError::BadSweep(format!(
            "the sweep step is {step} deg; it must be positive"
        )));
    }
    if end < start {
        return Err(AeroError::BadSweep(format!(
            "the sweep ends at {end} deg, below its start {start} deg"
        )));
    }
    let count = ((end - start) / step + 1e-9).floor() + 1.0;
    if count > MAX_SWEEP_ANGLES as f64 {
        return Err(AeroError::BadSweep(format!(
            "the sweep {start} to {end} deg in steps of {step} deg has {count} angles, more \
             than the limit of {MAX_SWEEP_ANGLES}"
        )));
    }
    Ok(count as usize)
}

/// Runs the sweep on one lattice (one factorisation for all angles, [`FastVlm`]).
///
/// Errors: those of [`sweep_angles`], a non-finite fit angle, the lattice errors, an
/// undetermined fit.
pub fn sweep(mesh: Mesh<f64>, settings: &SweepSettings) -> Result<Sweep, AeroError> {
    let s = settings;
    let count = sweep_angles(s.alpha_start, s.alpha_end, s.alpha_step)?;
    for (what, v) in [
        ("the first fit angle", s.alpha_fit.0),
        ("the second fit angle", s.alpha_fit.1),
    ] {
        if !v.is_finite() {
            return Err(AeroError::NonFinite {
                what: what.into(),
                value: v,
            });
        }
    }
    let vlm = FastVlm::new(mesh)?;
    let fit = PolarFit::from_vlm_fast(
        &vlm,
        s.alpha_fit.0.to_radians(),
        s.alpha_fit.1.to_radians(),
        s.cd_par,
    )?;
    let mut rows = Vec::with_capacity(count);
    for i in 0..count {
        let alpha_deg = s.alpha_start + i as f64 * s.alpha_step;
        let sol = vlm.analyse(alpha_deg.to_radians())?;
        let cl_fit = fit.cl(alpha_deg.to_radians());
        let cd_fit = fit.cd(cl_fit);
        let cd_vlm = sol.cdi + s.cd_par;
        rows.push(SweepRow {
            alpha_deg,
            cl_vlm: sol.cl,
            cd_vlm,
            cl_fit,
            cd_fit,
            cl_rel_err: (cl_fit - sol.cl) / sol.cl.abs(),
            cd_rel_err: (cd_fit - cd_vlm) / cd_vlm.abs(),
        });
    }
    Ok(Sweep {
        settings: s.clone(),
        fit,
        rows,
    })
}

impl Sweep {
    /// The row with the largest `|CL error|` among the rows with `|CL_vlm| ≥ min_cl`
    /// (relative errors are meaningless near CL = 0); `None` when no row qualifies.
    pub fn max_cl_error(&self, min_cl: f64) -> Option<SweepRow> {
        self.max_by(min_cl, |r| r.cl_rel_err)
    }

    /// The row with the largest `|CD error|` among the rows with `|CL_vlm| ≥ min_cl`.
    pub fn max_cd_error(&self, min_cl: f64) -> Option<SweepRow> {
        self.max_by(min_cl, |r| r.cd_rel_err)
    }

    fn max_by(&self, min_cl: f64, f: impl Fn(&SweepRow) -> f64) -> Option<SweepRow> {
        self.rows
            .iter()
            .filter(|r| r.cl_vlm.abs() >= min_cl)
            .max_by(|a, b| f(a).abs().total_cmp(&f(b).abs()))
            .copied()
    }

    /// A few lines for a terminal: the fitted polar and the largest relative
    /// errors of the fit over the rows with |CL| ≥ 0.1 (near CL = 0 a relative
    /// error of CL means nothing).
    pub fn summary(&self, wing: &str) -> String {
        let f = &self.fit;
        let mut s = format!(
            "wing {wing}: fit at {} and {} deg: CL_alpha = {:.6} /rad, CL0 = {:.6}, k = {:.6}, CD0_vlm = {:.4e}, CD_par = {}\n",
            self.settings.alpha_fit.0, self.settings.alpha_fit.1, f.cl_alpha, f.cl0, f.k, f.cd0_vlm, f.cd_par
        );
        for (what, row) in [
            ("CL", self.max_cl_error(0.1)),
            ("CD", self.max_cd_error(0.1)),
        ] {
            if let Some(r) = row {
                let e = if what == "CL" {
                    r.cl_rel_err
                } else {
                    r.cd_rel_err
                };
                let _ = writeln!(
                    s,
                    "largest {what} error (|CL| >= 0.1): {:+.3} % at {} deg",
                    100.0 * e,
                    r.alpha_deg
                );
            }
        }
        s
    }

    /// The rows as CSV with a header line.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("alpha_deg,cl_vlm,cd_vlm,cl_fit,cd_fit,cl_rel_err,cd_rel_err\n");
        for r in &self.rows {
            let _ = writeln!(
                s,
                "{},{:.10e},{:.10e},{:.10e},{:.10e},{:.6e},{:.6e}",
                r.alpha_deg, r.cl_vlm, r.cd_vlm, r.cl_fit, r.cd_fit, r.cl_rel_err, r.cd_rel_err
            );
        }
        s
    }

    /// Writes [`Sweep::to_csv`] to a file.
    pub fn write_csv(&self, path: &std::path::Path) -> std::io::Result<()> {
        std::fs::write(path, self.to_csv())
    }

    /// Three panels side by side: the lift curve CL(α), the polar CD(CL) and the relative
    /// errors (%) against α; VLM solid red with dots, fit dashed blue.
    pub fn svg(&self) -> String {
        let rows = &self.rows;
        let pick = |f: &dyn Fn(&SweepRow) -> (f64, f64)| rows.iter().map(f).collect::<Vec<_>>();
        let (pw, ph, pad) = (360.0, 300.0, 50.0);
        let mut s = format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{ph}\" viewBox=\"0 0 {w} {ph}\">\n\
             <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
            w = 3.0 * pw
        );
        let vlm = "stroke=\"#c00\" stroke-width=\"1.5\"";
        let fit = "stroke=\"#06c\" stroke-width=\"1.5\" stroke-dasharray=\"6,4\"";
        let cd_err = "stroke=\"#090\" stroke-width=\"1.5\"";
        panel(
            &mut s,
            (0.0, pw, ph, pad),
            "lift curve: CL vs alpha (deg)",
            &[
                (pick(&|r| (r.alpha_deg, r.cl_vlm)), vlm, true),
                (pick(&|r| (r.alpha_deg, r.cl_fit)), fit, false),
            ],
        );
        panel(
            &mut s,
            (pw, pw, ph, pad),
            "polar: CD vs CL",
            &[
                (pick(&|r| (r.cl_vlm, r.cd_vlm)), vlm, true),
                (pick(&|r| (r.cl_fit, r.cd_fit)), fit, false),
            ],
        );
        // Relative errors in %, where |CL_vlm| ≥ 0.05 (near CL = 0 they are meaningless).
        let err = |f: &dyn Fn(&SweepRow) -> f64| {
            rows.iter()
                .filter(|r| r.cl_vlm.abs() >= 0.05)
                .map(|r| (r.alpha_deg, 100.0 * f(r)))
                .collect::<Vec<_>>()
        };
        panel(
            &mut s,
            (2.0 * pw, pw, ph, pad),
            "rel. error (%) vs alpha: CL red, CD green",
            &[
                (err(&|r| r.cl_rel_err), vlm, true),
                (err(&|r| r.cd_rel_err), cd_err, true),
            ],
        );
        s.push_str("</svg>\n");
        s
    }

    /// Writes [`Sweep::svg`] to a file.
    pub fn write_svg(&self, path: &std::path::Path) -> std::io::Result<()> {
        std::fs::write(path, self.svg())
    }
}

type Series<'a> = (Vec<(f64, f64)>, &'a str, bool);

/// One framed plot at horizontal offset `x0`, with the data ranges written at the axis ends.
fn panel(s: &mut String, (x0, w, h, pad): (f64, f64, f64, f64), title: &str, series: &[Series]) {
    let all = series.iter().flat_map(|(p, _, _)| p.iter());
    let (mut xmin, mut xmax, mut ymin, mut ymax) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in all.filter(|p| p.0.is_finite() && p.1.is_finite()) {
        (xmin, xmax, ymin, ymax) = (xmin.min(x), xmax.max(x), ymin.min(y), ymax.max(y));
    }
    if !(xmin < xmax) {
        (xmin, xmax) = (xmin.min(0.0) - 1.0, xmax.max(0.0) + 1.0);
    }
    if !(ymin < ymax) {
        (ymin, ymax) = (ymin.min(0.0) - 1.0, ymax.max(0.0) + 1.0);
    }
    let map = |(x, y): (f64, f64)| {
        (
            x0 + pad + (x - xmin) / (xmax - xmin) * (w - 1.5 * pad),
            h - pad - (y - ymin) / (ymax - ymin) * (h - 2.0 * pad),
        )
    };
    let frame = [map((xmin, ymax)), map((xmin, ymin)), map((xmax, ymin))];
    *s += &polyline(&frame, "stroke=\"black\"");
    for (pts, style, dots) in series {
        let p: Vec<_> = pts.iter().map(|p| map(*p)).collect();
        *s += &polyline(&p, style);
        if *dots {
            for (x, y) in &p {
                let _ = writeln!(
                    s,
                    "<circle cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"2\" fill=\"#333\"/>"
                );
            }
        }
    }
    let text = |s: &mut String, (x, y): (f64, f64), anchor: &str, t: &str| {
        let _ = writeln!(
            s,
            "<text x=\"{x:.1}\" y=\"{y:.1}\" text-anchor=\"{anchor}\" font-family=\"sans-serif\" font-size=\"11\">{t}</text>"
        );
    };
    let (l, b) = map((xmin, ymin));
    let (r, t) = map((xmax, ymax));
    text(s, (x0 + w / 2.0, 18.0), "middle", title);
    text(s, (l, b + 15.0), "start", &format!("{xmin:.4}"));
    text(s, (r, b + 15.0), "end", &format!("{xmax:.4}"));
    text(s, (l - 4.0, b), "end", &format!("{ymin:.4}"));
    text(s, (l - 4.0, t + 4.0), "end", &format!("{ymax:.4}"));
}
