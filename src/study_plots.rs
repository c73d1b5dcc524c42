//! The plots of a Monte-Carlo study (PNG), drawn with the figure code of
//! [`crate::output::plots`] (its bundled font, styles and layout):
//!
//! - `histograms.png`: one step histogram per metric that has values, all
//!   runs and, on top, the failed ones (of log10 of the metric when its
//!   positive values span more than three decades);
//! - `success_vs_parameters.png`: the success rate against each of the two
//!   parameters that go most with success — ranked by the absolute
//!   point-biserial correlation between the parameter and success (Pearson's
//!   r with success as 0/1; `influence` in `summary.json`) — over bins of
//!   equal counts, about ten runs each (one bin per value for parameters
//!   with few values), with the 95% Wilson interval of each bin and the runs
//!   themselves as dots at 100 (success) and 0 (failure); a positive
//!   parameter spanning more than a decade (a log-uniform draw) is plotted
//!   against its log10. The correlation sees monotonic
//!   effects; the halves' rates in `summary.json` tell the same story in
//!   plain numbers;
//! - `envelopes.png` (with `study.retain`): a panel per retained signal
//!   over time, every retained run thin and grey, the failed ones red, and
//!   over them the median and the 5-95 % band of the runs at each sample
//!   time (of the runs that reached it).

use std::path::{Path, PathBuf};

use spacearm_runtime::study::output::Retained;
use spacearm_runtime::study::stats::{Z95, percentile, wilson};
use spacearm_runtime::study::{Columns, Row, Summary};

use crate::output::plots::{Line, Panel, Series, draw};

/// Histogram of all runs, of the PNG.
pub const HISTOGRAMS: &str = "histograms.png";
/// Success rate against the most influential parameters.
pub const SUCCESS: &str = "success_vs_parameters.png";
/// The retained signals of the runs over time.
pub const ENVELOPES: &str = "envelopes.png";
/// Most bins of a success-rate curve.
const RATE_BINS: usize = 8;
/// Runs per bin of a success-rate curve, about (fewer bins for few runs).
const RUNS_PER_BIN: usize = 10;
/// Positive parameters spanning more than this ratio are plotted against
/// their logarithm (log-uniform draws).
const LOG_PARAMETER_SPAN: f64 = 10.0;

/// Draws `histograms.png` of the metrics of `rows` into `dir` (none if no
/// metric has values).
pub fn draw_histograms(dir: &Path, title: &str, columns: &Columns, rows: &[Row]) -> Result<Option<PathBuf>, String> {
    let panels: Vec<Panel> = columns
        .metrics
        .iter()
        .enumerate()
        .filter_map(|(i, name)| histogram(name, i, rows))
        .collect();
    if panels.is_empty() {
        return Ok(None);
    }
    let path = dir.join(HISTOGRAMS);
    draw(&path, &format!("{title}: metrics over {} runs", rows.len()), 2, &panels).map_err(|e| e.to_string())?;
    Ok(Some(path))
}

/// Draws `success_vs_parameters.png` into `dir` (none if no parameter
/// goes with success).
pub fn draw_success(
    dir: &Path,
    title: &str,
    columns: &Columns,
    rows: &[Row],
    summary: &Summary,
) -> Result<Option<PathBuf>, String> {
    let panels: Vec<Panel> = summary
        .most_influential(2)
        .iter()
        .filter_map(|p| {
            let i = columns.parameters.iter().position(|c| c == p)?;
            let r = summary.influence.iter().find(|x| x.parameter == *p)?.point_biserial;
            success_rate(p, i, r, rows)
        })
        .collect();
    if panels.is_empty() {
        return Ok(None);
    }
    let path = dir.join(SUCCESS);
    let heading = format!("{title}: success rate against the most influential parameters");
    draw(&path, &heading, panels.len(), &panels).map_err(|e| e.to_string())?;
    Ok(Some(path))
}

