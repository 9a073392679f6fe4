//! The figures (the letter's three, the regime study's) drawn with plotters, once as SVG and
//! once as PNG, text in the bundled DejaVu Sans so that nothing depends on the machine's fonts.

use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::data::{Fig2a, Fig2b, Fig2c};

/// The bundled font (Bitstream Vera licence, `xtask/assets/DejaVuSans.LICENSE`).
const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

/// Line colours, one per series.
const COLOURS: [RGBColor; 5] = [
    RGBColor(0, 90, 181),
    RGBColor(220, 50, 32),
    RGBColor(0, 150, 60),
    RGBColor(110, 110, 110),
    RGBColor(150, 80, 180),
];

/// Registers the bundled font for the bitmap backend (once per process).
pub(crate) fn register_font() -> anyhow::Result<()> {
    plotters::style::register_font(FAMILY, FontStyle::Normal, FONT)
        .map_err(|_| anyhow!("the bundled font does not parse"))
}

fn plot_error<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("drawing failed: {e:?}")
}

fn text_style(size: u32) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&BLACK)
}

/// A figure that draws on any plotters backend.
pub(crate) trait Figure {
    /// File stem (`fig2a`).
    fn stem(&self) -> &str;
    /// Size in pixels.
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()>;
}

/// Draws `figure` into `<stem>.svg` and `<stem>.png` in `dir`, each written under a temporary
/// name first and renamed.
pub(crate) fn write_both<F: Figure>(dir: &Path, figure: &F) -> anyhow::Result<()> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, figure.size()).into_drawing_area();
        figure.draw(&root)?;
        root.present().map_err(plot_error)?;
    }
    let stem = figure.stem();
    crate::files::write_atomically(&dir.join(format!("{stem}.svg")), svg.as_bytes())?;
    let temp = dir.join(format!(".{stem}.tmp.png"));
    {
        let root = BitMapBackend::new(&temp, figure.size()).into_drawing_area();
        figure.draw(&root)?;
        root.present().map_err(plot_error)?;
    }
    let target = dir.join(format!("{stem}.png"));
    std::fs::rename(&temp, &target).with_context(|| format!("writing {}", target.display()))
}

/// Draws `figure` into `out` and adds both files to `written`.
pub(crate) fn draw<F: Figure>(
    out: &Path,
    figure: &F,
    written: &mut Vec<PathBuf>,
) -> anyhow::Result<()> {
    write_both(out, figure)?;
    written.extend(["svg", "png"].map(|e| out.join(format!("{}.{e}", figure.stem()))));
    Ok(())
}

/// The legend box of a chart, on a translucent white ground.
fn legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    font_px: u32,
) -> anyhow::Result<()>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(text_style(font_px))
        .draw()
        .map_err(plot_error)
}

/// A legend entry drawn as a short line.
fn legend_line(colour: RGBColor, width: u32) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(width))
}

impl Figure for Fig2a {
    fn stem(&self) -> &str {
        "fig2a"
    }
    fn size(&self) -> (u32, u32) {
        (900, 600)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        let ms: Vec<f64> = self.elements.iter().map(|&m| m as f64).collect();
        let (lo, hi) = self
            .lines
            .iter()
            .flat_map(|l| &l.points)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.mean - p.half_width), hi.max(p.mean + p.half_width))
            });
        let pad = 0.08 * (hi - lo).max(0.1);
        let (first, last) = (ms[0], ms[ms.len() - 1]);
        let x_pad = 0.05 * (last - first).max(10.0);
        root.fill(&WHITE).map_err(plot_error)?;
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!(
                    "Fig. 2(a): average sum rate against M, mean of {} fading seeds, 95% interval",
                    self.seeds
                ),
                text_style(19),
            )
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(75)
            // Head room above the intervals for the legend.
            .build_cartesian_2d(
                (first - x_pad)..(last + x_pad),
                (lo - pad)..(hi + 0.35 * (hi - lo) + pad),
            )
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .x_desc("Number of surface elements M")
            .y_desc("Average sum rate (bit/s/Hz per slot)")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| format!("{y:.2}"))
            .label_style(text_style(15))
            .axis_desc_style(text_style(17))
            .draw()
            .map_err(plot_error)?;
        let spread = 0.012 * (last - first).max(10.0);
        let lines = self.lines.len() as f64;
        for (i, (line, &colour)) in self.lines.iter().zip(COLOURS.iter()).enumerate() {
            // Each scheme a little to the side, so that the intervals do not hide each other.
            let offset = (i as f64 - 0.5 * (lines - 1.0)) * spread;
            let points: Vec<(f64, f64)> =
                line.points.iter().map(|p| (p.elements as f64 + offset, p.mean)).collect();
            chart
                .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))
                .map_err(plot_error)?
                .label(line.label.clone())
                .legend(legend_line(colour, 2));
            chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 4, colour.filled())))
                .map_err(plot_error)?;
            chart
                .draw_series(line.points.iter().map(|p| {
                    let x = p.elements as f64 + offset;
                    let (a, b) = (p.mean - p.half_width, p.mean + p.half_width);
                    let cap = 0.3 * spread;
                    PathElement::new(
                        vec![
                            (x - cap, a),
                            (x + cap, a),
                            (x, a),
                            (x, b),
                            (x - cap, b),
                            (x + cap, b),
                        ],
                        colour.stroke_width(1),
                    )
                }))
                .map_err(plot_error)?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperMiddle, 15)?;
        Ok(())
    }
}

