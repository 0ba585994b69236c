//! A 2-D efficiency map over (shaft speed, torque) with bilinear interpolation.
//!
//! # CSV formats
//! Both formats describe a full rectangular grid; every cell must be present ("no holes").
//!
//! * **Long format**: a header `speed_rpm,torque_nm,efficiency` and one row per grid point,
//!   in any order. Efficiency is a fraction in [0.001, 1] (`crate::bounds::MAP_EFFICIENCY`).
//! * **Grid format**: the first header cell is `torque_nm\speed_rpm` (or `torque_nm/speed_rpm`),
//!   the other header cells are the speed axis in rpm; each following row starts with a torque
//!   in N·m followed by the efficiencies at each speed.
//!
//! Torque is the magnitude of shaft torque: a generating (braking) map is indexed by |torque|.
//! Axes must be finite and strictly increasing, with at least two points each.

use crate::error::LoadError;
use crate::table::{Col, Table, TableError};

/// Efficiency over a rectangular (speed, torque) grid. Built only through [`EfficiencyMap::new`]
/// or the parsers, so every instance is valid.
#[derive(Debug, Clone, PartialEq)]
pub struct EfficiencyMap {
    speed_rpm: Vec<f64>,
    torque_nm: Vec<f64>,
    /// Row-major: `efficiency[it * speed_rpm.len() + is]`.
    efficiency: Vec<f64>,
    /// The four corners of each cell, `[e(it, is), e(it, is + 1), e(it + 1, is), e(it + 1,
    /// is + 1)]` at `cells[it * (speed_rpm.len() - 1) + is]`: a lookup reads one place.
    cells: Vec<[f64; 4]>,
    speed_index: AxisIndex,
    torque_index: AxisIndex,
}

/// Constant-time cell search on a strictly increasing axis: buckets narrower than the
/// narrowest cell, each holding the index of the cell its left edge falls in and that cell's
/// upper edge, so a lookup is one product, one load and one comparison (a bucket holds at
/// most one edge, checked when the index is built). Falls back to binary search when an axis
/// would need too many buckets.
#[derive(Debug, Clone, PartialEq)]
struct AxisIndex {
    origin: f64,
    inv_width: f64,
    buckets: Vec<Bucket>,
    /// `1 / (axis[i + 1] - axis[i])` for every cell.
    inv_cell: Vec<f64>,
}

/// One bucket of an [`AxisIndex`]: the cell its left edge falls in and the edge above which a
/// point of the bucket is in the next cell (infinite when the cell is the last).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Bucket {
    next_edge: f64,
    cell: u32,
}

impl AxisIndex {
    const MAX_BUCKETS: f64 = 200_000.0;

    fn new(axis: &[f64]) -> Self {
        let n = axis.len();
        let (lo, hi) = (axis[0], axis[n - 1]);
        let min_cell = axis
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        let inv_cell = axis.windows(2).map(|w| 1.0 / (w[1] - w[0])).collect();
        let binary = |inv_cell| Self {
            origin: lo,
            inv_width: 0.0,
            buckets: Vec::new(),
            inv_cell,
        };
        let buckets = ((hi - lo) / min_cell).ceil();
        if !(buckets.is_finite() && buckets <= Self::MAX_BUCKETS) {
            return binary(inv_cell);
        }
        let nb = buckets as usize + 1;
        let inv_width = nb as f64 / (hi - lo);
        // Room left for rounding between a bucket's right end and the edge after next.
        let slack = 1e-9 * (hi - lo);
        let mut table = Vec::with_capacity(nb);
        for b in 0..nb {
            let left = lo + b as f64 / inv_width;
            let right = lo + (b + 1) as f64 / inv_width;
            let cell = (axis.partition_point(|&a| a <= left).saturating_sub(1)).min(n - 2);
            if cell + 2 < n && axis[cell + 2] <= right + slack {
                // Two edges in one bucket (cannot happen with buckets narrower than every
                // cell, short of rounding): search instead of stepping more than once.
                return binary(inv_cell);
            }
            let next_edge = if cell + 2 < n {
                axis[cell + 1]
            } else {
                f64::INFINITY
            };
            table.push(Bucket {
                next_edge,
                cell: cell as u32,
            });
        }
        Self {
            origin: lo,
            inv_width,
            buckets: table,
            inv_cell,
        }
    }
}

