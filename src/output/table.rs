//! The two CSV tables of a run, built from the recorded samples.
//!
//! `state.csv` has exactly the columns `t, r0_x, r0_y, r0_z, quat_w, quat_x,
//! quat_y, quat_z, q_1 ... q_n, v0_x, v0_y, v0_z, w0_x, w0_y, w0_z, qd_1 ...
//! qd_n` (SPEC section 3: quat base -> inertial, v0 and w0 in base-frame
//! components), enough for outside tools to recompute momentum and energy.
//!
//! `timeseries.csv`, one row per sample:
//!
//! | columns | what |
//! |---|---|
//! | `t` | time, s |
//! | `base_dx, base_dy, base_dz` | r0(t) - r0(0), inertial, m |
//! | `base_drx, base_dry, base_drz` | rotation vector of R0(t) R0(0)^T, inertial, rad |
//! | `tip{m}_dx, _dy, _dz, _drx, _dry, _drz` | tip m's deviation from its impedance reference: position (m) and rotation vector of R_h R_ref^T (rad), inertial |
//! | `tip{m}_dx_analytic, ...` | the closed-form impedance response of the same coordinate (scenarios with tip loads only) |
//! | `tip{m}_fx, _fy, _fz, _tx, _ty, _tz` | external wrench on tip m, inertial, at the tip origin, N and N m |
//! | `q_1 ... q_n`, `tau_1 ... tau_n` | joint angles (rad), applied joint torques: controller plus open-loop loads (N m) |
//! | `base_load_fx ... base_load_tz` | external wrench on the base, base frame, at the base origin |
//! | `fb_fx ... fb_tz` | base actuator wrench Fb (thrusters), base frame |
//! | `jh_min_singular_value` | smallest singular value of Jh* (empty without a controller) |
//! | `p_x, p_y, p_z, l_x, l_y, l_z` | robot momentum, inertial; angular about the inertial origin |
//! | `impulse_x ... impulse_z, angular_impulse_x ... _z` | integrated external wrench (same frame and point) |
//!
//! A capture adds the target ([`add_target_columns`]):
//!
//! | columns | what |
//! |---|---|
//! | `target_x, target_y, target_z` | the target's centre of mass, inertial, m |
//! | `target_wx, target_wy, target_wz` | its angular velocity, inertial, deg/s |
//! | `target_rate_deg_s` | \|w\|, deg/s |

use std::io::Write;
use std::path::Path;

use spacearm_runtime::capture::target::{self, TargetState};
use spacearm_runtime::control::rotation::rotation_vector;
use spacearm_runtime::nalgebra::Matrix3;
use spacearm_runtime::scenario::{AnalyticResponse, Scenario};
use spacearm_runtime::sim::Recorder;

/// Named columns of numbers.
#[derive(Debug, Clone, Default)]
pub struct Table {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
}

impl Table {
    /// Adds a column.
    fn push(&mut self, name: impl Into<String>, values: Vec<f64>) {
        self.names.push(name.into());
        self.columns.push(values);
    }

    /// Adds one column per name, filled from `value(row, index in names)`.
    fn push_group(&mut self, names: &[String], rows: usize, mut value: impl FnMut(usize, usize) -> f64) {
        for (i, name) in names.iter().enumerate() {
            let values = (0..rows).map(|r| value(r, i)).collect();
            self.push(name.clone(), values);
        }
    }

    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
    }

    /// Column names in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// Writes the table as CSV (header line, then one line per row; NaN as
    /// an empty field: a value that does not apply). An infinite value is
    /// an error naming its column and row, and nothing is written.
    pub fn write_csv(&self, path: &Path) -> std::io::Result<()> {
        for (name, col) in self.names.iter().zip(&self.columns) {
            if let Some(r) = col.iter().position(|x| x.is_infinite()) {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    format!("column {name}, row {} is {} (the state overflowed)", r + 1, col[r]),
                ));
            }
        }
        let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
        writeln!(out, "{}", self.names.join(","))?;
        let (mut line, mut digits) = (String::new(), ryu::Buffer::new());
        for r in 0..self.rows() {
            line.clear();
            for (c, col) in self.columns.iter().enumerate() {
                if c > 0 {
                    line.push(',');
                }
                push_number(&mut line, &mut digits, col[r]);
            }
            writeln!(out, "{line}")?;
        }
        out.flush()
    }
}

/// Shortest round-trip text of `x`: plain between 1e-4 and 1e15, exponent
/// form otherwise, empty for NaN: the text of `{x}` and `{x:e}`, written by
/// `ryu` (the same shortest digits, several times faster; see the tests for
/// the last digit of a tie). `ryu` writes the plain form from 1e-5 to 1e16,
/// an integer with a `.0` that `{x}` leaves out, and the exponent form of
/// `{x:e}` outside; between, `{x:e}` itself.
fn push_number(line: &mut String, digits: &mut ryu::Buffer, x: f64) {
    use std::fmt::Write as _;
    let a = x.abs();
    if x.is_nan() {
    } else if a == 0.0 || (1e-4..1e15).contains(&a) {
        let text = digits.format_finite(x);
        line.push_str(text.strip_suffix(".0").unwrap_or(text));
    } else if !(1e-5..1e16).contains(&a) {
        line.push_str(digits.format_finite(x));
    } else {
        let _ = write!(line, "{x:e}");
    }
}

