//! Small SVG drawings of a wing (no plotting crate: two fixed layouts do not need one, and
//! `report/` owns the project's plotting crate). Functions return the SVG text; callers
//! write files.
//!
//! - [`planform_svg`]: the full-span mesh (starboard mesh and its mirror), the outline and the
//!   quarter-chord line, seen from above (x downstream drawn downwards).
//! - [`lift_distribution_svg`]: the spanwise `cl·c` of a solution against the elliptic
//!   distribution of the same CL, `cl·c = (4 CL S / π b) sqrt(1 − (2y/b)²)`.

use std::fmt::Write;

use num_dual::DualNum;

use super::mesh::Mesh;
use super::vlm::VlmSolution;

const W: f64 = 800.0;
const PAD: f64 = 40.0;

/// An unfilled SVG `<polyline>` through `pts` with the given style attributes.
pub(super) fn polyline(pts: &[(f64, f64)], style: &str) -> String {
    let mut s = String::from("<polyline fill=\"none\" ");
    s.push_str(style);
    s.push_str(" points=\"");
    for (x, y) in pts {
        let _ = write!(s, "{x:.2},{y:.2} ");
    }
    s.push_str("\"/>\n");
    s
}

/// The planform seen from above: panel edges (thin), outline (thick), quarter-chord line
/// (dashed), both halves.
pub fn planform_svg<D: DualNum<Primitive = f64> + Copy>(mesh: &Mesh<D>) -> String {
    let (ns, nc) = (mesh.n_span(), mesh.n_chord());
    let p = |j: usize, k: usize| {
        let v = mesh.point(j, k);
        (v[1].re(), v[0].re())
    };
    let half = mesh.y(ns).re();
    let (mut xmin, mut xmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for j in 0..=ns {
        for k in 0..=nc {
            xmin = xmin.min(p(j, k).1);
            xmax = xmax.max(p(j, k).1);
        }
    }
    let scale = (W - 2.0 * PAD) / (2.0 * half);
    let h = (xmax - xmin) * scale + 2.0 * PAD;
    let map =
        |(y, x): (f64, f64), side: f64| (W / 2.0 + side * y * scale, PAD + (x - xmin) * scale);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{W}\" height=\"{h:.1}\" viewBox=\"0 0 {W} {h:.1}\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    );
    for side in [1.0, -1.0] {
        let thin = "stroke=\"#999\" stroke-width=\"0.5\"";
        for k in 0..=nc {
            let pts: Vec<_> = (0..=ns).map(|j| map(p(j, k), side)).collect();
            s += &polyline(&pts, thin);
        }
        for j in 0..=ns {
            let pts: Vec<_> = (0..=nc).map(|k| map(p(j, k), side)).collect();
            s += &polyline(&pts, thin);
        }
        let mut outline: Vec<_> = (0..=ns).map(|j| map(p(j, 0), side)).collect();
        outline.extend((0..=ns).rev().map(|j| map(p(j, nc), side)));
        s += &polyline(&outline, "stroke=\"black\" stroke-width=\"1.5\"");
        let qc: Vec<_> = (0..=ns)
            .map(|j| {
                let v = mesh.chord_point(j, 0.25);
                map((v[1].re(), v[0].re()), side)
            })
            .collect();
        s += &polyline(
            &qc,
            "stroke=\"#c00\" stroke-width=\"1\" stroke-dasharray=\"6,4\"",
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"{PAD}\" y=\"{:.1}\" font-family=\"sans-serif\" font-size=\"12\">b = {:.3} m, S = {:.4} m², \
         AR = {:.3}; dashed: quarter-chord line</text>",
        h - 10.0,
        2.0 * half,
        mesh.area().re(),
        mesh.aspect_ratio().re()
    );
    s.push_str("</svg>\n");
    s
}

/// Spanwise lift distribution `cl·c(y)` (strip values, starboard half) against the elliptic
/// distribution with the same CL, span `b` and area `S`.
pub fn lift_distribution_svg<D: DualNum<Primitive = f64> + Copy>(
    sol: &VlmSolution<D>,
    span: D,
    area: D,
) -> String {
    let (b, s_ref, cl) = (span.re(), area.re(), sol.cl.re());
    let c0 = 4.0 * cl * s_ref / (std::f64::consts::PI * b);
    let vlm: Vec<(f64, f64)> = sol
        .strips
        .iter()
        .map(|st| (st.y.re(), st.cl_c.re()))
        .collect();
    let ell: Vec<(f64, f64)> = (0..=100)
        .map(|i| {
            let eta = (std::f64::consts::FRAC_PI_2 * i as f64 / 100.0).sin();
            (eta * b / 2.0, c0 * (1.0 - eta * eta).max(0.0).sqrt())
        })
        .collect();
    let hgt = 400.0;
    let vmax = vlm
        .iter()
        .chain(&ell)
        .fold(0.0f64, |m, p| m.max(p.1.abs()))
        .max(1e-12);
    let vmin = vlm.iter().chain(&ell).fold(0.0f64, |m, p| m.min(p.1));
    let map = |(y, v): (f64, f64)| {
        (
            PAD + y / (b / 2.0) * (W - 2.0 * PAD),
            hgt - PAD - (v - vmin) / (vmax - vmin) * (hgt - 2.0 * PAD),
        )
    };
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{W}\" height=\"{hgt}\" viewBox=\"0 0 {W} {hgt}\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    );
    let axes = [map((0.0, vmin)), map((b / 2.0, vmin))];
    s += &polyline(&axes, "stroke=\"black\"");
    s += &polyline(&[map((0.0, vmin)), map((0.0, vmax))], "stroke=\"black\"");
    s += &polyline(
        &ell.iter().map(|p| map(*p)).collect::<Vec<_>>(),
        "stroke=\"#06c\" stroke-dasharray=\"6,4\"",
    );
    s += &polyline(
        &vlm.iter().map(|p| map(*p)).collect::<Vec<_>>(),
        "stroke=\"#c00\" stroke-width=\"1.5\"",
    );
    for p in &vlm {
        let (x, y) = map(*p);
        let _ = writeln!(
            s,
            "<circle cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"2\" fill=\"#c00\"/>"
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"{PAD}\" y=\"20\" font-family=\"sans-serif\" font-size=\"12\">cl·c (m) vs y (m), 0 to {:.2}: \
         VLM (solid, CL = {cl:.4}, alpha = {:.2} deg) and elliptic of the same CL (dashed); max {vmax:.4}</text>",
        b / 2.0,
        sol.alpha.re().to_degrees()
    );
    s.push_str("</svg>\n");
    s
}