impl Figure for Fig2b {
    fn stem(&self) -> &str {
        "fig2b"
    }
    fn size(&self) -> (u32, u32) {
        (760, 900)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        let caption = format!("Fig. 2(b): UAV trajectories, M = 40, seed {}", self.seed);
        draw_trajectories(root, self, &caption)
    }
}

/// Trajectories, users and the surface seen from above, on `root`.
fn draw_trajectories<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    data: &Fig2b,
    caption: &str,
) -> anyhow::Result<()> {
    let this = data;
    let xs = this
        .trajectories
        .iter()
        .flat_map(|t| t.points_m.iter().map(|p| p[0]))
        .chain(this.users.iter().map(|u| u.position_m[0]))
        .chain([this.surface_m[0]]);
    let (x_lo, x_hi) =
        xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    let ys = this.trajectories.iter().flat_map(|t| t.points_m.iter().map(|p| p[1]));
    let (y_lo, y_hi) =
        ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| (a.min(y), b.max(y)));
    root.fill(&WHITE).map_err(plot_error)?;
    let mut chart = ChartBuilder::on(root)
        .caption(caption, text_style(20))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(65)
        .build_cartesian_2d((x_lo - 15.0)..(x_hi + 15.0), (y_lo - 15.0)..(y_hi + 15.0))
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| format!("{y:.0}"))
        .label_style(text_style(15))
        .axis_desc_style(text_style(17))
        .draw()
        .map_err(plot_error)?;
    // The surface's plane x = x_R separates the reflection (x > x_R) and transmission sides.
    let x_r = this.surface_m[0];
    let plane = RGBColor(120, 120, 120);
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(x_r, y_lo - 15.0), (x_r, y_hi + 15.0)],
            plane.stroke_width(1),
        )))
        .map_err(plot_error)?
        .label("surface plane x = x_R")
        .legend(legend_line(plane, 1));
    for (i, (t, &colour)) in this.trajectories.iter().zip(COLOURS.iter()).enumerate() {
        let points: Vec<(f64, f64)> = t.points_m.iter().map(|p| (p[0], p[1])).collect();
        // Earlier trajectories drawn wider, so that one on top of another stays visible.
        let width = if t.dashed { 1 } else { 6u32.saturating_sub(2 * i as u32).max(1) };
        chart
            .draw_series(LineSeries::new(points.clone(), colour.stroke_width(width)))
            .map_err(plot_error)?
            .label(t.label.clone())
            .legend(legend_line(colour, width));
        chart
            .draw_series(points.iter().map(|&p| Circle::new(p, 2, colour.filled())))
            .map_err(plot_error)?;
    }
    let surface = this.surface_m;
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(surface[0] - 2.0, surface[1] - 6.0), (surface[0] + 2.0, surface[1] + 6.0)],
            BLACK.filled(),
        )))
        .map_err(plot_error)?
        .label("surface at ω_R")
        .legend(|(x, y)| Rectangle::new([(x + 6, y - 5), (x + 12, y + 5)], BLACK.filled()));
    for user in &this.users {
        let colour = if user.reflection { COLOURS[0] } else { COLOURS[1] };
        let at = (user.position_m[0], user.position_m[1]);
        chart
            .draw_series(std::iter::once(TriangleMarker::new(at, 7, colour.filled())))
            .map_err(plot_error)?;
        chart
            .draw_series(std::iter::once(Text::new(
                user.name.clone(),
                (at.0 + 2.0, at.1 + 4.0),
                text_style(14),
            )))
            .map_err(plot_error)?;
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft, 14)?;
    Ok(())
}

