//! Error statistics of `cafesim validate`: the median of the signed errors, the median and the 90th
//! percentile of the absolute errors, overall and by group (vehicle type, transmission family,
//! induction, displacement band, power-to-weight band).
//!
//! Definitions: the median of n sorted values is the middle one (n odd) or the mean of the two
//! middle ones (n even); the p-th percentile is the nearest rank, the ⌈p·n/100⌉-th smallest value
//! (1-based), so P90 of 10 values is the 9th and of 11 values the 10th. Bands: displacement
//! ≤ 1.6, (1.6, 2.1], (2.1, 2.6], (2.6, 3.7], (3.7, 5.0], > 5.0 L; power to weight in hp per
//! 1000 lb ETW < 50, [50, 65), [65, 85), ≥ 85 (shown as `>85`).

use serde::Serialize;

/// Median of `v` (None when empty).
pub fn median(v: &[f64]) -> Option<f64> {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(s[n / 2]),
        _ => Some(0.5 * (s[n / 2 - 1] + s[n / 2])),
    }
}

/// Nearest-rank percentile `p` (0 < p ≤ 100) of `v`: the ⌈p·n/100⌉-th smallest value.
pub fn percentile(v: &[f64], p: f64) -> Option<f64> {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n == 0 || !(p > 0.0 && p <= 100.0) {
        return None;
    }
    let rank = (p / 100.0 * n as f64).ceil() as usize;
    Some(s[rank.clamp(1, n) - 1])
}

/// The three figures of one error column (%).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ErrorStats {
    /// Median of the signed errors.
    pub median_signed: f64,
    /// Median of the absolute errors.
    pub median_abs: f64,
    /// 90th percentile (nearest rank) of the absolute errors.
    pub p90_abs: f64,
}

impl ErrorStats {
    /// The figures of `errors` (None when empty).
    pub fn of(errors: &[f64]) -> Option<Self> {
        let abs: Vec<f64> = errors.iter().map(|e| e.abs()).collect();
        Some(Self {
            median_signed: median(errors)?,
            median_abs: median(&abs)?,
            p90_abs: percentile(&abs, 90.0)?,
        })
    }
}

/// What a vehicle contributes to the statistics: its errors and the attributes it is grouped by.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// City (FTP), highway (HWFET) and combined errors (%).
    pub errors: [f64; 3],
    /// `car` or `truck`.
    pub vehicle_type: String,
    /// `automatic`, `dct`, `cvt` or `manual`.
    pub family: String,
    /// Turbo or supercharged.
    pub turbo: bool,
    /// Displacement (L).
    pub displacement_l: f64,
    /// hp per 1000 lb ETW.
    pub hp_per_1000_lb: f64,
}

/// The statistics of one group.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupStats {
    /// Grouping (`all`, `vehicle_type`, `transmission`, `induction`, `displacement_l`,
    /// `hp_per_1000_lb_etw`).
    pub group: String,
    /// The group's value (`car`, `dct`, `turbo`, `1.6-2.1`, `50-65`...).
    pub value: String,
    /// Vehicles in it.
    pub n: usize,
    /// City (FTP).
    pub city: Option<ErrorStats>,
    /// Highway (HWFET).
    pub hwy: Option<ErrorStats>,
    /// Combined.
    pub combined: Option<ErrorStats>,
}

/// The displacement band of a displacement (L).
pub fn displacement_band(d: f64) -> &'static str {
    match d {
        d if d <= 1.6 => "<=1.6",
        d if d <= 2.1 => "1.6-2.1",
        d if d <= 2.6 => "2.1-2.6",
        d if d <= 3.7 => "2.6-3.7",
        d if d <= 5.0 => "3.7-5.0",
        _ => ">5.0",
    }
}

/// The power-to-weight band (hp per 1000 lb ETW).
pub fn power_band(p: f64) -> &'static str {
    match p {
        p if p < 50.0 => "<50",
        p if p < 65.0 => "50-65",
        p if p < 85.0 => "65-85",
        _ => ">85",
    }
}

/// The value of a sample in one grouping.
type Key = fn(&Sample) -> &str;