/// The corners of every cell of a row-major grid of `ns` speeds ([`EfficiencyMap::cells`]).
fn cells_of(efficiency: &[f64], ns: usize) -> Vec<[f64; 4]> {
    let rows: Vec<&[f64]> = efficiency.chunks_exact(ns).collect();
    rows.windows(2)
        .flat_map(|r| {
            let (lo, hi) = (r[0], r[1]);
            (0..ns - 1).map(move |is| [lo[is], lo[is + 1], hi[is], hi[is + 1]])
        })
        .collect()
}

fn map_err(source_name: &str, line: usize, reason: impl Into<String>) -> LoadError {
    LoadError::Map {
        source_name: source_name.to_string(),
        line,
        reason: reason.into(),
    }
}

fn check_axis(source_name: &str, name: &str, axis: &[f64]) -> Result<(), LoadError> {
    if axis.len() < 2 {
        return Err(map_err(
            source_name,
            0,
            format!("{name} axis needs at least 2 points, has {}", axis.len()),
        ));
    }
    for (i, w) in axis.windows(2).enumerate() {
        if !w[0].is_finite() || !w[1].is_finite() {
            return Err(map_err(
                source_name,
                0,
                format!("{name} axis has a non-finite value"),
            ));
        }
        if w[1] <= w[0] {
            return Err(map_err(
                source_name,
                0,
                format!(
                    "{name} axis is not strictly increasing: {} then {} (points {} and {})",
                    w[0],
                    w[1],
                    i + 1,
                    i + 2
                ),
            ));
        }
    }
    if axis[0] < 0.0 {
        return Err(map_err(
            source_name,
            0,
            format!("{name} axis starts below zero ({})", axis[0]),
        ));
    }
    Ok(())
}

/// Lower cell index and fraction along one axis, clamped to the axis range.
#[inline(always)]
fn locate(axis: &[f64], index: &AxisIndex, x: f64) -> (usize, f64) {
    let n = axis.len();
    if x <= axis[0] {
        return (0, 0.0);
    }
    if x >= axis[n - 1] {
        return (n - 2, 1.0);
    }
    let i = if n == 2 {
        // A single cell: nothing to search.
        0
    } else if index.buckets.is_empty() {
        // First index with axis[i] > x, minus one: the cell's lower corner.
        (axis.partition_point(|&a| a <= x) - 1).min(n - 2)
    } else {
        // `x` is inside the axis, so the bucket is in [0, buckets] (at most MAX_BUCKETS):
        // a conversion to `u32` is exact and, unlike one to `usize`, a single instruction's
        // work on x86-64 without AVX-512.
        let b = ((x - index.origin) * index.inv_width) as u32 as usize;
        let k = index.buckets[b.min(index.buckets.len() - 1)];
        // At most one edge lies in a bucket (`AxisIndex::new`): past it, the next cell.
        k.cell as usize + usize::from(k.next_edge <= x)
    };
    (i, (x - axis[i]) * index.inv_cell[i])
}

