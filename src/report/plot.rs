//! SVG plots with the `plotters` crate (SVG backend only, no fonts needed).

use crate::ir::DisplayUnit;
use crate::results::{PhaseHistory, Series};
use plotters::prelude::*;

/// One panel's curve as a person reads it: its caption with the unit
/// (`h [ft]`) and its values in that unit.
struct Shown {
    caption: String,
    values: Vec<f64>,
}

impl Shown {
    fn of(s: &Series) -> Shown {
        Shown {
            caption: format!("{} [{}]", s.name, s.display.unit),
            values: s.shown(),
        }
    }
}

/// The times of a phase in the unit declared for them, and the axis label.
fn time_axis(h: &PhaseHistory) -> (Vec<f64>, String) {
    (
        h.time.iter().map(|&t| h.time_display.show(t)).collect(),
        format!("time [{}]", h.time_display.unit),
    )
}

/// A grid of small plots: every state, control and algebraic variable of a
/// phase against time, each in the unit the model declared for it.
pub fn phase_plot(h: &PhaseHistory) -> String {
    let series: Vec<Shown> = h
        .states
        .iter()
        .chain(&h.controls)
        .chain(&h.algebraics)
        .map(Shown::of)
        .collect();
    let (x, xl) = time_axis(h);
    panel_grid(
        &format!("phase {}", h.name),
        22,
        series.len(),
        (360, 260),
        |i, area| {
            if let Some(s) = series.get(i) {
                let _ = draw_series(area, (&x, &xl), s, &[]);
            }
        },
    )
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

/// The states of a phase with its segment boundaries (grey vertical lines)
/// and, in the last panel, the error estimate of every segment (log10, at
/// the segment's middle).
pub fn mesh_plot(h: &PhaseHistory, mesh: &crate::results::PhaseError) -> String {
    let at = |tau: f64| h.time_display.show(h.t0 + 0.5 * (tau + 1.0) * h.duration);
    let bounds: Vec<f64> = mesh.segments.iter().skip(1).map(|s| at(s.tau[0])).collect();
    let mids: Vec<f64> = mesh
        .segments
        .iter()
        .map(|s| at(0.5 * (s.tau[0] + s.tau[1])))
        .collect();
    let errors = Shown {
        caption: "log10(segment error) [1]".into(),
        values: mesh.segments.iter().map(|s| s.error.log10()).collect(),
    };
    let states: Vec<Shown> = h.states.iter().map(Shown::of).collect();
    let (x, xl) = time_axis(h);
    let title = format!("phase {}: {} segments", h.name, mesh.segments.len());
    panel_grid(&title, 20, states.len() + 1, (360, 260), |i, area| {
        let _ = match states.get(i) {
            Some(s) => draw_series(area, (&x, &xl), s, &bounds),
            None => draw_series(area, (&mids, &xl), &errors, &bounds),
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

/// One curve against `x` (its values and axis label), with grey vertical
/// lines at `marks`.
fn draw_series<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    (x, x_label): (&[f64], &str),
    s: &Shown,
    marks: &[f64],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (x0, x1) = range(x);
    let (y0, y1) = range(&s.values);
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .x_label_area_size(28)
        .y_label_area_size(56)
        .caption(&s.caption, ("sans-serif", 15))
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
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

/// Simulated against collocated states of one phase, one panel per state,
/// in the units the model declared.
pub fn comparison_plot(p: &crate::results::PhaseSimulation) -> String {
    let title = format!("phase {}: simulation (line) vs collocation (dots)", p.phase);
    let x: Vec<f64> = p.time.iter().map(|&t| p.time_display.show(t)).collect();
    let xl = format!("time [{}]", p.time_display.unit);
    let si = DisplayUnit::default();
    panel_grid(&title, 20, p.state_names.len(), (360, 260), |i, area| {
        if i < p.state_names.len() {
            let d = p.displays.get(i).unwrap_or(&si);
            let show = |v: &[f64]| v.iter().map(|&y| d.show(y)).collect::<Vec<_>>();
            let _ = draw_pair(
                area,
                (&x, &xl),
                &format!("{} [{}]", p.state_names[i], d.unit),
                &show(&p.simulated[i]),
                &show(&p.collocated[i]),
            );
        }
    })
}

fn draw_pair<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    (x, x_label): (&[f64], &str),
    caption: &str,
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
        .caption(caption, ("sans-serif", 15))
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart.configure_mesh().x_desc(x_label).draw()?;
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

/// One curve of an overlay: a study's time history of the quantity.
pub struct Curve {
    /// The study's name.
    pub study: String,
    /// The times (SI) and the unit declared for them.
    pub time: Vec<f64>,
    pub time_display: DisplayUnit,
    pub series: Series,
}

/// One panel of an overlay: the quantity's name and one curve per study.
pub type Panel = (String, Vec<Curve>);

/// One panel per named quantity, each with one line per study (legend in the
/// caption, colours in the order of the studies), in the units the first
/// study declared.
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
    curves: &[Curve],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let Some(first) = curves.first() else {
        return Ok(());
    };
    // Every study's values in the first one's units, so they share the axes.
    let (yd, td) = (&first.series.display, &first.time_display);
    let lines: Vec<Vec<(f64, f64)>> = curves
        .iter()
        .map(|c| {
            c.time
                .iter()
                .zip(&c.series.values)
                .map(|(&t, &v)| (td.show(t), yd.show(v)))
                .collect()
        })
        .collect();
    let xs: Vec<f64> = lines.iter().flatten().map(|p| p.0).collect();
    let ys: Vec<f64> = lines.iter().flatten().map(|p| p.1).collect();
    let (x0, x1) = range(&xs);
    let (y0, y1) = range(&ys);
    let legend: Vec<String> = curves
        .iter()
        .enumerate()
        .map(|(i, c)| {
            format!(
                "{} ({})",
                c.study,
                ["blue", "red", "green", "orange"][i % 4]
            )
        })
        .collect();
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .x_label_area_size(28)
        .y_label_area_size(56)
        .caption(
            format!("{name} [{}]: {}", yd.unit, legend.join(", ")),
            ("sans-serif", 13),
        )
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(format!("time [{}]", td.unit))
        .draw()?;
    for (i, line) in lines.into_iter().enumerate() {
        let colour = STUDY_COLOURS[i % STUDY_COLOURS.len()];
        chart.draw_series(LineSeries::new(line, &colour))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texts(svg: &str) -> Vec<String> {
        svg.split("<text")
            .skip(1)
            .filter_map(|t| t.split_once('>').map(|(_, r)| r))
            .filter_map(|r| r.split_once("</text>").map(|(t, _)| t.trim().to_string()))
            .collect()
    }

    /// The overlay of a sequence shows every study's curve in the first
    /// study's units: h = 304.8 m to 365.76 m is 1000 ft to 1200 ft
    /// (ft = 0.3048 m exactly) over 0 to 120 s, 0 to 2 min; so the caption
    /// and the time axis name ft and min, and the tick labels lie in
    /// [950, 1250] (h) or [0, 2.1] (time), none near the SI values.
    #[test]
    fn overlay_is_in_the_first_studys_units() {
        let ft = DisplayUnit {
            unit: "ft".into(),
            scale: 0.3048,
            offset: 0.0,
        };
        let min = DisplayUnit {
            unit: "min".into(),
            scale: 60.0,
            offset: 0.0,
        };
        let curve = |study: &str, end: f64| Curve {
            study: study.into(),
            time: vec![0.0, 60.0, 120.0],
            time_display: min.clone(),
            series: Series {
                name: "h".into(),
                unit: "m".into(),
                display: ft.clone(),
                values: vec![304.8, 0.5 * (304.8 + end), end],
            },
        };
        let panels = vec![(
            "p.h".to_string(),
            vec![curve("one", 365.76), curve("two", 350.0)],
        )];
        let t = texts(&overlay_plot("sequence", &panels));
        assert!(
            t.iter().any(|x| x == "p.h [ft]: one (blue), two (red)"),
            "{t:?}"
        );
        assert!(t.iter().any(|x| x == "time [min]"), "{t:?}");
        let ticks: Vec<f64> = t.iter().filter_map(|x| x.parse().ok()).collect();
        assert!(!ticks.is_empty());
        assert!(
            ticks
                .iter()
                .all(|&v| (950.0..=1250.0).contains(&v) || (0.0..=2.1).contains(&v)),
            "{ticks:?}"
        );
    }
}
