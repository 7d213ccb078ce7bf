//! SVG figures (plotters, SVG backend: no fonts or system libraries needed).

use plotters::prelude::*;
use std::path::Path;

/// One named series of (x, y) points.
pub struct Series {
    /// Legend label.
    pub label: String,
    /// The points.
    pub points: Vec<(f64, f64)>,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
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

/// A line plot with a legend, written to `path` (SVG) atomically.
pub fn line_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Result<(), String> {
    render_atomic(path, (900, 560), |root| {
        let (x0, x1) = range(series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
        let (y0, y1) = range(series.iter().flat_map(|s| s.points.iter().map(|p| p.1)));
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 22))
            .margin(16)
            .x_label_area_size(46)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .draw()
            .map_err(|e| e.to_string())?;
        for (k, s) in series.iter().enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            chart
                .draw_series(LineSeries::new(
                    s.points.iter().copied(),
                    color.stroke_width(2),
                ))
                .map_err(|e| e.to_string())?
                .label(s.label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| e.to_string())?;
        Ok(())
    })
}

/// Renders in memory, then writes the file atomically (`output::write_atomic`), so a killed run
/// never leaves a truncated figure.
fn render_atomic(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, plotters::coord::Shift>) -> Result<(), String>,
) -> Result<(), String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        draw(&root)?;
        root.present().map_err(|e| e.to_string())?;
    }
    crate::output::write_atomic(path, svg.as_bytes())
}

/// The colour of series `k`.
pub fn color(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

/// One panel of a multi-panel figure: labelled series drawn as points or lines, on equal
/// (geometry) or free (time series, objective spaces) axes.
pub struct Panel {
    /// Panel title.
    pub title: String,
    /// Axis labels.
    pub x_label: String,
    /// Axis labels.
    pub y_label: String,
    /// The point series.
    pub series: Vec<Series>,
    /// Same scale on both axes (geometry), or independent ranges (objective spaces).
    pub equal_axes: bool,
    /// Draw lines through the points instead of markers.
    pub lines: bool,
}

fn equalise((x0, x1): (f64, f64), (y0, y1): (f64, f64)) -> ((f64, f64), (f64, f64)) {
    let half = 0.5 * (x1 - x0).max(y1 - y0);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    ((cx - half, cx + half), (cy - half, cy + half))
}

/// Panels side by side in one SVG (`columns` per row), each with a legend.
pub fn panels(path: &Path, title: &str, panels: &[Panel], columns: usize) -> Result<(), String> {
    let columns = columns.max(1);
    let rows = panels.len().div_ceil(columns).max(1);
    let size = (460 * columns as u32, 440 * rows as u32 + 40);
    render_atomic(path, size, |root| {
        let root = root
            .titled(title, ("sans-serif", 22))
            .map_err(|e| e.to_string())?;
        let areas = root.split_evenly((rows, columns));
        for (panel, area) in panels.iter().zip(&areas) {
            let mut xr = range(
                panel
                    .series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|p| p.0)),
            );
            let mut yr = range(
                panel
                    .series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|p| p.1)),
            );
            if panel.equal_axes {
                (xr, yr) = equalise(xr, yr);
            }
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, ("sans-serif", 16))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(56)
                .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_desc(panel.x_label.as_str())
                .y_desc(panel.y_label.as_str())
                .draw()
                .map_err(|e| e.to_string())?;
            for (k, s) in panel.series.iter().enumerate() {
                let c = color(k);
                if panel.lines {
                    chart
                        .draw_series(LineSeries::new(s.points.iter().copied(), c.stroke_width(1)))
                        .map_err(|e| e.to_string())?
                        .label(s.label.clone())
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                        });
                } else {
                    let radius = if s.points.len() > 2000 { 1 } else { 4 };
                    chart
                        .draw_series(
                            s.points
                                .iter()
                                .map(|&p| Circle::new(p, radius, c.mix(0.6).filled())),
                        )
                        .map_err(|e| e.to_string())?
                        .label(s.label.clone())
                        .legend(move |(x, y)| Circle::new((x + 8, y), 4, c.filled()));
                }
            }
            if panel.series.len() > 1 || !panel.series.iter().all(|s| s.label.is_empty()) {
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .draw()
                    .map_err(|e| e.to_string())?;
            }
        }
        Ok(())
    })
}

/// A grouped bar chart: one group per category, one bar per series in each group.
pub fn bar_chart(
    path: &Path,
    title: &str,
    y_label: &str,
    categories: &[String],
    series: &[(String, Vec<f64>)],
) -> Result<(), String> {
    render_atomic(path, (900, 560), |root| {
        let ymax = series
            .iter()
            .flat_map(|s| s.1.iter().copied())
            .fold(0.0_f64, f64::max)
            .max(1e-12)
            * 1.15;
        let ymin = series
            .iter()
            .flat_map(|s| s.1.iter().copied())
            .fold(0.0_f64, f64::min)
            * 1.15;
        let groups = categories.len() as f64;
        let cats = categories.to_vec();
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 22))
            .margin(16)
            .x_label_area_size(46)
            .y_label_area_size(70)
            .build_cartesian_2d(-0.5..groups - 0.5, ymin..ymax)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(categories.len())
            .x_label_formatter(&|x: &f64| {
                let i = x.round();
                if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < cats.len() {
                    cats[i as usize].clone()
                } else {
                    String::new()
                }
            })
            .y_desc(y_label)
            .draw()
            .map_err(|e| e.to_string())?;
        let width = 0.8 / series.len().max(1) as f64;
        for (k, (label, values)) in series.iter().enumerate() {
            let c = color(k);
            chart
                .draw_series(values.iter().enumerate().map(|(g, &v)| {
                    let x0 = g as f64 - 0.4 + k as f64 * width;
                    Rectangle::new([(x0, 0.0), (x0 + width * 0.92, v)], c.filled())
                }))
                .map_err(|e| e.to_string())?
                .label(label.clone())
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], c.filled()));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| e.to_string())?;
        Ok(())
    })
}