/// Draws `envelopes.png` of the retained histories `kept` (none if no run
/// was retained); `rows` says which runs failed.
pub fn draw_envelopes(dir: &Path, title: &str, kept: &Retained, rows: &[Row]) -> Result<Option<PathBuf>, String> {
    if kept.runs.iter().all(|(_, h)| h.t.is_empty()) {
        return Ok(None);
    }
    let failed = |k: usize| rows.binary_search_by_key(&k, |r| r.run).is_ok_and(|i| !rows[i].success);
    let n_failed = kept.runs.iter().filter(|(k, _)| failed(*k)).count();
    let panels: Vec<Panel> = kept
        .spec
        .signals
        .iter()
        .enumerate()
        .map(|(i, name)| envelope(name, i, kept, &failed, n_failed, i == 0))
        .collect();
    let path = dir.join(ENVELOPES);
    let heading = format!(
        "{title}: {} retained runs ({n_failed} failed), median and 5-95 % band of them all",
        kept.runs.len()
    );
    draw(&path, &heading, 2, &panels).map_err(|e| e.to_string())?;
    Ok(Some(path))
}

/// The panel of signal `i`: runs, failed runs, band and median; with a
/// legend if `legend` (the first panel's serves them all).
fn envelope(
    name: &str,
    i: usize,
    kept: &Retained,
    failed: &dyn Fn(usize) -> bool,
    n_failed: usize,
    legend: bool,
) -> Panel {
    let longest = kept
        .runs
        .iter()
        .map(|(_, h)| &h.t)
        .max_by_key(|t| t.len())
        .cloned()
        .unwrap_or_default();
    let (mut low, mut median, mut high) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..longest.len() {
        let mut at: Vec<f64> = kept
            .runs
            .iter()
            .filter_map(|(_, h)| h.values[i].get(j).copied())
            .filter(|v| v.is_finite())
            .collect();
        at.sort_by(f64::total_cmp);
        low.push(percentile(&at, 0.05));
        median.push(percentile(&at, 0.5));
        high.push(percentile(&at, 0.95));
    }
    let run = |h: &spacearm_runtime::study::retain::History, line, label: String| Series {
        name: label,
        x: h.t.clone(),
        y: h.values[i].clone(),
        line,
    };
    let named = |s: &str| if legend { s.to_string() } else { String::new() };
    let mut series = Vec::new();
    let mut first_ok = legend;
    for (_, h) in kept.runs.iter().filter(|(k, _)| !failed(*k)) {
        let label = if first_ok {
            format!("succeeded ({})", kept.runs.len() - n_failed)
        } else {
            String::new()
        };
        first_ok = false;
        series.push(run(h, Line::Faint, label));
    }
    let band_x: Vec<f64> = longest.iter().chain(longest.iter().rev()).copied().collect();
    let band_y: Vec<f64> = high.iter().chain(low.iter().rev()).copied().collect();
    series.push(Series {
        name: named("5-95 % of the runs"),
        x: band_x,
        y: band_y,
        line: Line::Band,
    });
    let mut first_failed = legend;
    for (_, h) in kept.runs.iter().filter(|(k, _)| failed(*k)) {
        let label = if first_failed {
            format!("failed ({n_failed})")
        } else {
            String::new()
        };
        first_failed = false;
        series.push(run(h, Line::Failed, label));
    }
    series.push(Series {
        name: named("median"),
        x: longest,
        y: median,
        line: Line::Solid,
    });
    Panel {
        title: name.into(),
        x_label: "time (s)".into(),
        y_label: signal_unit(name).into(),
        series,
    }
}

/// The unit of a retained signal, from its name.
fn signal_unit(name: &str) -> &'static str {
    const SUFFIXES: [(&str, &str); 12] = [
        ("_deg_s", "deg/s"),
        ("_deg", "deg"),
        ("_nm", "N m"),
        ("_n", "N"),
        ("_m", "m"),
        ("_dx", "m"),
        ("_dy", "m"),
        ("_dz", "m"),
        ("_drx", "rad"),
        ("_dry", "rad"),
        ("_drz", "rad"),
        ("_singular_value", "-"),
    ];
    const WRENCH: [(&str, &str); 6] = [
        ("_fx", "N"),
        ("_fy", "N"),
        ("_fz", "N"),
        ("_tx", "N m"),
        ("_ty", "N m"),
        ("_tz", "N m"),
    ];
    SUFFIXES
        .iter()
        .chain(&WRENCH)
        .find(|(s, _)| name.ends_with(s))
        .map_or("", |(_, u)| u)
}

