//! A [`LinearModel`] as an MPS file (free format) and back, so that any MILP solver can be
//! given the very model ours solved (docs/solvers.md).
//!
//! Rows are named `<kind>_<index>` (their [`RowKind`] and their place in the model), columns
//! `x<index>`, the objective `cost`; every column's bounds are written out, integer columns
//! sit between `MARKER` lines, a row bounded on both sides is an `L` row with a range, and
//! numbers are written so that they read back to the same `f64`.

use super::{Column, LinearModel, Row, RowKind};
use crate::error::{Error, Result};
use std::collections::HashMap;
use std::fmt::Write;

/// The model as MPS text, under `name`.
pub fn to_mps(lp: &LinearModel, name: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "NAME {}", name.replace(char::is_whitespace, "_"));
    out.push_str("ROWS\n N cost\n");
    for (i, row) in lp.rows.iter().enumerate() {
        let _ = writeln!(out, " {} {}", row_type(row), row_name(row, i));
    }
    out.push_str("COLUMNS\n");
    write_columns(&mut out, lp);
    out.push_str("RHS\n");
    for (i, row) in lp.rows.iter().enumerate() {
        if let Some(rhs) = rhs_of(row).filter(|&v| v != 0.0) {
            let _ = writeln!(out, "    rhs {} {rhs:e}", row_name(row, i));
        }
    }
    out.push_str("RANGES\n");
    for (i, row) in lp.rows.iter().enumerate() {
        if is_ranged(row) {
            let _ = writeln!(
                out,
                "    rng {} {:e}",
                row_name(row, i),
                row.upper - row.lower
            );
        }
    }
    out.push_str("BOUNDS\n");
    for (j, c) in lp.columns.iter().enumerate() {
        write_bounds(&mut out, j, c);
    }
    out.push_str("ENDATA\n");
    out
}

fn row_name(row: &Row, i: usize) -> String {
    format!("{}_{i}", row.kind.as_str())
}

fn is_ranged(row: &Row) -> bool {
    row.lower.is_finite() && row.upper.is_finite() && row.lower < row.upper
}

fn row_type(row: &Row) -> char {
    match (row.lower.is_finite(), row.upper.is_finite()) {
        _ if row.lower == row.upper => 'E',
        (_, true) => 'L',
        (true, false) => 'G',
        (false, false) => 'N',
    }
}

fn rhs_of(row: &Row) -> Option<f64> {
    match row_type(row) {
        'E' | 'G' => Some(row.lower),
        'L' => Some(row.upper),
        _ => None,
    }
}

/// Every column's entries, column by column (duplicates within a row summed), integer runs
/// between markers.
fn write_columns(out: &mut String, lp: &LinearModel) {
    let mut entries: Vec<Vec<(usize, f64)>> = vec![Vec::new(); lp.columns.len()];
    for (i, row) in lp.rows.iter().enumerate() {
        for &(j, a) in &row.terms {
            match entries[j].last_mut() {
                Some((r, v)) if *r == i => *v += a,
                _ => entries[j].push((i, a)),
            }
        }
    }
    let mut in_integers = false;
    let mut markers = 0;
    for (j, c) in lp.columns.iter().enumerate() {
        if c.integer != in_integers {
            let which = if c.integer { "INTORG" } else { "INTEND" };
            let _ = writeln!(out, "    m{markers} 'MARKER' '{which}'");
            markers += 1;
            in_integers = c.integer;
        }
        let _ = writeln!(out, "    x{j} cost {:e}", c.cost);
        for &(i, a) in &entries[j] {
            let _ = writeln!(out, "    x{j} {} {a:e}", row_name(&lp.rows[i], i));
        }
    }
    if in_integers {
        let _ = writeln!(out, "    m{markers} 'MARKER' 'INTEND'");
    }
}

fn write_bounds(out: &mut String, j: usize, c: &Column) {
    if c.lower == c.upper {
        let _ = writeln!(out, " FX bnd x{j} {:e}", c.lower);
        return;
    }
    if c.lower.is_finite() {
        let _ = writeln!(out, " LO bnd x{j} {:e}", c.lower);
    } else {
        let _ = writeln!(out, " MI bnd x{j}");
    }
    if c.upper.is_finite() {
        let _ = writeln!(out, " UP bnd x{j} {:e}", c.upper);
    } else {
        let _ = writeln!(out, " PL bnd x{j}");
    }
}

/// The sections of an MPS file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Section {
    Start,
    Rows,
    Columns,
    Rhs,
    Ranges,
    Bounds,
    End,
}