/// Every grouping with the key that places a sample, and its values in display order.
const GROUPS: [(&str, Key, &[&str]); 5] = [
    ("vehicle_type", |s| &s.vehicle_type, &["car", "truck"]),
    (
        "transmission",
        |s| &s.family,
        &["automatic", "dct", "cvt", "manual"],
    ),
    (
        "induction",
        |s| if s.turbo { "turbo" } else { "na" },
        &["na", "turbo"],
    ),
    (
        "displacement_l",
        |s| displacement_band(s.displacement_l),
        &["<=1.6", "1.6-2.1", "2.1-2.6", "2.6-3.7", "3.7-5.0", ">5.0"],
    ),
    (
        "hp_per_1000_lb_etw",
        |s| power_band(s.hp_per_1000_lb),
        &["<50", "50-65", "65-85", ">85"],
    ),
];

fn stats_of(group: &str, value: &str, members: &[&Sample]) -> GroupStats {
    let col = |i: usize| members.iter().map(|s| s.errors[i]).collect::<Vec<f64>>();
    GroupStats {
        group: group.into(),
        value: value.into(),
        n: members.len(),
        city: ErrorStats::of(&col(0)),
        hwy: ErrorStats::of(&col(1)),
        combined: ErrorStats::of(&col(2)),
    }
}

/// The statistics of every group: `all` first, then the groups in a fixed order (empty groups
/// included, with `n = 0` and no figures).
pub fn summarize(samples: &[Sample]) -> Vec<GroupStats> {
    let all: Vec<&Sample> = samples.iter().collect();
    let mut out = vec![stats_of("all", "all", &all)];
    for (group, key, values) in GROUPS {
        for value in values {
            let m: Vec<&Sample> = samples.iter().filter(|s| key(s) == *value).collect();
            out.push(stats_of(group, value, &m));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{displacement_band, median, percentile, power_band, summarize, ErrorStats, Sample};

    #[test]
    fn median_and_nearest_rank_p90_by_hand() {
        // Sorted: -4 -1 0 2 3 5 7 8 9 12 → median (3 + 5)/2 = 4; P90 rank ⌈0.9·10⌉ = 9 → 9.
        let v = [3.0, -1.0, 12.0, 0.0, 8.0, -4.0, 9.0, 2.0, 7.0, 5.0];
        assert_eq!(median(&v), Some(4.0));
        assert_eq!(percentile(&v, 90.0), Some(9.0));
        // 11 values: median the 6th, P90 rank ⌈9.9⌉ = 10.
        let w: Vec<f64> = (1..=11).map(f64::from).collect();
        assert_eq!(median(&w), Some(6.0));
        assert_eq!(percentile(&w, 90.0), Some(10.0));
        assert_eq!(percentile(&w, 100.0), Some(11.0));
        assert_eq!(median(&[]), None);
        // |errors| sorted: 0 1 2 3 4 5 7 8 9 12 → median 4.5, P90 9; signed median 4.
        let s = ErrorStats::of(&v).expect("stats");
        assert_eq!((s.median_signed, s.median_abs, s.p90_abs), (4.0, 4.5, 9.0));
    }

    #[test]
    fn bands_and_groups() {
        assert_eq!(displacement_band(1.6), "<=1.6");
        assert_eq!(displacement_band(1.601), "1.6-2.1");
        assert_eq!(displacement_band(5.0), "3.7-5.0");
        assert_eq!(displacement_band(5.3), ">5.0");
        assert_eq!(power_band(49.9), "<50");
        assert_eq!(power_band(65.0), "65-85");
        assert_eq!(power_band(85.0), ">85");
        let s = |e: f64, t: &str, turbo: bool| Sample {
            errors: [e, 2.0 * e, -e],
            vehicle_type: t.into(),
            family: "automatic".into(),
            turbo,
            displacement_l: 2.0,
            hp_per_1000_lb: 60.0,
        };
        let g = summarize(&[
            s(1.0, "car", false),
            s(-3.0, "truck", true),
            s(5.0, "car", true),
        ]);
        assert_eq!(g[0].n, 3);
        let all = g[0].city.expect("all");
        // City errors 1, -3, 5: median 1; |e| 1 3 5: median 3, P90 rank ⌈2.7⌉ = 3 → 5.
        assert_eq!(
            (all.median_signed, all.median_abs, all.p90_abs),
            (1.0, 3.0, 5.0)
        );
        let car = g.iter().find(|x| x.value == "car").expect("car");
        assert_eq!(car.n, 2);
        assert_eq!(car.hwy.expect("hwy").median_signed, 6.0, "(2 + 10)/2");
        let manual = g.iter().find(|x| x.value == "manual").expect("manual");
        assert_eq!((manual.n, manual.city), (0, None));
    }
}