/// The unit of a metric, from its name's suffix.
fn unit(metric: &str) -> &'static str {
    const SUFFIXES: [(&str, &str); 8] = [
        ("_deg_s", "deg/s"),
        ("_deg", "deg"),
        ("_nm", "N m"),
        ("_ns", "N s"),
        ("_n", "N"),
        ("_m", "m"),
        ("_s", "s"),
        ("_jh", "-"),
    ];
    SUFFIXES
        .iter()
        .find(|(s, _)| metric.ends_with(s))
        .map_or("relative", |(_, u)| u)
}

/// Bin edges over [lo, hi] for `n` values.
fn edges(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let bins = (n as f64).sqrt().ceil().clamp(5.0, 40.0) as usize;
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        (lo - 0.5 * lo.abs().max(1e-9), hi + 0.5 * hi.abs().max(1e-9))
    };
    (0..=bins).map(|b| lo + (hi - lo) * b as f64 / bins as f64).collect()
}

/// The step outline of counts over `edges`.
fn steps(name: &str, edges: &[f64], values: &[f64]) -> Series {
    let bins = edges.len() - 1;
    let (lo, width) = (edges[0], edges[1] - edges[0]);
    let mut counts = vec![0.0; bins];
    for v in values {
        counts[(((v - lo) / width) as usize).min(bins - 1)] += 1.0;
    }
    let (mut x, mut y) = (vec![edges[0]], vec![0.0]);
    for (b, c) in counts.iter().enumerate() {
        x.extend([edges[b], edges[b + 1]]);
        y.extend([*c, *c]);
    }
    x.push(edges[bins]);
    y.push(0.0);
    Series {
        name: name.into(),
        x,
        y,
        line: Line::Solid,
    }
}

/// Positive values spanning more than this ratio are binned by their logarithm.
const LOG_SPAN: f64 = 1e3;

fn histogram(name: &str, i: usize, rows: &[Row]) -> Option<Panel> {
    let mut all: Vec<f64> = rows.iter().filter_map(|r| r.finite_metric(i)).collect();
    let mut failed: Vec<f64> = rows
        .iter()
        .filter(|r| !r.success)
        .filter_map(|r| r.finite_metric(i))
        .collect();
    let lo = all.iter().copied().reduce(f64::min)?;
    let hi = all.iter().copied().fold(lo, f64::max);
    let log = lo > 0.0 && hi / lo > LOG_SPAN;
    let (lo, hi) = if log {
        for v in all.iter_mut().chain(failed.iter_mut()) {
            *v = v.log10();
        }
        (lo.log10(), hi.log10())
    } else {
        (lo, hi)
    };
    let e = edges(lo, hi, all.len());
    let mut series = vec![steps(&format!("all runs ({})", all.len()), &e, &all)];
    if !failed.is_empty() {
        series.push(steps(&format!("failed runs ({})", failed.len()), &e, &failed));
    }
    let x_label = if log {
        format!("log10 {name} ({})", unit(name))
    } else {
        format!("{name} ({})", unit(name))
    };
    Some(Panel {
        title: name.into(),
        x_label,
        y_label: "runs".into(),
        series,
    })
}

/// Groups of (value, success): one per value for few distinct values,
/// else groups of equal counts in value order, about `RUNS_PER_BIN` runs
/// each (2 to `RATE_BINS` groups).
fn bins(mut pairs: Vec<(f64, bool)>) -> Vec<Vec<(f64, bool)>> {
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut distinct: Vec<f64> = pairs.iter().map(|p| p.0).collect();
    distinct.dedup();
    let groups = (pairs.len() / RUNS_PER_BIN).clamp(2, RATE_BINS);
    if distinct.len() <= groups {
        return distinct
            .iter()
            .map(|v| pairs.iter().filter(|p| p.0 == *v).copied().collect())
            .collect();
    }
    let n = pairs.len();
    (0..groups)
        .map(|b| pairs[b * n / groups..(b + 1) * n / groups].to_vec())
        .filter(|g| !g.is_empty())
        .collect()
}

