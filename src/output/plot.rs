//! Figures like the paper's Fig. 4 (trajectories) and Fig. 5 (cost over time), as SVG and
//! PNG, drawn with plotters.

use crate::error::{Error, Result};
use crate::sim::SimOutput;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

/// Where the PNG font is looked for (Debian's fonts-dejavu-core first).
const FONT_PATHS: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
];

fn ensure_font() -> Result<()> {
    static FONT: OnceLock<std::result::Result<(), String>> = OnceLock::new();
    FONT.get_or_init(|| {
        let bytes = FONT_PATHS
            .iter()
            .find_map(|p| std::fs::read(p).ok())
            .ok_or_else(|| {
                format!(
                    "no TrueType font found (looked in {FONT_PATHS:?}); install fonts-dejavu-core"
                )
            })?;
        let leaked: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font("sans-serif", FontStyle::Normal, leaked)
            .map_err(|_| "the font file could not be parsed".to_string())
    })
    .clone()
    .map_err(|problem| Error::Plot {
        figure: "fonts".into(),
        problem,
    })
}

fn plot_err<E: std::fmt::Debug>(figure: &Path) -> impl Fn(E) -> Error + '_ {
    move |e| Error::Plot {
        figure: figure.display().to_string(),
        problem: format!("{e:?}"),
    }
}

/// A robot's colour.
pub fn robot_colour(i: usize) -> RGBColor {
    const C: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
    ];
    C[i % C.len()]
}

fn circle_points(x: f64, y: f64, r: f64) -> Vec<(f64, f64)> {
    (0..=48)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 48.0;
            (x + r * a.cos(), y + r * a.sin())
        })
        .collect()
}

fn star_points(x: f64, y: f64, r: f64) -> Vec<(f64, f64)> {
    (0..10)
        .map(|k| {
            let rr = if k % 2 == 0 { r } else { 0.45 * r };
            let a = std::f64::consts::FRAC_PI_2 + std::f64::consts::TAU * k as f64 / 10.0;
            (x + rr * a.cos(), y + rr * a.sin())
        })
        .collect()
}

type DrawResult<DB> =
    std::result::Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// The chart every figure draws on: an x-y chart on `area`.
type XyChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// What sets a figure's chart apart: its caption and size, its axes and their names, and
/// the colour of its light grid lines (the library's own when `None`).
struct ChartLayout<'t> {
    caption: (&'t str, u32),
    y_label_px: u32,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    descs: (&'t str, &'t str),
    light_lines: Option<RGBColor>,
}

/// An x-y chart on `area` with its caption, label areas and mesh drawn.
fn xy_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    layout: ChartLayout<'_>,
) -> std::result::Result<XyChart<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
    let mut chart = ChartBuilder::on(area)
        .caption(layout.caption.0, ("sans-serif", layout.caption.1))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(layout.y_label_px)
        .build_cartesian_2d(layout.x, layout.y)?;
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(layout.descs.0).y_desc(layout.descs.1);
    if let Some(c) = layout.light_lines {
        mesh.light_line_style(c);
    }
    mesh.draw()?;
    Ok(chart)
}

/// The legend of the labelled series, on a white card with a black border.
fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut XyChart<'a, DB>,
    position: Option<SeriesLabelPosition>,
) -> DrawResult<DB> {
    let mut labels = chart.configure_series_labels();
    labels.background_style(WHITE.mix(0.8)).border_style(BLACK);
    if let Some(p) = position {
        labels.position(p);
    }
    labels.draw()
}

