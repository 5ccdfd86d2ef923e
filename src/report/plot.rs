//! SVG plots with the `plotters` crate (SVG backend only, no fonts needed).

use crate::results::{PhaseHistory, Series};
use plotters::prelude::*;

/// A grid of small plots: every state, control and algebraic variable of a
/// phase against time.
pub fn phase_plot(h: &PhaseHistory) -> String {
    let series: Vec<&Series> = h
        .states
        .iter()
        .chain(&h.controls)
        .chain(&h.algebraics)
        .collect();
    grid_plot(&format!("phase {}", h.name), &h.time, &series)
}

/// An SVG of `n` panels (up to 3 columns) of `size` pixels under a title;
/// `draw(i, area)` draws panel `i`.
fn panel_grid(
    title: &str,
    title_size: u32,
    n: usize,
    size: (u32, u32),
    mut draw: impl FnMut(usize, &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>),
) -> String {
    let n = n.max(1);
    let cols = n.min(3);
    let rows = n.div_ceil(cols);
    let (w, h) = (size.0 * cols as u32, size.1 * rows as u32 + 40);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let root = root
            .titled(title, ("sans-serif", title_size))
            .unwrap_or_else(|_| root.clone());
        for (i, area) in root.split_evenly((rows, cols)).iter().enumerate() {
            draw(i, area);
        }
        let _ = root.present();
    }
    svg
}

/// Plots each series against `x` in its own panel (up to 3 columns).
pub fn grid_plot(title: &str, x: &[f64], series: &[&Series]) -> String {
    panel_grid(title, 22, series.len(), (360, 260), |i, area| {
        if let Some(s) = series.get(i) {
            let _ = draw_series(area, x, s, &[]);
        }
    })
}

/// The states of a phase with its segment boundaries (grey vertical lines)
/// and, in the last panel, the error estimate of every segment (log10, at
/// the segment's middle).
pub fn mesh_plot(h: &PhaseHistory, mesh: &crate::results::PhaseError) -> String {
    let at = |tau: f64| h.t0 + 0.5 * (tau + 1.0) * h.duration;
    let bounds: Vec<f64> = mesh.segments.iter().skip(1).map(|s| at(s.tau[0])).collect();
    let mids: Vec<f64> = mesh
        .segments
        .iter()
        .map(|s| at(0.5 * (s.tau[0] + s.tau[1])))
        .collect();
    let errors = Series {
        name: "log10(segment error)".into(),
        unit: "1".into(),
        values: mesh.segments.iter().map(|s| s.error.log10()).collect(),
    };
    let n = h.states.len();
    let title = format!("phase {}: {} segments", h.name, mesh.segments.len());
    panel_grid(&title, 20, n + 1, (360, 260), |i, area| {
        let _ = match h.states.get(i) {
            Some(s) => draw_series(area, &h.time, s, &bounds),
            None => draw_series(area, &mids, &errors, &bounds),
        };
    })
}

fn range(v: &[f64]) -> (f64, f64) {
    let lo = v
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(f64::INFINITY, f64::min);
    let hi = v
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1.0)
    };
    (lo - pad, hi + pad)
}

/// One series against `x`, with grey vertical lines at `marks`.
fn draw_series<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    x: &[f64],
    s: &Series,
    marks: &[f64],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (x0, x1) = range(x);
    let (y0, y1) = range(&s.values);
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .x_label_area_size(28)
        .y_label_area_size(56)
        .caption(format!("{} [{}]", s.name, s.unit), ("sans-serif", 15))
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc("time [s]")
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    chart.draw_series(
        marks
            .iter()
            .map(|&t| PathElement::new(vec![(t, y0), (t, y1)], BLACK.mix(0.25))),
    )?;
    let pts: Vec<(f64, f64)> = x.iter().copied().zip(s.values.iter().copied()).collect();
    chart.draw_series(LineSeries::new(pts.clone(), &BLUE))?;
    chart.draw_series(pts.iter().map(|&p| Circle::new(p, 2, BLUE.filled())))?;
    Ok(())
}

/// Simulated against collocated states of one phase, one panel per state.
pub fn comparison_plot(p: &crate::results::PhaseSimulation) -> String {
    let title = format!("phase {}: simulation (line) vs collocation (dots)", p.phase);
    panel_grid(&title, 20, p.state_names.len(), (360, 260), |i, area| {
        if i < p.state_names.len() {
            let _ = draw_pair(
                area,
                &p.time,
                &p.state_names[i],
                &p.simulated[i],
                &p.collocated[i],
            );
        }
    })
}

fn draw_pair<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    x: &[f64],
    name: &str,
    sim: &[f64],
    col: &[f64],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (x0, x1) = range(x);
    let all: Vec<f64> = sim.iter().chain(col).copied().collect();
    let (y0, y1) = range(&all);
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .x_label_area_size(28)
        .y_label_area_size(56)
        .caption(name, ("sans-serif", 15))
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart.configure_mesh().x_desc("time [s]").draw()?;
    chart.draw_series(LineSeries::new(
        x.iter().copied().zip(sim.iter().copied()),
        &RED,
    ))?;
    chart.draw_series(
        x.iter()
            .zip(col)
            .map(|(&a, &b)| Circle::new((a, b), 2, BLUE.filled())),
    )?;
    Ok(())
}

/// One curve of an overlay: the study's name, the times and the series.
pub type Curve = (String, Vec<f64>, Series);

/// One panel of an overlay: the quantity's name and one curve per study.
pub type Panel = (String, Vec<Curve>);

/// One panel per named quantity, each with one line per study (legend in the
/// caption, colours in the order of the studies).
pub fn overlay_plot(title: &str, panels: &[Panel]) -> String {
    panel_grid(title, 22, panels.len(), (380, 270), |i, area| {
        if let Some((name, curves)) = panels.get(i) {
            let _ = draw_overlay(area, name, curves);
        }
    })
}

const STUDY_COLOURS: [RGBColor; 4] = [BLUE, RED, RGBColor(0, 140, 0), RGBColor(200, 120, 0)];

fn draw_overlay<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    name: &str,
    curves: &[(String, Vec<f64>, Series)],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let xs: Vec<f64> = curves.iter().flat_map(|c| c.1.iter().copied()).collect();
    let ys: Vec<f64> = curves
        .iter()
        .flat_map(|c| c.2.values.iter().copied())
        .collect();
    let (x0, x1) = range(&xs);
    let (y0, y1) = range(&ys);
    let legend: Vec<String> = curves
        .iter()
        .enumerate()
        .map(|(i, c)| format!("{} ({})", c.0, ["blue", "red", "green", "orange"][i % 4]))
        .collect();
    let unit = curves.first().map_or("", |c| c.2.unit.as_str());
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .x_label_area_size(28)
        .y_label_area_size(56)
        .caption(
            format!("{name} [{unit}]: {}", legend.join(", ")),
            ("sans-serif", 13),
        )
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart.configure_mesh().x_desc("time [s]").draw()?;
    for (i, c) in curves.iter().enumerate() {
        let colour = STUDY_COLOURS[i % STUDY_COLOURS.len()];
        chart.draw_series(LineSeries::new(
            c.1.iter().copied().zip(c.2.values.iter().copied()),
            &colour,
        ))?;
    }
    Ok(())
}