impl EfficiencyMap {
    /// Build a map from its axes and row-major efficiencies (`efficiency[it * n_speed + is]`).
    ///
    /// ```
    /// use evenergy::powertrain::EfficiencyMap;
    /// let m = EfficiencyMap::new(vec![0.0, 1000.0], vec![0.0, 100.0], vec![0.8, 0.9, 0.85, 0.95], "doc").unwrap();
    /// assert!((m.efficiency(500.0, 50.0) - 0.875).abs() < 1e-12);
    /// ```
    pub fn new(
        speed_rpm: Vec<f64>,
        torque_nm: Vec<f64>,
        efficiency: Vec<f64>,
        source_name: &str,
    ) -> Result<Self, LoadError> {
        check_axis(source_name, "speed_rpm", &speed_rpm)?;
        check_axis(source_name, "torque_nm", &torque_nm)?;
        let expected = speed_rpm.len().saturating_mul(torque_nm.len());
        if expected > crate::bounds::MAX_MAP_CELLS {
            return Err(map_err(
                source_name,
                0,
                format!(
                    "grid of {} speeds x {} torques has more than {} points",
                    speed_rpm.len(),
                    torque_nm.len(),
                    crate::bounds::MAX_MAP_CELLS
                ),
            ));
        }
        for (name, axis, max) in [
            ("speed_rpm", &speed_rpm, crate::bounds::MOTOR_SPEED_RPM.max),
            ("torque_nm", &torque_nm, crate::bounds::MOTOR_TORQUE_NM.max),
        ] {
            let last = axis[axis.len() - 1];
            if last > max {
                return Err(map_err(
                    source_name,
                    0,
                    format!("{name} axis reaches {last}, beyond any motor's {max}"),
                ));
            }
        }
        if efficiency.len() != expected {
            return Err(map_err(
                source_name,
                0,
                format!(
                    "grid has {} values, expected {} ({} speeds x {} torques)",
                    efficiency.len(),
                    expected,
                    speed_rpm.len(),
                    torque_nm.len()
                ),
            ));
        }
        for (k, &e) in efficiency.iter().enumerate() {
            if !crate::bounds::MAP_EFFICIENCY.contains(e) {
                let (it, is) = (k / speed_rpm.len(), k % speed_rpm.len());
                return Err(map_err(
                    source_name,
                    0,
                    format!(
                        "efficiency {} at {} rpm, {} N·m is not a fraction in [0.001, 1] (a motor converting less than 0.1 % is not running)",
                        e, speed_rpm[is], torque_nm[it]
                    ),
                ));
            }
        }
        Ok(Self {
            cells: cells_of(&efficiency, speed_rpm.len()),
            speed_index: AxisIndex::new(&speed_rpm),
            torque_index: AxisIndex::new(&torque_nm),
            speed_rpm,
            torque_nm,
            efficiency,
        })
    }

    /// A map with the same efficiency everywhere on `[0, max_speed_rpm] x [0, max_torque_nm]`.
    pub fn constant(
        efficiency: f64,
        max_speed_rpm: f64,
        max_torque_nm: f64,
        source_name: &str,
    ) -> Result<Self, LoadError> {
        Self::new(
            vec![0.0, max_speed_rpm],
            vec![0.0, max_torque_nm],
            vec![efficiency; 4],
            source_name,
        )
    }

    /// A 2 x 2 map at `efficiency` over [0, 1] rpm x [0, 1] N·m, for a generator whose input
    /// was checked elsewhere and cannot fail (never exposed as a loaded map).
    pub(crate) fn flat_floor(efficiency: f64) -> Self {
        let e = if efficiency > 0.0 && efficiency <= 1.0 {
            efficiency
        } else {
            1.0
        };
        let axis = || vec![0.0, 1.0];
        Self {
            speed_index: AxisIndex::new(&axis()),
            torque_index: AxisIndex::new(&axis()),
            speed_rpm: axis(),
            torque_nm: axis(),
            efficiency: vec![e; 4],
            cells: vec![[e; 4]],
        }
    }

    /// Speed axis, rpm.
    pub fn speed_axis_rpm(&self) -> &[f64] {
        &self.speed_rpm
    }

    /// Torque axis, N·m.
    pub fn torque_axis_nm(&self) -> &[f64] {
        &self.torque_nm
    }

    /// Stored efficiency at grid indices (torque index, speed index).
    pub fn at_index(&self, torque_index: usize, speed_index: usize) -> f64 {
        self.efficiency[torque_index * self.speed_rpm.len() + speed_index]
    }