fn draw_trajectories<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    run: &SimOutput,
    title: &str,
) -> DrawResult<DB> {
    let s = &run.scenario;
    let a = s.arena;
    let mut chart = xy_chart(
        area,
        ChartLayout {
            caption: (title, 20),
            y_label_px: 45,
            x: a.x_min_m..a.x_max_m,
            y: a.y_min_m..a.y_max_m,
            descs: ("x (m)", "y (m)"),
            light_lines: Some(RGBColor(235, 235, 235)),
        },
    )?;
    // reference paths: all points (dashed look via small dots), kept points joined
    for path in std::iter::once(&run.path).chain(&run.other_paths) {
        let mut ring: Vec<(f64, f64)> = path.points.iter().map(|p| (p.x_m, p.y_m)).collect();
        if let Some(&first) = ring.first() {
            ring.push(first);
        }
        chart.draw_series(std::iter::once(PathElement::new(
            ring,
            RGBColor(160, 160, 160).stroke_width(1),
        )))?;
    }
    let all_points = s
        .path_points
        .iter()
        .chain(s.tracks.iter().flat_map(|t| &t.path));
    chart.draw_series(
        all_points.map(|p| Circle::new((p.x_m, p.y_m), 2, RGBColor(120, 120, 120).filled())),
    )?;
    for o in &s.obstacles {
        chart.draw_series(std::iter::once(Polygon::new(
            circle_points(o.x_m, o.y_m, o.radius_m),
            RGBColor(230, 80, 80).mix(0.6).filled(),
        )))?;
    }
    for g in &s.polygons {
        chart.draw_series(std::iter::once(Polygon::new(
            g.vertices
                .iter()
                .map(|p| (p.x_m, p.y_m))
                .collect::<Vec<_>>(),
            RGBColor(90, 90, 90).filled(),
        )))?;
    }
    draw_walkers(&mut chart, run)?;
    let n = s.starts.len();
    for i in 0..n {
        let c = robot_colour(i);
        let trace: Vec<(f64, f64)> = run
            .rows
            .iter()
            .filter(|r| r.robot == i)
            .map(|r| (r.pose.x_m, r.pose.y_m))
            .collect();
        chart
            .draw_series(std::iter::once(PathElement::new(
                trace.clone(),
                c.stroke_width(2),
            )))?
            .label(format!("robot {}", i + 1))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], c.stroke_width(2)));
        if let (Some(&(x0, y0)), Some(&(x1, y1))) = (trace.first(), trace.last()) {
            chart.draw_series(std::iter::once(Polygon::new(
                circle_points(x0, y0, s.robot.radius_m),
                c.mix(0.5).filled(),
            )))?;
            chart.draw_series(std::iter::once(Polygon::new(
                star_points(x1, y1, 0.06),
                c.filled(),
            )))?;
        }
    }
    draw_legend(&mut chart, Some(SeriesLabelPosition::UpperRight))
}

/// Every walker's trace (thin, grey), a circle where it was last seen.
fn draw_walkers<'a, DB: DrawingBackend + 'a>(
    chart: &mut XyChart<'a, DB>,
    run: &SimOutput,
) -> DrawResult<DB> {
    let mut traces: std::collections::BTreeMap<&str, Vec<(f64, f64, f64)>> =
        std::collections::BTreeMap::new();
    for a in run.agents.iter().flatten() {
        traces
            .entry(a.id.as_str())
            .or_default()
            .push((a.x_m, a.y_m, a.radius_m));
    }
    let grey = RGBColor(110, 110, 110);
    for (k, trace) in traces.values().enumerate() {
        let line: Vec<(f64, f64)> = trace.iter().map(|&(x, y, _)| (x, y)).collect();
        let series = chart.draw_series(std::iter::once(PathElement::new(
            line,
            grey.mix(0.7).stroke_width(1),
        )))?;
        if k == 0 {
            series.label("walkers").legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], grey.stroke_width(1))
            });
        }
        if let Some(&(x, y, r)) = trace.last() {
            chart.draw_series(std::iter::once(PathElement::new(
                circle_points(x, y, r),
                grey.stroke_width(1),
            )))?;
        }
    }
    Ok(())
}

fn draw_costs<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    runs: &[&SimOutput],
    title: &str,
) -> DrawResult<DB> {
    let dt = runs
        .first()
        .map(|r| r.scenario.sample_time_s)
        .unwrap_or(0.033);
    let t_max = runs.iter().map(|r| r.costs.len()).max().unwrap_or(1).max(1) as f64 * dt;
    let j_max = runs
        .iter()
        .flat_map(|r| r.costs.iter().copied())
        .fold(0.1, f64::max)
        * 1.05;
    let mut chart = xy_chart(
        area,
        ChartLayout {
            caption: (title, 20),
            y_label_px: 50,
            x: 0.0..t_max,
            y: 0.0..j_max,
            descs: ("t (s)", "J_k (m)"),
            light_lines: None,
        },
    )?;
    for (k, run) in runs.iter().enumerate() {
        let c = robot_colour(k);
        let mean = run.metrics.mean_cost;
        chart
            .draw_series(LineSeries::new(
                run.costs
                    .iter()
                    .enumerate()
                    .map(|(i, j)| (i as f64 * dt, *j)),
                c.stroke_width(1),
            ))?
            .label(format!("{} (mean {mean:.3} m)", run.metrics.controller))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], c.stroke_width(2)));
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, mean), (t_max, mean)],
            c.mix(0.6).stroke_width(1),
        )))?;
    }
    draw_legend(&mut chart, None)
}

