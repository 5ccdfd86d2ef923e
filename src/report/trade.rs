//! The plots of a design study (`mdl trade`): the objective against one
//! swept input, one line per combination of the others; the Pareto front of
//! two columns over every case.

use plotters::prelude::*;

const COLOURS: [RGBColor; 6] = [
    BLUE,
    RED,
    RGBColor(0, 140, 0),
    RGBColor(200, 120, 0),
    RGBColor(140, 0, 160),
    RGBColor(0, 150, 150),
];

/// The smallest and largest finite values of `v`, padded by 5 %.
fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1.0)
    };
    (lo - pad, hi + pad)
}

/// The objective against `input`: each group (its label, its points sorted
/// by x) a line with dots, the labels in a legend.
pub fn objective_plot(input: &str, groups: &[(String, Vec<(f64, f64)>)]) -> String {
    let mut svg = String::new();
    {
        let legend_h = 16 * groups.len().min(12) as u32;
        let root = SVGBackend::with_string(&mut svg, (720, 460 + legend_h)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let _ = draw_objective(&root, input, groups);
        let _ = root.present();
    }
    svg
}

fn draw_objective<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    input: &str,
    groups: &[(String, Vec<(f64, f64)>)],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (x0, x1) = range(groups.iter().flat_map(|g| g.1.iter().map(|p| p.0)));
    let (y0, y1) = range(groups.iter().flat_map(|g| g.1.iter().map(|p| p.1)));
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .caption(format!("objective against {input}"), ("sans-serif", 18))
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(input)
        .y_desc("objective")
        .draw()?;
    for (i, (label, pts)) in groups.iter().enumerate() {
        let c = COLOURS[i % COLOURS.len()];
        let s = chart.draw_series(LineSeries::new(pts.iter().copied(), &c))?;
        if i < 12 && !label.is_empty() {
            s.label(label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], c));
        }
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, c.filled())))?;
    }
    if groups.iter().any(|g| !g.0.is_empty()) {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
    }
    Ok(())
}

/// Every case as a grey dot and the non-dominated ones joined in red.
pub fn pareto_plot(x: &str, y: &str, all: &[(f64, f64)], front: &[(f64, f64)]) -> String {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (720, 460)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let _ = draw_pareto(&root, x, y, all, front);
        let _ = root.present();
    }
    svg
}

fn draw_pareto<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    x: &str,
    y: &str,
    all: &[(f64, f64)],
    front: &[(f64, f64)],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (x0, x1) = range(all.iter().map(|p| p.0));
    let (y0, y1) = range(all.iter().map(|p| p.1));
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .caption(
            format!("Pareto front of {x} and {y} (red)"),
            ("sans-serif", 18),
        )
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart.configure_mesh().x_desc(x).y_desc(y).draw()?;
    chart.draw_series(
        all.iter()
            .map(|&p| Circle::new(p, 3, RGBColor(150, 150, 150).filled())),
    )?;
    chart.draw_series(LineSeries::new(front.iter().copied(), &RED))?;
    chart.draw_series(front.iter().map(|&p| Circle::new(p, 4, RED.filled())))?;
    Ok(())
}