/// A model being read: names to indices, each row's type and right-hand side.
#[derive(Debug, Default)]
struct Reader {
    lp: LinearModel,
    objective: Option<String>,
    rows: HashMap<String, usize>,
    types: Vec<char>,
    rhs: Vec<f64>,
    ranges: Vec<Option<f64>>,
    columns: HashMap<String, usize>,
    integers: bool,
}

/// Reads MPS text (free format, as [`to_mps`] writes it; row names must start with a row
/// kind). Errors name the line.
pub fn from_mps(text: &str) -> Result<LinearModel> {
    let mut r = Reader::default();
    let mut section = Section::Start;
    for (n, line) in text.lines().enumerate() {
        let at = |problem: String| Error::invalid(format!("mps line {}", n + 1), problem);
        if line.trim().is_empty() || line.starts_with('*') {
            continue;
        }
        let fields: Vec<&str> = line.split_whitespace().collect();
        if !line.starts_with(' ') {
            section = match fields[0] {
                "NAME" => Section::Start,
                "ROWS" => Section::Rows,
                "COLUMNS" => Section::Columns,
                "RHS" => Section::Rhs,
                "RANGES" => Section::Ranges,
                "BOUNDS" => Section::Bounds,
                "ENDATA" => Section::End,
                other => return Err(at(format!("unknown section `{other}`"))),
            };
            continue;
        }
        match section {
            Section::Rows => r.row(&fields),
            Section::Columns => r.column(&fields),
            Section::Rhs => r.pairs(&fields, |r, i, v| r.rhs[i] = v),
            Section::Ranges => r.pairs(&fields, |r, i, v| r.ranges[i] = Some(v)),
            Section::Bounds => r.bound(&fields),
            Section::Start | Section::End => Err(format!("data outside a section: `{line}`")),
        }
        .map_err(at)?;
    }
    if section != Section::End {
        return Err(Error::invalid("mps", "no ENDATA: the file is cut short"));
    }
    Ok(r.finish())
}

fn number(s: &str) -> std::result::Result<f64, String> {
    s.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("`{s}` is not a finite number"))
}

impl Reader {
    fn row(&mut self, f: &[&str]) -> std::result::Result<(), String> {
        let [t, name] = f else {
            return Err("a row needs a type and a name".into());
        };
        if *t == "N" && self.objective.is_none() {
            self.objective = Some(name.to_string());
            return Ok(());
        }
        let kind_name = name.rsplit_once('_').map_or("", |(k, _)| k);
        let kind = RowKind::ALL
            .into_iter()
            .find(|k| k.as_str() == kind_name)
            .ok_or_else(|| format!("row `{name}` does not start with a row kind"))?;
        let ty = match *t {
            "N" | "L" | "G" | "E" => t.chars().next().unwrap_or('N'),
            other => return Err(format!("unknown row type `{other}`")),
        };
        if self
            .rows
            .insert(name.to_string(), self.lp.rows.len())
            .is_some()
        {
            return Err(format!("row `{name}` twice"));
        }
        self.lp.rows.push(Row {
            terms: Vec::new(),
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            kind,
        });
        self.types.push(ty);
        self.rhs.push(0.0);
        self.ranges.push(None);
        Ok(())
    }

    fn column(&mut self, f: &[&str]) -> std::result::Result<(), String> {
        if f.len() == 3 && f[1] == "'MARKER'" {
            self.integers = match f[2] {
                "'INTORG'" => true,
                "'INTEND'" => false,
                other => return Err(format!("unknown marker {other}")),
            };
            return Ok(());
        }
        if f.len() != 3 && f.len() != 5 {
            return Err("a column line is a name and one or two (row, value) pairs".into());
        }
        let j = match self.columns.get(f[0]) {
            Some(&j) => j,
            None => {
                let upper = f64::INFINITY;
                let j = self.lp.add_column(0.0, upper, self.integers, 0.0);
                self.columns.insert(f[0].to_string(), j);
                j
            }
        };
        for pair in f[1..].chunks(2) {
            let v = number(pair[1])?;
            if Some(pair[0]) == self.objective.as_deref() {
                self.lp.columns[j].cost += v;
            } else {
                let i = self.row_index(pair[0])?;
                self.lp.rows[i].terms.push((j, v));
            }
        }
        Ok(())
    }

    fn row_index(&self, name: &str) -> std::result::Result<usize, String> {
        self.rows
            .get(name)
            .copied()
            .ok_or_else(|| format!("unknown row `{name}`"))
    }