fn panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    runs: &[&SimOutput],
) -> DrawResult<DB> {
    for (area, run) in root.split_evenly((1, runs.len().max(1))).iter().zip(runs) {
        let m = &run.metrics;
        let title = format!("{} - {} (J~ = {:.3} m)", m.path, m.controller, m.mean_cost);
        draw_trajectories(area, run, &title)?;
    }
    Ok(())
}

/// Draws into one file with a given backend; the draw function is instantiated per backend.
macro_rules! render {
    ($backend:ident, $path:expr, $size:expr, $draw:expr) => {{
        let path = $path;
        let root = $backend::new(&path, $size).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err(&path))?;
        ($draw)(&root).map_err(plot_err(&path))?;
        root.present().map_err(plot_err(&path))?;
    }};
}

/// Writes `<stem>.svg` and `<stem>.png` with one trajectory panel per run (Fig. 4).
pub fn write_trajectories(dir: &Path, stem: &str, runs: &[&SimOutput]) -> Result<()> {
    ensure_font()?;
    let size = (900 * runs.len().max(1) as u32, 600);
    render!(SVGBackend, dir.join(format!("{stem}.svg")), size, |r| {
        panels(r, runs)
    });
    render!(BitMapBackend, dir.join(format!("{stem}.png")), size, |r| {
        panels(r, runs)
    });
    Ok(())
}

/// Writes `<stem>.svg` and `<stem>.png` with J_k over time for each run (Fig. 5).
pub fn write_costs(dir: &Path, stem: &str, runs: &[&SimOutput]) -> Result<()> {
    ensure_font()?;
    let size = (900, 450);
    let title = match runs.first() {
        Some(r) => format!("J_k - {}", r.metrics.path),
        None => "J_k".to_string(),
    };
    render!(SVGBackend, dir.join(format!("{stem}.svg")), size, |r| {
        draw_costs(r, runs, &title)
    });
    render!(BitMapBackend, dir.join(format!("{stem}.png")), size, |r| {
        draw_costs(r, runs, &title)
    });
    Ok(())
}

/// One line of a step chart: its name and a value per step.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend.
    pub name: String,
    /// A value per step.
    pub values: Vec<f64>,
}

fn draw_steps<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    y_desc: &str,
    series: &[Series],
) -> DrawResult<DB> {
    let steps = series
        .iter()
        .map(|s| s.values.len())
        .max()
        .unwrap_or(1)
        .max(2);
    let y_max = series
        .iter()
        .flat_map(|s| s.values.iter().copied())
        .fold(0.1, f64::max)
        * 1.1;
    let mut chart = xy_chart(
        area,
        ChartLayout {
            caption: (title, 18),
            y_label_px: 50,
            x: 0.0..(steps - 1) as f64,
            y: 0.0..y_max,
            descs: ("departures added (0: pol ... last: milp)", y_desc),
            light_lines: None,
        },
    )?;
    for (k, s) in series.iter().enumerate() {
        let c = robot_colour(k);
        chart
            .draw_series(LineSeries::new(
                s.values.iter().enumerate().map(|(i, v)| (i as f64, *v)),
                c.stroke_width(2),
            ))?
            .label(s.name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], c.stroke_width(2)));
    }
    draw_legend(&mut chart, None)
}

/// Writes `<stem>.svg` and `<stem>.png`: one panel per quantity, a line per path, the
/// ablation's steps along x.
pub fn write_steps(dir: &Path, stem: &str, panels: &[(&str, &str, Vec<Series>)]) -> Result<()> {
    ensure_font()?;
    let size = (700 * panels.len().max(1) as u32, 450);
    render!(SVGBackend, dir.join(format!("{stem}.svg")), size, |r| {
        step_panels(r, panels)
    });
    render!(BitMapBackend, dir.join(format!("{stem}.png")), size, |r| {
        step_panels(r, panels)
    });
    Ok(())
}

fn step_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panels: &[(&str, &str, Vec<Series>)],
) -> DrawResult<DB> {
    let areas = root.split_evenly((1, panels.len().max(1)));
    for (area, (title, y, series)) in areas.iter().zip(panels) {
        draw_steps(area, title, y, series)?;
    }
    Ok(())
}
