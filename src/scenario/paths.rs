//! The paper's four reference paths as closed curves, sampled by arc length and fitted into
//! the arena.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use smpc_formulations::Arena;
use smpc_formulations::Point;
use std::f64::consts::{PI, TAU};

/// One of the paper's paths.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum PathKind {
    /// An ellipse filling the arena.
    Ellipse,
    /// A cardioid, r = 1 - cos(t).
    Cardioid,
    /// A teardrop, x = cos t, y = sin t sin(t/2).
    Drop,
    /// A five-pointed star polygon.
    Star,
}

impl PathKind {
    /// All four, in the paper's order.
    pub const ALL: [PathKind; 4] = [
        PathKind::Ellipse,
        PathKind::Cardioid,
        PathKind::Drop,
        PathKind::Star,
    ];

    /// The lower-case name.
    pub fn as_str(&self) -> &'static str {
        match self {
            PathKind::Ellipse => "ellipse",
            PathKind::Cardioid => "cardioid",
            PathKind::Drop => "drop",
            PathKind::Star => "star",
        }
    }

    /// A point of the unscaled curve at parameter `t` in [0, 2 pi), counter-clockwise.
    fn curve(&self, t: f64) -> (f64, f64) {
        match self {
            PathKind::Ellipse => (1.6 * t.cos(), t.sin()),
            PathKind::Cardioid => {
                let r = 1.0 - t.cos();
                // cusp on the right, lobe to the left
                (r * t.cos(), r * t.sin())
            }
            PathKind::Drop => (t.cos(), t.sin() * (0.5 * t).sin()),
            PathKind::Star => {
                // 10 vertices alternating outer radius 1 and inner radius 0.45, straight edges
                let seg = t / (TAU / 10.0);
                let k = seg.floor();
                let f = seg - k;
                let vertex = |k: f64| {
                    let r = if (k as i64) % 2 == 0 { 1.0 } else { 0.45 };
                    let a = PI / 2.0 + k * TAU / 10.0;
                    (r * a.cos(), r * a.sin())
                };
                let (a, b) = (vertex(k), vertex(k + 1.0));
                (a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1))
            }
        }
    }
}

impl std::fmt::Display for PathKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Samples `kind` into points `spacing_m` apart along its arc length, scaled uniformly and
/// centred to fit the arena less `margin_m` on every side.
pub fn sample_path(
    kind: PathKind,
    arena: &Arena,
    margin_m: f64,
    spacing_m: f64,
) -> Result<Vec<Point>> {
    if !(spacing_m.is_finite() && spacing_m > 0.0) {
        return Err(Error::invalid(
            "reference_spacing_m",
            format!("must be > 0, got {spacing_m}"),
        ));
    }
    let (w, h) = (
        arena.width_m() - 2.0 * margin_m,
        arena.height_m() - 2.0 * margin_m,
    );
    if !(margin_m >= 0.0 && w > 0.0 && h > 0.0) {
        return Err(Error::invalid(
            "path_margin_m",
            format!("{margin_m} m leaves no room in the arena"),
        ));
    }
    // dense polyline of the unit curve
    const DENSE: usize = 4000;
    let raw: Vec<(f64, f64)> = (0..DENSE)
        .map(|k| kind.curve(TAU * k as f64 / DENSE as f64))
        .collect();
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in &raw {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    let scale = (w / (x1 - x0)).min(h / (y1 - y0));
    let cx = 0.5 * (arena.x_min_m + arena.x_max_m) - scale * 0.5 * (x0 + x1);
    let cy = 0.5 * (arena.y_min_m + arena.y_max_m) - scale * 0.5 * (y0 + y1);
    let pts: Vec<Point> = raw
        .iter()
        .map(|&(x, y)| Point::new(cx + scale * x, cy + scale * y))
        .collect();
    // resample by arc length
    let mut out = vec![pts[0]];
    let mut since = 0.0;
    for k in 1..=DENSE {
        let (a, b) = (pts[k - 1], pts[k % DENSE]);
        let mut seg = a.distance(&b);
        let mut from = a;
        while since + seg >= spacing_m {
            let f = (spacing_m - since) / seg;
            let p = Point::new(
                from.x_m + f * (b.x_m - from.x_m),
                from.y_m + f * (b.y_m - from.y_m),
            );
            out.push(p);
            seg -= spacing_m - since;
            from = p;
            since = 0.0;
        }
        since += seg;
    }
    // drop a last point that nearly repeats the first
    if out.len() > 2 && out[out.len() - 1].distance(&out[0]) < 0.5 * spacing_m {
        out.pop();
    }
    if out.len() < 3 {
        return Err(Error::invalid(
            "reference_spacing_m",
            format!("{spacing_m} m leaves fewer than 3 points"),
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_fit_the_arena_and_are_evenly_spaced() {
        let arena = Arena::default();
        for kind in PathKind::ALL {
            let pts = sample_path(kind, &arena, 0.2, 0.15).expect("path");
            assert!(pts.len() > 20, "{kind}: {}", pts.len());
            for p in &pts {
                assert!(
                    p.x_m >= -1.4 - 1e-9
                        && p.x_m <= 1.4 + 1e-9
                        && p.y_m >= -0.8 - 1e-9
                        && p.y_m <= 0.8 + 1e-9
                );
            }
            for w in pts.windows(2) {
                let d = w[0].distance(&w[1]);
                assert!(d <= 0.15 + 1e-9 && d > 0.04, "{kind}: spacing {d}");
            }
        }
    }
}