    /// Bilinear interpolation at (speed, |torque|). Points beyond the grid take the value at
    /// the nearest grid edge; whether a point is inside the motor's envelope is decided by
    /// [`crate::powertrain::Motor`], which reports it.
    #[inline(always)]
    pub fn efficiency(&self, speed_rpm: f64, torque_nm: f64) -> f64 {
        let ns = self.speed_rpm.len();
        let (is, fs) = locate(&self.speed_rpm, &self.speed_index, speed_rpm.abs());
        let (it, ft) = locate(&self.torque_nm, &self.torque_index, torque_nm.abs());
        let [e00, e01, e10, e11] = self.cells[it * (ns - 1) + is];
        let lo = e00 + (e01 - e00) * fs;
        let hi = e10 + (e11 - e10) * fs;
        lo + (hi - lo) * ft
    }

    /// The speed cell of `speed_rpm` (its lower index and the fraction along it), as
    /// [`efficiency`](Self::efficiency) finds it: a prepared cycle computes it once per step
    /// and hands it to [`efficiency_in_speed_cell`](Self::efficiency_in_speed_cell).
    #[inline]
    pub(crate) fn speed_cell(&self, speed_rpm: f64) -> (usize, f64) {
        locate(&self.speed_rpm, &self.speed_index, speed_rpm.abs())
    }

    /// [`efficiency`](Self::efficiency) with the speed cell already found (`speed_cell`):
    /// the same arithmetic, so the same value to the last bit.
    #[inline(always)]
    pub(crate) fn efficiency_in_speed_cell(&self, is: usize, fs: f64, torque_nm: f64) -> f64 {
        let ns = self.speed_rpm.len();
        let (it, ft) = locate(&self.torque_nm, &self.torque_index, torque_nm.abs());
        let [e00, e01, e10, e11] = self.cells[it * (ns - 1) + is];
        let lo = e00 + (e01 - e00) * fs;
        let hi = e10 + (e11 - e10) * fs;
        lo + (hi - lo) * ft
    }

    /// Largest stored efficiency and where it is: (efficiency, speed rpm, torque N·m).
    pub fn peak(&self) -> (f64, f64, f64) {
        let ns = self.speed_rpm.len();
        let mut best = (0.0, 0.0, 0.0);
        for (k, &e) in self.efficiency.iter().enumerate() {
            if e > best.0 {
                best = (e, self.speed_rpm[k % ns], self.torque_nm[k / ns]);
            }
        }
        best
    }

