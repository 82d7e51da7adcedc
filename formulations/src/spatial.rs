//! A uniform grid over points: which points lie near a place, in time that grows with what is
//! near it rather than with the whole fleet or the whole obstacle field
//! (`docs/formulation.md`, section 11).

use crate::model::Point;

/// Points bucketed into square cells (compressed rows: the indices of every cell, cell after
/// cell). Built once per set of points; queries return a superset of the points in a box,
/// which the caller tests exactly.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    origin: Point,
    cell_m: f64,
    columns: usize,
    rows: usize,
    /// `starts[c]..starts[c + 1]` index `items` for cell c.
    starts: Vec<usize>,
    items: Vec<usize>,
}

/// Most cells along one side: far-apart outliers make cells larger, not the grid huge.
const MAX_CELLS_PER_SIDE: usize = 1024;

impl Grid {
    /// The grid of `points` with cells of about `cell_m` (m; grown when the points spread
    /// over more than [`MAX_CELLS_PER_SIDE`] cells).
    pub fn new(points: &[Point], cell_m: f64) -> Self {
        let (lo, hi) = bounds(points);
        let span = (hi.x_m - lo.x_m).max(hi.y_m - lo.y_m);
        let cell_m = cell_m
            .max(span / MAX_CELLS_PER_SIDE as f64)
            .max(f64::MIN_POSITIVE);
        let columns = cells_along(hi.x_m - lo.x_m, cell_m);
        let rows = cells_along(hi.y_m - lo.y_m, cell_m);
        let mut grid = Self {
            origin: lo,
            cell_m,
            columns,
            rows,
            starts: vec![0; columns * rows + 1],
            items: vec![0; points.len()],
        };
        let cell_of: Vec<usize> = points.iter().map(|p| grid.cell_of(p)).collect();
        for &c in &cell_of {
            grid.starts[c + 1] += 1;
        }
        for c in 0..columns * rows {
            grid.starts[c + 1] += grid.starts[c];
        }
        let mut fill = grid.starts.clone();
        for (i, &c) in cell_of.iter().enumerate() {
            grid.items[fill[c]] = i;
            fill[c] += 1;
        }
        grid
    }

    /// The indices of the points in the cells that the box `[lo, hi]` overlaps: every point
    /// inside the box, and some outside it.
    pub fn in_box(&self, lo: Point, hi: Point) -> impl Iterator<Item = usize> + '_ {
        let (c0, r0) = self.cell_coords(&lo);
        let (c1, r1) = self.cell_coords(&hi);
        let empty = self.items.is_empty() || lo.x_m > hi.x_m || lo.y_m > hi.y_m;
        let row_range = if empty { 0..0 } else { r0..r1 + 1 };
        row_range.flat_map(move |r| {
            let (a, b) = (r * self.columns + c0, r * self.columns + c1);
            self.items[self.starts[a]..self.starts[b + 1]]
                .iter()
                .copied()
        })
    }

    /// The indices of the points that may lie within `radius_m` of `centre` (a superset).
    pub fn near(&self, centre: &Point, radius_m: f64) -> impl Iterator<Item = usize> + '_ {
        let lo = Point::new(centre.x_m - radius_m, centre.y_m - radius_m);
        let hi = Point::new(centre.x_m + radius_m, centre.y_m + radius_m);
        self.in_box(lo, hi)
    }

    /// The indices of the points that may lie within `pad_m` of the segment `a`-`b` (a
    /// superset: its bounding box grown by `pad_m`).
    pub fn near_segment(
        &self,
        a: &Point,
        b: &Point,
        pad_m: f64,
    ) -> impl Iterator<Item = usize> + '_ {
        let lo = Point::new(a.x_m.min(b.x_m) - pad_m, a.y_m.min(b.y_m) - pad_m);
        let hi = Point::new(a.x_m.max(b.x_m) + pad_m, a.y_m.max(b.y_m) + pad_m);
        self.in_box(lo, hi)
    }

    /// The cell of a point (clamped into the grid).
    fn cell_of(&self, p: &Point) -> usize {
        let (c, r) = self.cell_coords(p);
        r * self.columns + c
    }

    /// Column and row of a point, clamped into the grid (a NaN lands in cell 0).
    fn cell_coords(&self, p: &Point) -> (usize, usize) {
        let along = |v: f64, o: f64, n: usize| {
            let k = ((v - o) / self.cell_m).floor();
            if k >= 0.0 {
                (k as usize).min(n - 1)
            } else {
                0
            }
        };
        (
            along(p.x_m, self.origin.x_m, self.columns),
            along(p.y_m, self.origin.y_m, self.rows),
        )
    }
}

/// The corners of the box around `points` (a unit box at the origin when there are none).
fn bounds(points: &[Point]) -> (Point, Point) {
    if points.is_empty() {
        return (Point::new(0.0, 0.0), Point::new(1.0, 1.0));
    }
    let mut lo = Point::new(f64::INFINITY, f64::INFINITY);
    let mut hi = Point::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
    for p in points
        .iter()
        .filter(|p| p.x_m.is_finite() && p.y_m.is_finite())
    {
        lo = Point::new(lo.x_m.min(p.x_m), lo.y_m.min(p.y_m));
        hi = Point::new(hi.x_m.max(p.x_m), hi.y_m.max(p.y_m));
    }
    if lo.x_m > hi.x_m {
        return (Point::new(0.0, 0.0), Point::new(1.0, 1.0));
    }
    (lo, hi)
}

/// Cells needed to cover `span_m` (at least one).
fn cells_along(span_m: f64, cell_m: f64) -> usize {
    ((span_m / cell_m).floor() as usize + 1).clamp(1, MAX_CELLS_PER_SIDE + 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn a_query_finds_every_point_within_its_radius(
            pts in proptest::collection::vec((-5.0f64..5.0, -5.0f64..5.0), 0..60),
            (cx, cy, radius) in (-6.0f64..6.0, -6.0f64..6.0, 0.0f64..3.0),
            cell in 0.05f64..2.0,
        ) {
            let points: Vec<Point> = pts.iter().map(|&(x, y)| Point::new(x, y)).collect();
            let grid = Grid::new(&points, cell);
            let centre = Point::new(cx, cy);
            let mut found: Vec<usize> = grid.near(&centre, radius).collect();
            found.sort_unstable();
            let before = found.len();
            found.dedup();
            prop_assert_eq!(before, found.len(), "a point listed twice");
            for (i, p) in points.iter().enumerate() {
                if p.distance(&centre) <= radius {
                    prop_assert!(found.binary_search(&i).is_ok(), "point {} missed", i);
                }
            }
        }
    }

    #[test]
    fn a_query_far_from_the_points_finds_none_of_them() {
        let points: Vec<Point> = (0..100)
            .map(|k| Point::new((k % 10) as f64, (k / 10) as f64))
            .collect();
        let grid = Grid::new(&points, 1.0);
        let found: Vec<usize> = grid.near(&Point::new(4.5, 4.5), 0.4).collect();
        assert!(
            found.len() <= 4,
            "{found:?}: the cells round (4.5, 4.5) alone"
        );
        assert!(found.contains(&44));
        assert_eq!(grid.near(&Point::new(40.0, 40.0), 1.0).count(), 1);
    }
}