/// `prefix_1 ... prefix_n`.
fn numbered(prefix: &str, n: usize) -> Vec<String> {
    (1..=n).map(|i| format!("{prefix}_{i}")).collect()
}

/// `prefix` followed by each suffix.
fn suffixed(prefix: &str, suffixes: &[&str]) -> Vec<String> {
    suffixes.iter().map(|s| format!("{prefix}{s}")).collect()
}

const XYZ: [&str; 3] = ["_x", "_y", "_z"];
const DEVIATION: [&str; 6] = ["_dx", "_dy", "_dz", "_drx", "_dry", "_drz"];
const WRENCH: [&str; 6] = ["_fx", "_fy", "_fz", "_tx", "_ty", "_tz"];

/// `state.csv`.
pub fn state_table(rec: &Recorder) -> Table {
    let rows = rec.len();
    let n = if rows > 0 { rec.row(0).state().q().len() } else { 0 };
    let mut t = Table::default();
    t.push("t", rec.rows().map(|r| r.t()).collect());
    t.push_group(&suffixed("r0", &XYZ), rows, |r, i| rec.row(r).state().r0()[i]);
    let quat = ["quat_w", "quat_x", "quat_y", "quat_z"].map(String::from);
    t.push_group(&quat, rows, |r, i| {
        let q = rec.row(r).state().quaternion();
        [q.w, q.i, q.j, q.k][i]
    });
    t.push_group(&numbered("q", n), rows, |r, i| rec.row(r).state().q()[i]);
    t.push_group(&suffixed("v0", &XYZ), rows, |r, i| rec.row(r).state().eta()[i]);
    t.push_group(&suffixed("w0", &XYZ), rows, |r, i| rec.row(r).state().eta()[3 + i]);
    t.push_group(&numbered("qd", n), rows, |r, i| rec.row(r).state().eta()[6 + i]);
    t
}

/// `timeseries.csv`; `analytic` adds the closed-form tip response.
pub fn timeseries_table(rec: &Recorder, arms: usize, analytic: Option<&AnalyticResponse>) -> Table {
    let rows = rec.len();
    let mut t = Table::default();
    if rows == 0 {
        return t;
    }
    let first = rec.row(0).state();
    let (r00, att0) = (first.r0(), first.attitude().to_rotation_matrix().into_inner());
    let n = first.q().len();
    t.push("t", rec.rows().map(|r| r.t()).collect());
    t.push_group(&suffixed("base", &DEVIATION), rows, |r, i| {
        let s = rec.row(r).state();
        if i < 3 {
            (s.r0() - r00)[i]
        } else {
            let rel: Matrix3<f64> = s.attitude().to_rotation_matrix().into_inner() * att0.transpose();
            rotation_vector(&rel)[i - 3]
        }
    });
    for arm in 0..arms {
        let tip = format!("tip{}", arm + 1);
        t.push_group(&suffixed(&tip, &DEVIATION), rows, |r, i| rec.row(r).deviation(arm)[i]);
        if let Some(response) = analytic.map(|a| &a[arm]) {
            for (i, c) in response.iter().enumerate() {
                if let Some(c) = c {
                    let values = rec.rows().map(|r| c.at(r.t())).collect();
                    t.push(format!("{tip}{}_analytic", DEVIATION[i]), values);
                }
            }
        }
        t.push_group(&suffixed(&tip, &WRENCH), rows, |r, i| rec.row(r).tip_wrench(arm)[i]);
    }
    t.push_group(&numbered("q", n), rows, |r, i| rec.row(r).state().q()[i]);
    t.push_group(&numbered("tau", n), rows, |r, i| rec.row(r).tau()[i]);
    t.push_group(&suffixed("base_load", &WRENCH), rows, |r, i| rec.row(r).base_load()[i]);
    t.push_group(&suffixed("fb", &WRENCH), rows, |r, i| rec.row(r).base_actuator()[i]);
    t.push(
        "jh_min_singular_value",
        rec.rows().map(|r| r.min_singular_value()).collect(),
    );
    let momentum = ["p_x", "p_y", "p_z", "l_x", "l_y", "l_z"].map(String::from);
    t.push_group(&momentum, rows, |r, i| {
        let m = rec.row(r).momentum();
        if i < 3 { m.linear[i] } else { m.angular[i - 3] }
    });
    let impulse = [
        "impulse_x",
        "impulse_y",
        "impulse_z",
        "angular_impulse_x",
        "angular_impulse_y",
        "angular_impulse_z",
    ]
    .map(String::from);
    t.push_group(&impulse, rows, |r, i| {
        let (lin, ang) = rec.row(r).state().impulse();
        if i < 3 { lin[i] } else { ang[i - 3] }
    });
    t
}