    /// `set row value [row value]` lines (RHS, RANGES).
    fn pairs(
        &mut self,
        f: &[&str],
        mut set: impl FnMut(&mut Self, usize, f64),
    ) -> std::result::Result<(), String> {
        if f.len() != 3 && f.len() != 5 {
            return Err("a line is a set name and one or two (row, value) pairs".into());
        }
        for pair in f[1..].chunks(2) {
            let v = number(pair[1])?;
            if Some(pair[0]) == self.objective.as_deref() {
                if v != 0.0 {
                    return Err("an objective constant is not supported".into());
                }
                continue;
            }
            let i = self.row_index(pair[0])?;
            set(self, i, v);
        }
        Ok(())
    }

    fn bound(&mut self, f: &[&str]) -> std::result::Result<(), String> {
        if f.len() < 3 {
            return Err("a bound is a type, a set name and a column".into());
        }
        let j = *self
            .columns
            .get(f[2])
            .ok_or_else(|| format!("unknown column `{}`", f[2]))?;
        let value = || {
            f.get(3)
                .ok_or("this bound needs a value".to_string())
                .and_then(|s| number(s))
        };
        let c = &mut self.lp.columns[j];
        match f[0] {
            "LO" => c.lower = value()?,
            "UP" => c.upper = value()?,
            "FX" => (c.lower, c.upper) = (value()?, value()?),
            "FR" => (c.lower, c.upper) = (f64::NEG_INFINITY, f64::INFINITY),
            "MI" => c.lower = f64::NEG_INFINITY,
            "PL" => c.upper = f64::INFINITY,
            "BV" => (c.lower, c.upper, c.integer) = (0.0, 1.0, true),
            "LI" => (c.lower, c.integer) = (value()?, true),
            "UI" => (c.upper, c.integer) = (value()?, true),
            other => return Err(format!("unknown bound type `{other}`")),
        }
        Ok(())
    }

    /// Each row's bounds from its type, right-hand side and range.
    fn finish(mut self) -> LinearModel {
        for (i, row) in self.lp.rows.iter_mut().enumerate() {
            let (b, range) = (self.rhs[i], self.ranges[i]);
            (row.lower, row.upper) = match (self.types[i], range) {
                ('E', None) => (b, b),
                ('E', Some(r)) if r >= 0.0 => (b, b + r),
                ('E', Some(r)) => (b + r, b),
                ('L', None) => (f64::NEG_INFINITY, b),
                ('L', Some(r)) => (b - r.abs(), b),
                ('G', None) => (b, f64::INFINITY),
                ('G', Some(r)) => (b, b + r.abs()),
                _ => (f64::NEG_INFINITY, f64::INFINITY),
            };
        }
        self.lp
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> LinearModel {
        let mut lp = LinearModel::default();
        let x = lp.add_column(-1.5, 2.25, false, 0.1);
        let b = lp.add_binary();
        let y = lp.add_column(f64::NEG_INFINITY, f64::INFINITY, false, -1.0 / 3.0);
        let z = lp.add_column(0.0, f64::INFINITY, true, 0.0);
        let w = lp.add_column(0.7, 0.7, false, 1e-7);
        lp.add_row(RowKind::ModeChoice, vec![(b, 1.0), (z, 1.0)], 1.0, 1.0);
        lp.add_row(
            RowKind::CostEpigraph,
            vec![(y, 1.0), (x, -0.3)],
            0.0,
            f64::INFINITY,
        );
        lp.add_row(
            RowKind::Obstacle,
            vec![(x, std::f64::consts::E), (b, -4.5)],
            f64::NEG_INFINITY,
            0.125,
        );
        lp.add_row(RowKind::Product, vec![(y, 1.0), (w, 1.0)], -0.5, 0.25);
        lp.add_row(
            RowKind::Arena,
            vec![(x, 1.0)],
            f64::NEG_INFINITY,
            f64::INFINITY,
        );
        lp
    }

    /// Terms in column order (MPS lists them column by column).
    fn sorted(mut lp: LinearModel) -> LinearModel {
        for r in &mut lp.rows {
            r.terms.sort_by_key(|&(j, _)| j);
        }
        lp
    }

    #[test]
    fn a_model_reads_back_as_it_was_written() {
        let lp = sample();
        let back = from_mps(&to_mps(&lp, "sample model")).expect("read");
        assert_eq!(sorted(back), sorted(lp));
    }

    #[test]
    fn a_broken_file_names_its_line() {
        let text = to_mps(&sample(), "m");
        let broken = text.replace("x1 cost", "x1 nowhere");
        let err = from_mps(&broken).expect_err("unknown row").to_string();
        assert!(err.contains("mps line") && err.contains("nowhere"), "{err}");
        let cut = &text[..text.len() / 2];
        assert!(from_mps(cut).is_err());
        assert!(from_mps(&text.replace("UP bnd x0 2.25e0", "UP bnd x0 oops")).is_err());
    }
}