    /// Parse either CSV format (see the module docs). `source_name` is used in errors.
    ///
    /// The text is read by the crate's one CSV layer, so a UTF-8 byte-order mark, quoted
    /// cells, spaces around cells, empty lines and `#` comment lines are accepted.
    pub fn from_csv_str(text: &str, source_name: &str) -> Result<Self, LoadError> {
        let mut table = Table::open(source_name, text)?;
        let headers = table.headers().to_vec();
        let line = table.header_line();
        let Some(first) = headers.first().filter(|h| !h.is_empty()) else {
            return Err(map_err(source_name, 0, "the file is empty"));
        };
        if first.eq_ignore_ascii_case("torque_nm\\speed_rpm")
            || first.eq_ignore_ascii_case("torque_nm/speed_rpm")
        {
            return Self::from_grid(table, &headers, source_name);
        }
        let col = |name: &str| {
            let index = headers.iter().position(|c| c.eq_ignore_ascii_case(name))?;
            Some(Col {
                index,
                header: headers[index].clone(),
            })
        };
        let (Some(cs), Some(ct), Some(ce)) =
            (col("speed_rpm"), col("torque_nm"), col("efficiency"))
        else {
            let mut found = headers
                .iter()
                .take(20)
                .map(|h| format!("`{}`", crate::files::clip(h)))
                .collect::<Vec<_>>()
                .join(", ");
            if headers.len() > 20 {
                found.push_str(&format!(" and {} more", headers.len() - 20));
            }
            return Err(map_err(
                source_name,
                line as usize,
                format!(
                    "header must be `speed_rpm,torque_nm,efficiency` (long format) or start with \
                     `torque_nm\\speed_rpm` (grid format); found {found}"
                ),
            ));
        };
        let mut points = Vec::new();
        let mut rec = csv::StringRecord::new();
        while let Some(line) = table.next_row(&mut rec)? {
            points.push((
                table.required(&rec, line, &cs)?,
                table.required(&rec, line, &ct)?,
                efficiency_cell(&table, &rec, line, &ce)?,
                line as usize,
            ));
        }
        let mut speeds: Vec<f64> = points.iter().map(|p| p.0).collect();
        let mut torques: Vec<f64> = points.iter().map(|p| p.1).collect();
        speeds.sort_by(f64::total_cmp);
        speeds.dedup();
        torques.sort_by(f64::total_cmp);
        torques.dedup();
        let ns = speeds.len();
        let mut values = vec![f64::NAN; ns * torques.len()];
        for &(s, t, e, no) in &points {
            let is = speeds.partition_point(|&x| x < s);
            let it = torques.partition_point(|&x| x < t);
            let slot = &mut values[it * ns + is];
            if !slot.is_nan() {
                return Err(map_err(
                    source_name,
                    no,
                    format!("duplicate point at {s} rpm, {t} N·m"),
                ));
            }
            *slot = e;
        }
        if let Some(k) = values.iter().position(|v| v.is_nan()) {
            return Err(map_err(
                source_name,
                0,
                format!(
                    "hole in the grid: no value at {} rpm, {} N·m",
                    speeds[k % ns],
                    torques[k / ns]
                ),
            ));
        }
        Self::new(speeds, torques, values, source_name)
    }

    /// The grid format: speeds in the header after the corner cell, one row per torque.
    fn from_grid(
        mut table: Table<'_>,
        headers: &[String],
        source_name: &str,
    ) -> Result<Self, LoadError> {
        let header_line = table.header_line();
        let mut speeds = Vec::with_capacity(headers.len().saturating_sub(1));
        for (index, h) in headers.iter().enumerate().skip(1) {
            let col = Col {
                index,
                header: h.clone(),
            };
            match h.parse::<f64>() {
                Ok(v) if v.is_finite() => speeds.push(v),
                _ => {
                    let reason = "is not a speed in rpm (a finite number)";
                    return Err(table.bad(header_line, &col, h, reason).into());
                }
            }
        }
        if let Some(w) = speeds.windows(2).position(|w| w[1] <= w[0]) {
            return Err(map_err(
                source_name,
                header_line as usize,
                format!(
                    "speed_rpm axis is not strictly increasing: {} then {} (columns {} and {})",
                    speeds[w],
                    speeds[w + 1],
                    w + 2,
                    w + 3
                ),
            ));
        }
        let torque_col = Col {
            index: 0,
            header: headers[0].clone(),
        };
        let mut torques: Vec<f64> = Vec::new();
        let mut values = Vec::new();
        let mut rec = csv::StringRecord::new();
        while let Some(line) = table.next_row(&mut rec)? {
            let t = table.required(&rec, line, &torque_col)?;
            if let Some(&previous) = torques.last() {
                if t <= previous {
                    return Err(map_err(
                        source_name,
                        line as usize,
                        format!("torque_nm axis is not strictly increasing: {previous} then {t}"),
                    ));
                }
            }
            torques.push(t);
            for (index, h) in headers.iter().enumerate().skip(1) {
                let col = Col {
                    index,
                    header: h.clone(),
                };
                values.push(efficiency_cell(&table, &rec, line, &col)?);
            }
        }
        Self::new(speeds, torques, values, source_name)
    }

    /// Write the map in long format (`speed_rpm,torque_nm,efficiency`), torque-major.
    pub fn to_csv_string(&self) -> String {
        let mut s = String::from("speed_rpm,torque_nm,efficiency\n");
        for (it, t) in self.torque_nm.iter().enumerate() {
            for (is, n) in self.speed_rpm.iter().enumerate() {
                s.push_str(&format!("{n},{t},{:.6}\n", self.at_index(it, is)));
            }
        }
        s
    }
}