impl Figure for Fig2c {
    fn stem(&self) -> &str {
        "fig2c"
    }
    fn size(&self) -> (u32, u32) {
        (900, 560)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        let slots = self.mean_beta_reflection.len() as f64;
        root.fill(&WHITE).map_err(plot_error)?;
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!(
                    "Fig. 2(c): mean energy split per slot (energy splitting, M = 40, seed {})",
                    self.seed
                ),
                text_style(18),
            )
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(65)
            .build_cartesian_2d(0.5..(slots + 0.5), 0.0..1.2)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .x_desc("Time slot n")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_desc("Mean over the elements of β")
            .label_style(text_style(15))
            .axis_desc_style(text_style(17))
            .draw()
            .map_err(plot_error)?;
        for (values, label, colour) in [
            (&self.mean_beta_reflection, "mean βʳ (reflection)", COLOURS[0]),
            (&self.mean_beta_transmission, "mean βᵗ (transmission)", COLOURS[1]),
        ] {
            let points: Vec<(f64, f64)> =
                values.iter().enumerate().map(|(n, &b)| ((n + 1) as f64, b)).collect();
            chart
                .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))
                .map_err(plot_error)?
                .label(label)
                .legend(legend_line(colour, 2));
            chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                .map_err(plot_error)?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperMiddle, 15)?;
        Ok(())
    }
}

/// One series of a [`LinePanels`] figure: (x, mean, half-width of its interval) per point.
#[derive(Debug, Clone, serde::Serialize)]
pub(crate) struct Series {
    pub(crate) label: String,
    pub(crate) points: Vec<(f64, f64, f64)>,
}

/// Side-by-side panels of lines with intervals over a shared categorical x axis.
#[derive(Debug, Clone, serde::Serialize)]
pub(crate) struct LinePanels {
    pub(crate) stem: String,
    pub(crate) y_desc: String,
    pub(crate) x_desc: String,
    /// The x positions and their tick labels.
    pub(crate) x_ticks: Vec<(f64, String)>,
    /// (panel title, its series).
    pub(crate) panels: Vec<(String, Vec<Series>)>,
}

impl Figure for LinePanels {
    fn stem(&self) -> &str {
        &self.stem
    }
    fn size(&self) -> (u32, u32) {
        (620 * self.panels.len().max(1) as u32, 560)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(plot_error)?;
        let (lo, hi) = self
            .panels
            .iter()
            .flat_map(|(_, s)| s.iter().flat_map(|s| &s.points))
            .filter(|p| p.1.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.1 - p.2), hi.max(p.1 + p.2))
            });
        let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
        let pad = 0.08 * (hi - lo).max(1e-3);
        let (x_lo, x_hi) = self
            .x_ticks
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| (a.min(t.0), b.max(t.0)));
        let x_pad = 0.08 * (x_hi - x_lo).max(1.0);
        let areas = root.split_evenly((1, self.panels.len().max(1)));
        for ((title, series), area) in self.panels.iter().zip(&areas) {
            let mut chart = ChartBuilder::on(area)
                .caption(title, text_style(17))
                .margin(12)
                .x_label_area_size(50)
                .y_label_area_size(70)
                .build_cartesian_2d(
                    (x_lo - x_pad)..(x_hi + x_pad),
                    (lo - pad)..(hi + 0.35 * (hi - lo) + pad),
                )
                .map_err(plot_error)?;
            let ticks = self.x_ticks.clone();
            chart
                .configure_mesh()
                .x_desc(self.x_desc.as_str())
                .y_desc(self.y_desc.as_str())
                .x_labels(ticks.len() * 4)
                .x_label_formatter(&move |x| {
                    ticks
                        .iter()
                        .find(|t| (t.0 - x).abs() < 1e-9)
                        .map_or_else(String::new, |t| t.1.clone())
                })
                .y_label_formatter(&|y| format!("{y:.2}"))
                .label_style(text_style(14))
                .axis_desc_style(text_style(15))
                .draw()
                .map_err(plot_error)?;
            let spread = 0.01 * (x_hi - x_lo).max(1.0);
            let count = series.len() as f64;
            for (i, (s, &colour)) in series.iter().zip(COLOURS.iter()).enumerate() {
                let offset = (i as f64 - 0.5 * (count - 1.0)) * spread;
                let points: Vec<(f64, f64)> = s
                    .points
                    .iter()
                    .filter(|p| p.1.is_finite())
                    .map(|p| (p.0 + offset, p.1))
                    .collect();
                chart
                    .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))
                    .map_err(plot_error)?
                    .label(s.label.clone())
                    .legend(legend_line(colour, 2));
                chart
                    .draw_series(points.iter().map(|&p| Circle::new(p, 4, colour.filled())))
                    .map_err(plot_error)?;
                chart
                    .draw_series(s.points.iter().filter(|p| p.1.is_finite() && p.2 > 0.0).map(
                        |p| {
                            let x = p.0 + offset;
                            PathElement::new(
                                vec![(x, p.1 - p.2), (x, p.1 + p.2)],
                                colour.stroke_width(1),
                            )
                        },
                    ))
                    .map_err(plot_error)?;
            }
            legend(&mut chart, SeriesLabelPosition::UpperMiddle, 13)?;
        }
        Ok(())
    }
}

