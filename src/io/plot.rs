//! Data ⇒ SVG charts (plotters): panels of line series, scatter views, 3D paths.
//!
//! Only drawing lives here; which data goes into which figure is decided by the
//! modules that write reports.

use plotters::prelude::*;

/// A chart that could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("plot `{title}`: {message}")]
pub struct PlotError {
    pub title: String,
    pub message: String,
}

/// The colours of series, in order.
const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// One line of a panel.
#[derive(Clone, Debug)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

impl Series {
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series { name: name.into(), points }
    }
}

/// One chart of a figure.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Horizontal reference lines (label, y), drawn dashed in grey.
    pub levels: Vec<(String, f64)>,
    /// Draw points instead of lines.
    pub scatter: bool,
    /// Radius of the points of a scatter, pixels (default 1).
    pub point_size: u32,
    /// Same scale on both axes.
    pub equal_axes: bool,
    /// Closed outlines (label, corner points), drawn in black.
    pub outlines: Vec<(String, Vec<(f64, f64)>)>,
}

fn bounds(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let mut xs = (f64::INFINITY, f64::NEG_INFINITY);
    let mut ys = (f64::INFINITY, f64::NEG_INFINITY);
    let mut add = |x: f64, y: f64| {
        if x.is_finite() && y.is_finite() {
            xs = (xs.0.min(x), xs.1.max(x));
            ys = (ys.0.min(y), ys.1.max(y));
        }
    };
    for s in &panel.series {
        for &(x, y) in &s.points {
            add(x, y);
        }
    }
    for (_, outline) in &panel.outlines {
        for &(x, y) in outline {
            add(x, y);
        }
    }
    if xs.0 > xs.1 {
        xs = (0.0, 1.0);
    }
    for (_, y) in &panel.levels {
        if y.is_finite() {
            ys = (ys.0.min(*y), ys.1.max(*y));
        }
    }
    if ys.0 > ys.1 {
        ys = (0.0, 1.0);
    }
    let pad = |(a, b): (f64, f64)| {
        let span = (b - a).abs().max(1e-9);
        (a - 0.05 * span, b + 0.05 * span)
    };
    let (mut xs, mut ys) = (pad(xs), pad(ys));
    if panel.equal_axes {
        let half = 0.5 * (xs.1 - xs.0).max(ys.1 - ys.0);
        let (cx, cy) = (0.5 * (xs.0 + xs.1), 0.5 * (ys.0 + ys.1));
        xs = (cx - half, cx + half);
        ys = (cy - half, cy + half);
    }
    (xs, ys)
}

/// A figure of panels on a grid of `columns`, as SVG text.
pub fn panels_svg(title: &str, panels: &[Panel], columns: usize) -> Result<String, PlotError> {
    let fail = |e: &dyn std::fmt::Display| PlotError { title: title.to_string(), message: e.to_string() };
    let columns = columns.max(1);
    let rows = panels.len().div_ceil(columns).max(1);
    let size = (520 * columns as u32, 360 * rows as u32 + 40);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&e))?;
        let root = root.titled(title, ("sans-serif", 22)).map_err(|e| fail(&e))?;
        let areas = root.split_evenly((rows, columns));
        for (panel, area) in panels.iter().zip(areas.iter()) {
            draw_panel(panel, area).map_err(|e| fail(&e))?;
        }
        root.present().map_err(|e| fail(&e))?;
    }
    Ok(svg)
}

