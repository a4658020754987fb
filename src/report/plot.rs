//! SVG plots (plotters' SVG backend: no fonts or system libraries needed).

use crate::error::{Error, Result};
use plotters::prelude::*;
use std::path::Path;

/// A named series of (x, y) points with optional symmetric y error bars.
#[derive(Clone, Debug, Default)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub err: Vec<f64>,
}

/// One panel: title, axis labels, log axes, series and optional horizontal reference lines.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Series>,
    /// (y, label) of horizontal dashed lines.
    pub hlines: Vec<(f64, String)>,
}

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

/// A linear-axis tick label: up to 3 decimals, trailing zeros dropped (250, 0.5, 0.125).
fn tick(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    if s == "-0" { "0".into() } else { s }
}

fn range(vals: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let v: Vec<f64> = vals.filter(|x| x.is_finite() && (!log || *x > 0.0)).collect();
    if v.is_empty() {
        return if log { (1e-3, 1.0) } else { (0.0, 1.0) };
    }
    let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &x| (a.0.min(x), a.1.max(x)));
    if log {
        (lo / 2.0, hi * 2.0)
    } else {
        let pad = if hi > lo { 0.08 * (hi - lo) } else { lo.abs().max(1.0) * 0.1 };
        (lo - pad, hi + pad)
    }
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, plotters::coord::Shift>, p: &Panel) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let xs = p.series.iter().flat_map(|s| s.points.iter().map(|q| q.0));
    let ys = p.series.iter().flat_map(|s| {
        s.points.iter().enumerate().flat_map(move |(i, q)| {
            let e = s.err.get(i).copied().unwrap_or(0.0);
            [q.1 - e, q.1 + e, q.1]
        })
    });
    let (x0, x1) = range(xs, p.log_x);
    let (y0, y1) = range(ys.chain(p.hlines.iter().map(|h| h.0)), p.log_y);
    let mut b = ChartBuilder::on(area);
    b.caption(&p.title, ("sans-serif", 15)).margin(8).x_label_area_size(36).y_label_area_size(60);
    macro_rules! body {
        ($chart:expr) => {{
            let mut chart = $chart;
            let fx = |v: &f64| if p.log_x { format!("{v:.0e}") } else { tick(*v) };
            let fy = |v: &f64| if p.log_y { format!("{v:.0e}") } else { tick(*v) };
            chart
                .configure_mesh()
                .x_desc(p.x_label.as_str())
                .y_desc(p.y_label.as_str())
                .x_label_formatter(&fx)
                .y_label_formatter(&fy)
                .draw()
                .map_err(|e| e.to_string())?;
            for (k, (y, label)) in p.hlines.iter().enumerate() {
                let style = ShapeStyle { color: BLACK.mix(0.6), filled: false, stroke_width: 1 };
                chart
                    .draw_series(DashedLineSeries::new(vec![(x0, *y), (x1, *y)], 6, 4, style))
                    .map_err(|e| e.to_string())?
                    .label(label.clone())
                    .legend(move |(x, yy)| PathElement::new(vec![(x, yy), (x + 16, yy)], BLACK.mix(0.6)));
                let _ = k;
            }
            for (k, s) in p.series.iter().enumerate() {
                let c = PALETTE[k % PALETTE.len()];
                let pts: Vec<(f64, f64)> = s.points.iter().copied().filter(|q| q.1.is_finite() && (!p.log_y || q.1 > 0.0)).collect();
                chart
                    .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
                    .map_err(|e| e.to_string())?
                    .label(s.name.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], c.stroke_width(2)));
                chart.draw_series(pts.iter().map(|&q| Circle::new(q, 3, c.filled()))).map_err(|e| e.to_string())?;
                for (i, &(x, y)) in s.points.iter().enumerate() {
                    if let Some(&e) = s.err.get(i) && e > 0.0 {
                        let lo = if p.log_y { (y - e).max(y0) } else { y - e };
                        chart.draw_series(std::iter::once(PathElement::new(vec![(x, lo), (x, y + e)], c))).map_err(|e| e.to_string())?;
                    }
                }
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.4))
                .label_font(("sans-serif", 11))
                .draw()
                .map_err(|e| e.to_string())?;
        }};
    }
    match (p.log_x, p.log_y) {
        (true, true) => body!(b.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale()).map_err(|e| e.to_string())?),
        (true, false) => body!(b.build_cartesian_2d((x0..x1).log_scale(), y0..y1).map_err(|e| e.to_string())?),
        (false, true) => body!(b.build_cartesian_2d(x0..x1, (y0..y1).log_scale()).map_err(|e| e.to_string())?),
        (false, false) => body!(b.build_cartesian_2d(x0..x1, y0..y1).map_err(|e| e.to_string())?),
    }
    Ok(())
}