/// One row of a heat map: its label and a value per slot.
pub(crate) type HeatRow = (String, Vec<f64>);

/// Side-by-side heat maps of values in [0, 1] (β^r): rows labelled, columns the slots.
#[derive(Debug, Clone, serde::Serialize)]
pub(crate) struct HeatPanels {
    pub(crate) stem: String,
    /// (panel title, its rows).
    pub(crate) panels: Vec<(String, Vec<HeatRow>)>,
}

/// β^r from 0 (all to transmission, red) through 1/2 (white) to 1 (all to reflection, blue).
fn split_colour(value: f64) -> RGBColor {
    let v = value.clamp(0.0, 1.0);
    let mix = |a: u8, b: u8, t: f64| (f64::from(a) + (f64::from(b) - f64::from(a)) * t) as u8;
    let (far, t) = if v >= 0.5 { (COLOURS[0], 2.0 * v - 1.0) } else { (COLOURS[1], 1.0 - 2.0 * v) };
    RGBColor(mix(255, far.0, t), mix(255, far.1, t), mix(255, far.2, t))
}

impl Figure for HeatPanels {
    fn stem(&self) -> &str {
        &self.stem
    }
    fn size(&self) -> (u32, u32) {
        (620 * self.panels.len().max(1) as u32, 420)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(plot_error)?;
        let areas = root.split_evenly((1, self.panels.len().max(1)));
        for ((title, rows), area) in self.panels.iter().zip(&areas) {
            let slots = rows.iter().map(|r| r.1.len()).max().unwrap_or(1) as f64;
            let count = rows.len();
            let labels: Vec<String> = rows.iter().map(|r| r.0.clone()).collect();
            let mut chart = ChartBuilder::on(area)
                .caption(title, text_style(16))
                .margin(12)
                .x_label_area_size(45)
                .y_label_area_size(120)
                .build_cartesian_2d(0.5..(slots + 0.5), -0.5..(count as f64 - 0.5))
                .map_err(plot_error)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc("Time slot n")
                .x_label_formatter(&|x| format!("{x:.0}"))
                .y_labels(count)
                .y_label_formatter(&move |y| {
                    let i = y.round();
                    if (y - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels.len() {
                        labels[labels.len() - 1 - i as usize].clone()
                    } else {
                        String::new()
                    }
                })
                .label_style(text_style(13))
                .axis_desc_style(text_style(14))
                .draw()
                .map_err(plot_error)?;
            // The first row at the top.
            for (r, (_, values)) in rows.iter().enumerate() {
                chart
                    .draw_series(values.iter().enumerate().map(|(n, &v)| {
                        let (x, y) = ((n + 1) as f64, (count - 1 - r) as f64);
                        Rectangle::new(
                            [(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)],
                            split_colour(v).filled(),
                        )
                    }))
                    .map_err(plot_error)?;
            }
        }
        Ok(())
    }
}

/// Trajectory panels side by side, each drawn as Fig. 2(b).
#[derive(Debug, serde::Serialize)]
pub(crate) struct TrajectoryPanels {
    pub(crate) stem: String,
    /// (panel title, its data).
    pub(crate) panels: Vec<(String, Fig2b)>,
}

impl Figure for TrajectoryPanels {
    fn stem(&self) -> &str {
        &self.stem
    }
    fn size(&self) -> (u32, u32) {
        (700 * self.panels.len().max(1) as u32, 860)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(plot_error)?;
        let areas = root.split_evenly((1, self.panels.len().max(1)));
        for ((title, data), area) in self.panels.iter().zip(&areas) {
            draw_trajectories(area, data, title)?;
        }
        Ok(())
    }
}