fn success_rate(name: &str, i: usize, r: Option<f64>, rows: &[Row]) -> Option<Panel> {
    let mut pairs: Vec<(f64, bool)> = rows
        .iter()
        .filter(|row| row.parameters[i].is_finite())
        .map(|row| (row.parameters[i], row.success))
        .collect();
    let lo = pairs.iter().map(|p| p.0).reduce(f64::min)?;
    let hi = pairs.iter().map(|p| p.0).fold(lo, f64::max);
    let log = lo > 0.0 && hi / lo > LOG_PARAMETER_SPAN;
    if log {
        pairs.iter_mut().for_each(|p| p.0 = p.0.log10());
    }
    let runs = Series {
        name: "runs (100: success, 0: failure)".into(),
        x: pairs.iter().map(|p| p.0).collect(),
        y: pairs.iter().map(|p| if p.1 { 100.0 } else { 0.0 }).collect(),
        line: Line::Points,
    };
    let (mut x, mut rate, mut low, mut high) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for g in bins(pairs) {
        let k = g.iter().filter(|p| p.1).count();
        let (lo, hi) = wilson(k, g.len(), Z95);
        x.push(g.iter().map(|p| p.0).sum::<f64>() / g.len() as f64);
        rate.push(100.0 * k as f64 / g.len() as f64);
        low.push(100.0 * lo);
        high.push(100.0 * hi);
    }
    let series = |name: &str, y: Vec<f64>, line| Series {
        name: name.into(),
        x: x.clone(),
        y,
        line,
    };
    let r = r.map_or("r undefined: success is constant".to_string(), |r| {
        format!("point-biserial r = {r:.3}")
    });
    Some(Panel {
        title: format!("{name} ({r})"),
        x_label: if log {
            format!("log10 {name} (bin mean)")
        } else {
            format!("{name} (bin mean)")
        },
        y_label: "success rate (%)".into(),
        series: vec![
            series("success rate", rate, Line::Solid),
            series("Wilson 95% low", low, Line::Reference),
            series("Wilson 95% high", high, Line::Reference),
            runs,
        ],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histograms_count_every_value_once() {
        let e = edges(0.0, 1.0, 100);
        assert_eq!(e.len(), 11);
        let s = steps("x", &e, &[0.0, 0.05, 0.5, 1.0, 1.0]);
        let counts: Vec<f64> = s.y.iter().skip(1).step_by(2).copied().collect();
        assert_eq!(counts.iter().sum::<f64>(), 5.0);
        assert_eq!((counts[0], counts[5], counts[9]), (2.0, 1.0, 2.0));
        assert!(edges(3.0, 3.0, 1).windows(2).all(|w| w[1] > w[0]));
    }

    #[test]
    fn success_bins_follow_the_values() {
        let few: Vec<(f64, bool)> = (0..30u32).map(|k| ((k % 3) as f64, k.is_multiple_of(2))).collect();
        assert_eq!(bins(few).iter().map(Vec::len).collect::<Vec<_>>(), [10, 10, 10]);
        let many: Vec<(f64, bool)> = (0..80).map(|k| (k as f64 * 0.37 % 5.0, true)).collect();
        let b = bins(many);
        assert_eq!(b.len(), RATE_BINS);
        assert!(b.iter().all(|g| g.len() == 10));
        // 16 runs: two bins of 8, not eight of 2.
        let sixteen: Vec<(f64, bool)> = (0..16).map(|k| (k as f64, k % 3 == 0)).collect();
        assert_eq!(bins(sixteen).iter().map(Vec::len).collect::<Vec<_>>(), [8, 8]);
        assert!(b.windows(2).all(|w| w[0].last().unwrap().0 <= w[1][0].0));
        assert_eq!(unit("final_target_rate_deg_s"), "deg/s");
        assert_eq!(unit("peak_contact_torque_nm"), "N m");
        assert_eq!(unit("momentum_error"), "relative");
    }

    #[test]
    fn log_uniform_parameters_are_plotted_against_their_logarithm() {
        let rows: Vec<Row> = (0..40)
            .map(|k| Row {
                run: k,
                parameters: vec![0.001 * 1.2f64.powi(k as i32), k as f64],
                success: k % 2 == 0,
                reason: String::new(),
                metrics: vec![],
            })
            .collect();
        let log = success_rate("noise", 0, Some(0.1), &rows).unwrap();
        assert!(log.x_label.starts_with("log10 noise"), "{}", log.x_label);
        let runs = log.series.last().unwrap();
        assert_eq!(runs.x.len(), 40);
        assert!((runs.x[0] - (-3.0)).abs() < 1e-12);
        let linear = success_rate("count", 1, Some(0.1), &rows).unwrap();
        assert!(linear.x_label.starts_with("count"), "{}", linear.x_label);
    }
}