/// One occupancy-image panel: filled cells of a regular grid, merged into row runs so a
/// 1 mm image of a large workspace stays a small SVG.
pub struct GridPanel {
    /// Panel title.
    pub title: String,
    /// Axis labels.
    pub x_label: String,
    /// Axis labels.
    pub y_label: String,
    /// Coordinates of cell column 0 / row 0's lower corner.
    pub origin: (f64, f64),
    /// Cell width and height.
    pub cell: (f64, f64),
    /// Same scale on both axes (geometry) or each axis fitted to the grid (parameter maps).
    pub equal_axes: bool,
    /// Columns.
    pub width: usize,
    /// Row-major cell categories (`None` = empty), `cells[row * width + col]`.
    pub cells: Vec<Option<usize>>,
    /// Legend label per category.
    pub legend: Vec<String>,
}

/// Grid panels side by side in one SVG, equal axes.
pub fn grid_panels(
    path: &Path,
    title: &str,
    panels: &[GridPanel],
    columns: usize,
) -> Result<(), String> {
    let columns = columns.max(1);
    let rows = panels.len().div_ceil(columns).max(1);
    let size = (460 * columns as u32, 440 * rows as u32 + 40);
    render_atomic(path, size, |root| {
        let root = root
            .titled(title, ("sans-serif", 22))
            .map_err(|e| e.to_string())?;
        let areas = root.split_evenly((rows, columns));
        for (panel, area) in panels.iter().zip(&areas) {
            let height = panel.cells.len() / panel.width.max(1);
            let (x0, y0) = panel.origin;
            let (cw, ch) = panel.cell;
            let xr = (x0, x0 + panel.width as f64 * cw);
            let yr = (y0, y0 + height as f64 * ch);
            let (xr, yr) = if panel.equal_axes {
                equalise(xr, yr)
            } else {
                (xr, yr)
            };
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, ("sans-serif", 16))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(56)
                .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_desc(panel.x_label.as_str())
                .y_desc(panel.y_label.as_str())
                .draw()
                .map_err(|e| e.to_string())?;
            let mut runs = Vec::new();
            for row in 0..height {
                let line = &panel.cells[row * panel.width..(row + 1) * panel.width];
                let mut col = 0;
                while col < line.len() {
                    let Some(cat) = line[col] else {
                        col += 1;
                        continue;
                    };
                    let start = col;
                    while col < line.len() && line[col] == Some(cat) {
                        col += 1;
                    }
                    runs.push((cat, row, start, col));
                }
            }
            for (cat, label) in panel.legend.iter().enumerate() {
                let c = color(cat);
                chart
                    .draw_series(runs.iter().filter(|r| r.0 == cat).map(|&(_, row, a, b)| {
                        let ya = y0 + row as f64 * ch;
                        Rectangle::new(
                            [(x0 + a as f64 * cw, ya), (x0 + b as f64 * cw, ya + ch)],
                            c.filled(),
                        )
                    }))
                    .map_err(|e| e.to_string())?
                    .label(label.clone())
                    .legend(move |(x, y)| {
                        Rectangle::new([(x, y - 5), (x + 14, y + 5)], c.filled())
                    });
            }
            if panel.legend.len() > 1 {
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .draw()
                    .map_err(|e| e.to_string())?;
            }
        }
        Ok(())
    })
}

/// A trade-off figure: each series as markers joined in order, and labelled single points
/// (e.g. a baseline) as crosses. Both axes are log₁₀ when every value on them is positive
/// (trade-offs span decades), linear otherwise; the axis labels say which.
pub fn front_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    marks: &[(String, (f64, f64))],
) -> Result<(), String> {
    let all_x = || {
        series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0))
            .chain(marks.iter().map(|m| m.1.0))
    };
    let all_y = || {
        series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.1))
            .chain(marks.iter().map(|m| m.1.1))
    };
    let log_x = all_x().all(|v| v > 0.0 && v.is_finite());
    let log_y = all_y().all(|v| v > 0.0 && v.is_finite());
    let tx = move |v: f64| if log_x { v.log10() } else { v };
    let ty = move |v: f64| if log_y { v.log10() } else { v };
    let x_desc = if log_x {
        format!("log10 {x_label}")
    } else {
        x_label.to_string()
    };
    let y_desc = if log_y {
        format!("log10 {y_label}")
    } else {
        y_label.to_string()
    };
    render_atomic(path, (900, 600), |root| {
        let (x0, x1) = range(all_x().map(tx));
        let (y0, y1) = range(all_y().map(ty));
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 22))
            .margin(16)
            .x_label_area_size(46)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc(y_desc)
            .draw()
            .map_err(|e| e.to_string())?;
        for (k, s) in series.iter().enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            let pts: Vec<(f64, f64)> = s.points.iter().map(|&(x, y)| (tx(x), ty(y))).collect();
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(1)))
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled())))
                .map_err(|e| e.to_string())?
                .label(s.label.clone())
                .legend(move |(x, y)| Circle::new((x + 9, y), 4, color.filled()));
        }
        for (k, (label, (x, y))) in marks.iter().enumerate() {
            let color = PALETTE[(series.len() + k) % PALETTE.len()];
            let p = (tx(*x), ty(*y));
            chart
                .draw_series(std::iter::once(Cross::new(p, 8, color.stroke_width(3))))
                .map_err(|e| e.to_string())?
                .label(label.clone())
                .legend(move |(x, y)| Cross::new((x + 9, y), 6, color.stroke_width(3)));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| e.to_string())?;
        Ok(())
    })
}
