//! SVG charts with plotters: line charts (optionally logarithmic axes, drawn as log values with
//! labels in the original unit) and a heat map for confusion matrices.

use plotters::prelude::*;

/// One line of a chart: its name and points.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub dashed: bool,
}

/// How an axis is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    Linear,
    /// Base-2 logarithm (lengths 32 .. 1024).
    Log2,
    /// Base-10 logarithm (times).
    Log10,
}

impl Scale {
    fn to(self, v: f64) -> f64 {
        match self {
            Scale::Linear => v,
            Scale::Log2 => v.max(f64::MIN_POSITIVE).log2(),
            Scale::Log10 => v.max(f64::MIN_POSITIVE).log10(),
        }
    }

    fn label(self, v: f64) -> String {
        // Logarithmic axes are labelled at whole powers only.
        if self != Scale::Linear && (v - v.round()).abs() > 1e-6 {
            return String::new();
        }
        let v = if self == Scale::Linear { v } else { v.round() };
        match self {
            Scale::Linear => format!("{v}"),
            Scale::Log2 => format!("{:.0}", 2f64.powf(v)),
            Scale::Log10 => {
                let x = 10f64.powf(v);
                if x >= 1.0 {
                    format!("{x:.0}")
                } else {
                    format!("{x:.2}")
                }
            }
        }
    }
}

/// A chart's frame: title and axes.
pub struct Axes<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub x_scale: Scale,
    pub y_scale: Scale,
    /// Fixed y range in the original unit (None: fit the data).
    pub y_range: Option<(f64, f64)>,
}

fn draw_err<E: std::fmt::Display>(e: E) -> String {
    format!("chart: {e}")
}

/// A line chart as SVG text.
pub fn line_chart(axes: &Axes<'_>, series: &[Series]) -> Result<String, String> {
    let xs = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| axes.x_scale.to(p.0)));
    let (x0, x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let (y0, y1) = match axes.y_range {
        Some((a, b)) => (axes.y_scale.to(a), axes.y_scale.to(b)),
        None => series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| axes.y_scale.to(p.1)))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            }),
    };
    if !(x0.is_finite() && x1.is_finite() && y0.is_finite() && y1.is_finite()) {
        return Err("chart: no points".into());
    }
    let pad = |a: f64, b: f64| {
        let d = (b - a).abs().max(1e-9) * 0.05;
        (a - d, b + d)
    };
    let (x0, x1) = pad(x0, x1);
    let (y0, y1) = if axes.y_range.is_some() {
        (y0, y1)
    } else {
        pad(y0, y1)
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 460)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(axes.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(46)
            .y_label_area_size(84)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(draw_err)?;
        let (xs, ys) = (axes.x_scale, axes.y_scale);
        chart
            .configure_mesh()
            .x_desc(axes.x_label)
            .y_desc(axes.y_label)
            .x_labels(if xs == Scale::Linear { 10 } else { 40 })
            .y_labels(if ys == Scale::Linear { 11 } else { 40 })
            .max_light_lines(0)
            .x_label_formatter(&|v| xs.label(*v))
            .y_label_formatter(&|v| ys.label(*v))
            .draw()
            .map_err(draw_err)?;
        for (i, s) in series.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            let points: Vec<(f64, f64)> = s
                .points
                .iter()
                .map(|&(x, y)| (xs.to(x), ys.to(y)))
                .collect();
            let style = color.stroke_width(2);
            let line = if s.dashed {
                chart.draw_series(DashedLineSeries::new(points.clone(), 6, 4, style))
            } else {
                chart.draw_series(LineSeries::new(points.clone(), style))
            };
            line.map_err(draw_err)?
                .label(s.name.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 3, color.filled())))
                .map_err(draw_err)?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(draw_err)?;
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

/// A confusion matrix as an SVG heat map: rows are true labels, columns predicted ones.
pub fn heat_map(title: &str, labels: &[String], counts: &[Vec<usize>]) -> Result<String, String> {
    let n = labels.len();
    if n == 0 {
        return Err("chart: no labels".into());
    }
    let cell = (560 / n).clamp(8, 48) as i32;
    let left = 150;
    let top = 80;
    let size = (left + cell * n as i32 + 20, top + cell * n as i32 + 20);
    let mut svg = String::new();
    {
        let root =
            SVGBackend::with_string(&mut svg, (size.0 as u32, size.1 as u32)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        root.draw(&Text::new(title.to_string(), (10, 10), ("sans-serif", 16)))
            .map_err(draw_err)?;
        let max = counts.iter().flatten().copied().max().unwrap_or(1).max(1) as f64;
        let font = ("sans-serif", (cell as f64 * 0.45).clamp(7.0, 13.0));
        // Rows: "n label" (true label); columns: n (the 1-NN's label).
        for (i, label) in labels.iter().enumerate() {
            let at = top + i as i32 * cell + cell / 3;
            root.draw(&Text::new(format!("{:>2} {label}", i + 1), (8, at), font))
                .map_err(draw_err)?;
            root.draw(&Text::new(
                format!("{}", i + 1),
                (left + i as i32 * cell + cell / 3, top - 18),
                font,
            ))
            .map_err(draw_err)?;
        }
        root.draw(&Text::new(
            "rows: true label; columns: label of the nearest motion".to_string(),
            (left, top - 40),
            ("sans-serif", 12),
        ))
        .map_err(draw_err)?;
        for (i, row) in counts.iter().enumerate() {
            for (j, &c) in row.iter().enumerate() {
                let v = c as f64 / max;
                let shade = (255.0 * (1.0 - v)) as u8;
                let color = if i == j {
                    RGBColor(shade, 255 - (0.4 * (255 - shade) as f64) as u8, shade)
                } else {
                    RGBColor(255, shade, shade)
                };
                let (x, y) = (left + j as i32 * cell, top + i as i32 * cell);
                root.draw(&Rectangle::new(
                    [(x, y), (x + cell, y + cell)],
                    color.filled(),
                ))
                .map_err(draw_err)?;
                root.draw(&Rectangle::new(
                    [(x, y), (x + cell, y + cell)],
                    RGBColor(220, 220, 220),
                ))
                .map_err(draw_err)?;
                if c > 0 && cell >= 16 {
                    root.draw(&Text::new(
                        format!("{c}"),
                        (x + cell / 4, y + cell / 3),
                        font,
                    ))
                    .map_err(draw_err)?;
                }
            }
        }
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}