/// Draw panels in a grid of `cols` columns into an SVG file (written through a temporary
/// name, like every output).
pub fn svg_grid(path: &Path, title: &str, panels: &[Panel], cols: usize, panel_size: (u32, u32)) -> Result<()> {
    let rows = panels.len().div_ceil(cols).max(1);
    let size = (panel_size.0 * cols as u32, panel_size.1 * rows as u32 + 30);
    let tmp = path.with_extension("svg.tmp");
    {
        let root = SVGBackend::new(&tmp, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| Error::io(path, e))?;
        let root = root.titled(title, ("sans-serif", 18)).map_err(|e| Error::io(path, e))?;
        let areas = root.split_evenly((rows, cols));
        for (a, p) in areas.iter().zip(panels) {
            draw_panel(a, p).map_err(|e| Error::io(path, e))?;
        }
        root.present().map_err(|e| Error::io(path, e))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}

/// A heat map: values on a grid of x × y, each cell coloured by `z[y][x]` (diverging: red
/// positive, blue negative, white at 0, saturated at ±`z_max`) and labelled.
#[derive(Clone, Debug, Default)]
pub struct Heatmap {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub xs: Vec<String>,
    pub ys: Vec<String>,
    pub z: Vec<Vec<f64>>,
    pub labels: Vec<Vec<String>>,
    pub z_max: f64,
}

fn diverging(z: f64, z_max: f64) -> RGBColor {
    let t = (z / z_max).clamp(-1.0, 1.0);
    let mix = |a: u8, b: u8, f: f64| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
    if !t.is_finite() {
        return RGBColor(200, 200, 200);
    }
    if t >= 0.0 { RGBColor(255, mix(255, 60, t), mix(255, 50, t)) } else { RGBColor(mix(255, 40, -t), mix(255, 90, -t), 255) }
}

fn draw_heatmap<DB: DrawingBackend>(area: &DrawingArea<DB, plotters::coord::Shift>, h: &Heatmap) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let (nx, ny) = (h.xs.len(), h.ys.len());
    let mut chart = ChartBuilder::on(area)
        .caption(&h.title, ("sans-serif", 15))
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0f64..nx as f64, 0f64..ny as f64)
        .map_err(|e| e.to_string())?;
    let xs = h.xs.clone();
    let ys = h.ys.clone();
    let fx = move |v: &f64| xs.get(v.floor() as usize).cloned().unwrap_or_default();
    let fy = move |v: &f64| ys.get(v.floor() as usize).cloned().unwrap_or_default();
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(2 * nx + 1)
        .y_labels(2 * ny + 1)
        .x_label_formatter(&|v| if (v.fract() - 0.5).abs() < 1e-6 { fx(v) } else { String::new() })
        .y_label_formatter(&|v| if (v.fract() - 0.5).abs() < 1e-6 { fy(v) } else { String::new() })
        .x_desc(h.x_label.as_str())
        .y_desc(h.y_label.as_str())
        .draw()
        .map_err(|e| e.to_string())?;
    for j in 0..ny {
        for i in 0..nx {
            let z = h.z.get(j).and_then(|r| r.get(i)).copied().unwrap_or(f64::NAN);
            let (x0, y0) = (i as f64, j as f64);
            chart
                .draw_series(std::iter::once(Rectangle::new([(x0, y0), (x0 + 1.0, y0 + 1.0)], diverging(z, h.z_max).filled())))
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(std::iter::once(Rectangle::new([(x0, y0), (x0 + 1.0, y0 + 1.0)], BLACK.mix(0.25))))
                .map_err(|e| e.to_string())?;
            if let Some(l) = h.labels.get(j).and_then(|r| r.get(i)) {
                chart
                    .draw_series(std::iter::once(Text::new(
                        l.clone(),
                        (x0 + 0.5, y0 + 0.5),
                        ("sans-serif", 12).into_font().color(&BLACK).pos(plotters::style::text_anchor::Pos::new(
                            plotters::style::text_anchor::HPos::Center,
                            plotters::style::text_anchor::VPos::Center,
                        )),
                    )))
                    .map_err(|e| e.to_string())?;
            }
        }
    }
    Ok(())
}

/// Heat maps in a grid of `cols` columns into an SVG file (through a temporary name).
pub fn svg_heatmaps(path: &Path, title: &str, maps: &[Heatmap], cols: usize, panel_size: (u32, u32)) -> Result<()> {
    let rows = maps.len().div_ceil(cols).max(1);
    let size = (panel_size.0 * cols as u32, panel_size.1 * rows as u32 + 30);
    let tmp = path.with_extension("svg.tmp");
    {
        let root = SVGBackend::new(&tmp, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| Error::io(path, e))?;
        let root = root.titled(title, ("sans-serif", 18)).map_err(|e| Error::io(path, e))?;
        for (a, h) in root.split_evenly((rows, cols)).iter().zip(maps) {
            draw_heatmap(a, h).map_err(|e| Error::io(path, e))?;
        }
        root.present().map_err(|e| Error::io(path, e))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}

#[cfg(test)]
mod tests {
    #[test]
    fn tick_labels_drop_trailing_zeros() {
        assert_eq!(super::tick(250.0), "250");
        assert_eq!(super::tick(0.5), "0.5");
        assert_eq!(super::tick(0.125), "0.125");
        assert_eq!(super::tick(-0.0001), "0");
        assert_eq!(super::tick(1000.0), "1000");
    }
}