/// The `timeseries.csv` columns of a study run's samples, as `spacearm
/// simulate` writes them for the same scenario (a capture's target columns
/// included; no analytic response): what `study.retain` keeps.
pub fn study_timeseries(s: &Scenario, rec: &Recorder) -> Vec<(String, Vec<f64>)> {
    let mut t = timeseries_table(rec, s.robot.arms.len(), None);
    if s.capture.is_some() {
        add_target_columns(&mut t, rec);
    }
    t.names.into_iter().zip(t.columns).collect()
}

/// The target's columns of a capture run (module docs).
pub fn add_target_columns(t: &mut Table, rec: &Recorder) {
    let target = |r: usize| TargetState::read(&rec.row(r).state().extra()[..target::STATES]);
    let rows = rec.len();
    t.push_group(&suffixed("target", &["_x", "_y", "_z"]), rows, |r, i| {
        target(r).position[i]
    });
    t.push_group(&suffixed("target", &["_wx", "_wy", "_wz"]), rows, |r, i| {
        target(r).angular_velocity()[i].to_degrees()
    });
    t.push(
        "target_rate_deg_s",
        (0..rows)
            .map(|r| target(r).angular_velocity_body.norm().to_degrees())
            .collect(),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(x: f64) -> String {
        let mut s = String::new();
        push_number(&mut s, &mut ryu::Buffer::new(), x);
        s
    }

    /// `std`'s text of `x`, as the tables wrote it before `ryu`.
    fn std_text(x: f64) -> String {
        let a = x.abs();
        if x.is_nan() {
            String::new()
        } else if a == 0.0 || (1e-4..1e15).contains(&a) {
            format!("{x}")
        } else {
            format!("{x:e}")
        }
    }

    #[test]
    fn numbers_are_short_and_round_trip() {
        for x in [0.1, -0.1, 1e-7, 3.0, 0.0, 123456.789, 1e20, -2.5e-12] {
            let s = text(x);
            assert_eq!(s.parse::<f64>().unwrap(), x, "{s}");
            assert!(s.len() <= 12, "{s}");
        }
        assert!(text(f64::NAN).is_empty());
    }

    /// The text is `std`'s (at the ends of the plain range, for integers,
    /// signed zeros, subnormals, and for random values of every magnitude,
    /// random bit patterns, and of a table's, random mantissas between 1e-6
    /// and 1e17; and 1e-300 to 1e300), except where the shortest digits tie: x halfway between
    /// two texts of the shortest length, where `ryu` takes the even last
    /// digit and `std` rounds up (about 1 in 10^4 of the random bit
    /// patterns, 3 in 10^3 of these table values, nearly all of them above
    /// 1e13, where 17 digits leave one or two decimals); both read back to x.
    #[test]
    fn numbers_are_written_as_std_writes_them() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let below = |x: f64| f64::from_bits(x.to_bits() - 1);
        let ends = [1e-5, 1e-4, 1e15, 1e16].into_iter().flat_map(|x| [x, below(x), -x]);
        let others = [
            1.0,
            -1.0,
            0.0,
            -0.0,
            5e-324,
            1e300,
            123456789012345.0,
            0.5,
            2.0f64.powi(53),
            -7e-5,
            -2.5e-12,
            1e-7,
            f64::MAX,
            f64::MIN_POSITIVE,
        ];
        let edges: Vec<f64> = ends.chain(others).collect();
        let bits: Vec<f64> = (0..200_000).map(|_| f64::from_bits(rng.random::<u64>())).collect();
        let table: Vec<f64> = (0..200_000)
            .map(|_| {
                let exponent = rng.random_range(-6.0..17.0);
                rng.random_range(-1.0..1.0) * 10f64.powf(exponent)
            })
            .collect();
        let wide: Vec<f64> = (0..100_000)
            .map(|_| rng.random_range(-1.0..1.0) * 10f64.powf(rng.random_range(-300.0..300.0)))
            .collect();
        let mut ties = 0;
        for x in edges
            .into_iter()
            .chain(bits)
            .chain(table)
            .chain(wide)
            .filter(|x| x.is_finite())
        {
            let (ours, std) = (text(x), std_text(x));
            if ours != std {
                let (a, b) = (ours.as_bytes(), std.as_bytes());
                let (last, rest) = (a.len() - 1, a.len() == b.len() && a[..a.len() - 1] == b[..b.len() - 1]);
                let tie = rest && a[last] % 2 == 0 && b[last] == a[last] + 1;
                assert!(tie && ours.parse::<f64>() == Ok(x), "{x:e}: {ours} against {std}");
                ties += 1;
            }
        }
        assert!(ties < 2_000, "{ties} ties");
    }
}