fn draw_panel<DB: DrawingBackend>(panel: &Panel, area: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let ((x0, x1), (y0, y1)) = bounds(panel);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(|e| e.to_string())?;
    for (i, s) in panel.series.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let points = s.points.iter().copied().filter(|(x, y)| x.is_finite() && y.is_finite());
        let drawn = if panel.scatter {
            chart
                .draw_series(points.map(|p| Circle::new(p, panel.point_size.max(1), color.mix(0.6).filled())))
                .map_err(|e| e.to_string())?
        } else {
            chart.draw_series(LineSeries::new(points, color.stroke_width(2))).map_err(|e| e.to_string())?
        };
        drawn
            .label(s.name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
    }
    for (label, outline) in &panel.outlines {
        let mut closed = outline.clone();
        if let Some(first) = outline.first() {
            closed.push(*first);
        }
        chart
            .draw_series(LineSeries::new(closed, BLACK.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label(label.as_str())
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.stroke_width(2)));
    }
    for (label, y) in &panel.levels {
        let grey = RGBColor(90, 90, 90);
        let dashes = (0..40).map(|k| {
            let a = x0 + (x1 - x0) * (k as f64 / 40.0);
            let b = x0 + (x1 - x0) * ((k as f64 + 0.5) / 40.0);
            PathElement::new(vec![(a, *y), (b, *y)], grey.stroke_width(1))
        });
        chart
            .draw_series(dashes)
            .map_err(|e| e.to_string())?
            .label(label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], grey.stroke_width(1)));
    }
    if panel.series.len() + panel.levels.len() + panel.outlines.len() > 1 {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// A 3D figure of polylines (name, points), as SVG text.
pub fn paths_3d_svg(title: &str, paths: &[(String, Vec<[f64; 3]>)]) -> Result<String, PlotError> {
    let fail = |e: &dyn std::fmt::Display| PlotError { title: title.to_string(), message: e.to_string() };
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for (_, points) in paths {
        for p in points {
            for i in 0..3 {
                if p[i].is_finite() {
                    lo[i] = lo[i].min(p[i]);
                    hi[i] = hi[i].max(p[i]);
                }
            }
        }
    }
    for i in 0..3 {
        if lo[i] > hi[i] {
            (lo[i], hi[i]) = (0.0, 1.0);
        }
        let pad = 0.05 * (hi[i] - lo[i]).max(1e-9);
        lo[i] -= pad;
        hi[i] += pad;
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 720)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(20)
            .build_cartesian_3d(lo[0]..hi[0], lo[2]..hi[2], lo[1]..hi[1])
            .map_err(|e| fail(&e))?;
        chart.with_projection(|mut p| {
            p.yaw = 0.6;
            p.pitch = 0.35;
            p.scale = 0.8;
            p.into_matrix()
        });
        chart.configure_axes().x_labels(6).y_labels(6).z_labels(6).draw().map_err(|e| fail(&e))?;
        for (i, (name, points)) in paths.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            // plotters' 3D axes are (x, y up, z): we draw (x, z, y) so that z is up
            let line = points.iter().filter(|p| p.iter().all(|v| v.is_finite())).map(|p| (p[0], p[2], p[1]));
            chart
                .draw_series(LineSeries::new(line, color.stroke_width(2)))
                .map_err(|e| fail(&e))?
                .label(name.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| fail(&e))?;
        root.present().map_err(|e| fail(&e))?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panel_figure_is_svg_with_its_titles_and_labels() {
        let panel = Panel {
            title: "error".into(),
            x_label: "step".into(),
            y_label: "m".into(),
            series: vec![Series::new("|e|", vec![(0.0, 1.0), (1.0, 0.5), (2.0, f64::NAN)])],
            levels: vec![("limit".into(), 0.02)],
            ..Panel::default()
        };
        let svg = panels_svg("Figure", &[panel.clone(), panel], 2).unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..40]);
        for text in ["Figure", "error", "step", "|e|", "limit"] {
            assert!(svg.contains(text), "missing `{text}`");
        }
    }

    #[test]
    fn an_empty_figure_still_draws() {
        let svg = panels_svg("nothing", &[Panel::default()], 1).unwrap();
        assert!(svg.contains("nothing"));
        let svg = paths_3d_svg("no paths", &[]).unwrap();
        assert!(svg.contains("no paths"));
    }
}