/// An efficiency cell: a fraction in [0.001, 1] ([`crate::bounds::MAP_EFFICIENCY`]).
fn efficiency_cell(
    table: &Table<'_>,
    rec: &csv::StringRecord,
    line: u64,
    col: &Col,
) -> Result<f64, TableError> {
    let e = table.required(rec, line, col)?;
    if crate::bounds::MAP_EFFICIENCY.contains(e) {
        Ok(e)
    } else {
        let cell = rec.get(col.index).unwrap_or("");
        Err(table.bad(
            line,
            col,
            cell,
            "is not an efficiency (a fraction in [0.001, 1])",
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn sample() -> EfficiencyMap {
        EfficiencyMap::new(
            vec![0.0, 500.0, 1600.0],
            vec![0.0, 100.0, 400.0, 1250.0],
            (0..12).map(|k| 0.5 + 0.04 * k as f64).collect(),
            "test",
        )
        .unwrap()
    }

    #[test]
    fn identity_at_every_grid_point() {
        let m = sample();
        for (it, &t) in m.torque_axis_nm().iter().enumerate() {
            for (is, &n) in m.speed_axis_rpm().iter().enumerate() {
                assert_relative_eq!(m.efficiency(n, t), m.at_index(it, is), max_relative = 1e-15);
            }
        }
    }

    #[test]
    fn long_and_grid_round_trip() {
        let m = sample();
        let back = EfficiencyMap::from_csv_str(&m.to_csv_string(), "rt").unwrap();
        assert_eq!(m.speed_axis_rpm(), back.speed_axis_rpm());
        for (a, b) in m.efficiency.iter().zip(&back.efficiency) {
            assert_relative_eq!(*a, *b, epsilon = 1e-6);
        }
        let grid = "torque_nm\\speed_rpm,0,1000\n0,0.5,0.6\n100,0.7,0.9\n";
        let g = EfficiencyMap::from_csv_str(grid, "grid").unwrap();
        assert_relative_eq!(g.efficiency(500.0, 50.0), 0.675, max_relative = 1e-12);
    }

    #[test]
    fn rejects_bad_maps() {
        let unsorted = EfficiencyMap::new(vec![0.0, 2.0, 1.0], vec![0.0, 1.0], vec![0.5; 6], "u");
        assert!(unsorted
            .unwrap_err()
            .to_string()
            .contains("not strictly increasing"));
        let over = EfficiencyMap::new(
            vec![0.0, 1.0],
            vec![0.0, 1.0],
            vec![0.5, 0.5, 1.3, 0.5],
            "o",
        );
        assert!(over.unwrap_err().to_string().contains("1.3"));
        let hole = "speed_rpm,torque_nm,efficiency\n0,0,0.5\n1,0,0.5\n0,1,0.5\n";
        let err = EfficiencyMap::from_csv_str(hole, "h.csv")
            .unwrap_err()
            .to_string();
        assert!(err.contains("hole"), "{err}");
        let nan = "speed_rpm,torque_nm,efficiency\n0,0,NaN\n";
        let err = EfficiencyMap::from_csv_str(nan, "n.csv")
            .unwrap_err()
            .to_string();
        assert!(err.contains("line 2"), "{err}");
    }

    /// The shipped map with a byte-order mark and every header cell quoted.
    fn quirky(text: &str) -> String {
        let mut lines = text.splitn(2, '\n');
        let header = lines.next().unwrap_or("");
        let quoted: Vec<String> = header
            .split(',')
            .map(|h| format!("\"{}\"", h.trim()))
            .collect();
        format!(
            "\u{feff}{}\n{}",
            quoted.join(","),
            lines.next().unwrap_or("")
        )
    }

    #[test]
    fn bom_and_quoted_header_give_the_same_map() {
        for name in ["motors/pd18-braking.csv", "motors/leaf-em61-motoring.csv"] {
            let text = crate::catalog::file(name).unwrap();
            let plain = EfficiencyMap::from_csv_str(text, name).unwrap();
            let odd = EfficiencyMap::from_csv_str(&quirky(text), name).unwrap();
            assert_eq!(plain, odd, "{name}");
        }
        let grid = "torque_nm\\speed_rpm,0,1000\n0,0.5,0.6\n100,0.7,0.9\n";
        let plain = EfficiencyMap::from_csv_str(grid, "grid").unwrap();
        let odd = EfficiencyMap::from_csv_str(&quirky(grid), "grid").unwrap();
        assert_eq!(plain, odd);
    }

    #[test]
    fn cell_errors_name_the_real_line_and_column() {
        let text = "# a map\nspeed_rpm,torque_nm,efficiency\n\n0,0,0.5\n# note\n1,0,1.5\n";
        let err = EfficiencyMap::from_csv_str(text, "m.csv")
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("m.csv: line 6, column 3 (`efficiency`): value `1.5`"),
            "{err}"
        );
        let grid = "torque_nm\\speed_rpm,0,fast\n0,0.5,0.6\n";
        let err = EfficiencyMap::from_csv_str(grid, "g.csv")
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("g.csv: line 1, column 3"), "{err}");
        let short = "speed_rpm,torque_nm,efficiency\n0,0,0.5\n1,0\n";
        let err = EfficiencyMap::from_csv_str(short, "s.csv")
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("s.csv: line 3: malformed CSV"), "{err}");
        // A problem of the whole file names no line (never "line 0").
        let hole = "speed_rpm,torque_nm,efficiency\n0,0,0.5\n1,0,0.5\n0,1,0.5\n";
        let err = EfficiencyMap::from_csv_str(hole, "h.csv")
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("h.csv: hole in the grid"), "{err}");
    }

    #[test]
    fn shipped_maps_search_their_axes_by_bucket() {
        for name in crate::vehicle::builtin_vehicles() {
            let v = crate::vehicle::load_vehicle(name).unwrap();
            let m = &v.powertrain.motor;
            for map in [m.motoring(), m.generating()] {
                for (what, axis, index) in [
                    ("speed", map.speed_axis_rpm(), &map.speed_index),
                    ("torque", map.torque_axis_nm(), &map.torque_index),
                ] {
                    assert!(
                        axis.len() == 2 || !index.buckets.is_empty(),
                        "{name}: {what} axis falls back to binary search"
                    );
                }
            }
        }
    }

    proptest::proptest! {
        #[test]
        fn bucket_search_finds_the_same_cell_as_binary_search(
            steps in proptest::collection::vec(0.01f64..50.0, 1..40),
            frac in 0.0f64..1.0,
        ) {
            let mut axis = vec![0.0];
            for d in &steps {
                let last = axis[axis.len() - 1];
                axis.push(last + d);
            }
            let x = frac * axis[axis.len() - 1];
            let fast = locate(&axis, &AxisIndex::new(&axis), x);
            let mut linear = AxisIndex::new(&axis);
            linear.buckets.clear();
            let slow = locate(&axis, &linear, x);
            proptest::prop_assert_eq!(fast.0, slow.0);
            proptest::prop_assert!((fast.1 - slow.1).abs() < 1e-12);
        }

        #[test]
        fn interpolation_stays_within_cell_corners(s in 0.0f64..1600.0, t in 0.0f64..1250.0) {
            let m = sample();
            let (is, _) = locate(m.speed_axis_rpm(), &m.speed_index, s);
            let (it, _) = locate(m.torque_axis_nm(), &m.torque_index, t);
            let corners = [m.at_index(it, is), m.at_index(it, is + 1), m.at_index(it + 1, is), m.at_index(it + 1, is + 1)];
            let lo = corners.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = corners.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let e = m.efficiency(s, t);
            proptest::prop_assert!(e >= lo - 1e-12 && e <= hi + 1e-12);
        }
    }
}
