//! The built-in EPA drive cycles (UDDS, HWFET, US06, FTP-75), embedded from `simcore/data/cycles/`
//! (see `PROVENANCE.md` there), parsed once per process and resampled once per step size.

use std::fmt;
use std::str::FromStr;
use std::sync::{Arc, OnceLock};

use serde::{Deserialize, Serialize};

use super::{io, DriveCycle, Phase, SampledCycle};
use crate::cache::Memo;
use crate::error::{Error, Result};

/// The cycles that ship inside simcore. Names (for [`FromStr`], [`fmt::Display`] and serde) are
/// `udds`, `hwfet`, `us06` and `ftp75`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BuiltinCycle {
    /// EPA Urban Dynamometer Driving Schedule (LA-4, FTP-72): 1369 s, 7.45 mi; bags 1 (0-505 s) and
    /// 2 (505-1369 s).
    Udds,
    /// EPA Highway Fuel Economy Test: 765 s, 10.26 mi; one phase.
    Hwfet,
    /// EPA US06 (SFTP aggressive driving): 8.01 mi; phases city_1, highway, city_2. The data spans
    /// 600 s although EPA states 596 s: the extra 4 s are standing still, so distance is unaffected but
    /// an average speed over the whole trace is 48.05 mph rather than the published 48.4 mph.
    Us06,
    /// FTP-75: UDDS then a repeat of its first 505 s (bag 3), 1874 s, 11.04 mi. The 10-minute key-off
    /// soak between bags 2 and 3 is not in the trace.
    Ftp75,
}

/// Speed column set aside in the embedded files: they hold the same speed as `speed_mph` (EPA's
/// 0.1 mph values) and `speed_mps` (those times 0.44704, exact); the SI column is read.
const IGNORED_COLUMNS: &[&str] = &["speed_mph"];

/// Embedded phase boundaries of the cycles, one row per phase (cycle, phase, t_start_s, t_end_s, ...).
const PHASES_CSV: &str = include_str!("../../data/cycles/cycle_phases.csv");
const PHASES_FILE: &str = "cycle_phases.csv";

impl BuiltinCycle {
    /// Every built-in cycle.
    pub const ALL: [BuiltinCycle; 4] = [
        BuiltinCycle::Udds,
        BuiltinCycle::Hwfet,
        BuiltinCycle::Us06,
        BuiltinCycle::Ftp75,
    ];

    /// The cycle's name: `udds`, `hwfet`, `us06` or `ftp75`.
    pub fn name(self) -> &'static str {
        match self {
            BuiltinCycle::Udds => "udds",
            BuiltinCycle::Hwfet => "hwfet",
            BuiltinCycle::Us06 => "us06",
            BuiltinCycle::Ftp75 => "ftp75",
        }
    }

    /// The embedded CSV file, byte for byte as in `simcore/data/cycles/<name>.csv`.
    pub fn csv_text(self) -> &'static str {
        match self {
            BuiltinCycle::Udds => include_str!("../../data/cycles/udds.csv"),
            BuiltinCycle::Hwfet => include_str!("../../data/cycles/hwfet.csv"),
            BuiltinCycle::Us06 => include_str!("../../data/cycles/us06.csv"),
            BuiltinCycle::Ftp75 => include_str!("../../data/cycles/ftp75.csv"),
        }
    }

    fn index(self) -> usize {
        match self {
            BuiltinCycle::Udds => 0,
            BuiltinCycle::Hwfet => 1,
            BuiltinCycle::Us06 => 2,
            BuiltinCycle::Ftp75 => 3,
        }
    }

    fn file_name(self) -> String {
        format!("{}.csv", self.name())
    }
}

impl fmt::Display for BuiltinCycle {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for BuiltinCycle {
    type Err = Error;

    /// Parses a cycle name, ignoring case and surrounding spaces.
    fn from_str(s: &str) -> Result<Self> {
        let wanted = s.trim();
        BuiltinCycle::ALL
            .into_iter()
            .find(|c| c.name().eq_ignore_ascii_case(wanted))
            .ok_or_else(|| Error::UnknownName {
                kind: "drive cycle".to_string(),
                name: s.to_string(),
                known: "udds, hwfet, us06, ftp75".to_string(),
            })
    }
}

impl DriveCycle {
    /// A built-in cycle with its phases. The embedded file is parsed on first use; later calls clone it.
    pub fn builtin(c: BuiltinCycle) -> DriveCycle {
        static CACHE: [OnceLock<DriveCycle>; 4] = [const { OnceLock::new() }; 4];
        CACHE[c.index()]
            .get_or_init(|| {
                // The embedded files are fixed at compile time and checked by this module's tests.
                load(c).unwrap_or_else(|e| panic!("embedded cycle `{c}` is malformed: {e}"))
            })
            .clone()
    }
}

impl BuiltinCycle {
    /// The cycle resampled at `dt_s` ([`DriveCycle::resample`]), resampled once per (cycle, step)
    /// and shared: every vehicle of a study drives the same traces.
    pub fn sampled(self, dt_s: f64) -> Result<Arc<SampledCycle>> {
        /// Four cycles at a handful of steps; the bound only guards against a caller sweeping steps.
        static SAMPLED: Memo<(usize, u64), SampledCycle> = Memo::new(32);
        SAMPLED.get_or_try_insert((self.index(), dt_s.to_bits()), || {
            DriveCycle::builtin(self).resample(dt_s)
        })
    }
}

/// Parses an embedded cycle file with the user-file reader and attaches its phases.
fn load(c: BuiltinCycle) -> Result<DriveCycle> {
    let trace = io::parse_trace(&c.file_name(), c.csv_text(), IGNORED_COLUMNS)?;
    let duration_s = trace.time_s.last().copied().unwrap_or(0.0);
    let phases = phases_of(c.name(), duration_s)?;
    DriveCycle::new(c.name(), trace.time_s, trace.speed_mps, trace.grade, phases)
}

/// The phases of `cycle` listed in `cycle_phases.csv`, in file order; a cycle with none listed (HWFET)
/// gets one phase, named after it, covering it whole. The file has free-text columns, so it is read
/// with the `csv` crate rather than the numeric cycle reader.
fn phases_of(cycle: &str, duration_s: f64) -> Result<Vec<Phase>> {
    let parse_err = |line: usize, reason: String| Error::Parse {
        file: PHASES_FILE.to_string(),
        line,
        reason,
    };
    let csv_err = |e: csv::Error| {
        let line = e.position().map_or(1, |p| p.line() as usize);
        parse_err(line, e.to_string())
    };
    let mut reader = csv::Reader::from_reader(PHASES_CSV.as_bytes());
    let headers = reader.headers().map_err(csv_err)?.clone();
    let column = |name: &str| {
        headers
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| parse_err(1, format!("no `{name}` column")))
    };
    let (c_cycle, c_phase) = (column("cycle")?, column("phase")?);
    let (c_start, c_end) = (column("t_start_s")?, column("t_end_s")?);
    let mut phases = Vec::new();
    for record in reader.records() {
        let record = record.map_err(csv_err)?;
        if record.get(c_cycle) != Some(cycle) {
            continue;
        }
        let line = record.position().map_or(0, |p| p.line() as usize);
        let time = |idx: usize| {
            let raw = record.get(idx).unwrap_or("").trim();
            raw.parse::<f64>()
                .map_err(|_| parse_err(line, format!("`{raw}` is not a time in seconds")))
        };
        phases.push(Phase {
            name: record.get(c_phase).unwrap_or("").to_string(),
            start_s: time(c_start)?,
            end_s: time(c_end)?,
        });
    }
    if phases.is_empty() {
        phases.push(Phase {
            name: cycle.to_string(),
            start_s: 0.0,
            end_s: duration_s,
        });
    }
    Ok(phases)
}

#[cfg(test)]
mod tests {
    use std::path::Path;
    use std::sync::Arc;

    #[test]
    fn a_sampled_builtin_is_the_resampled_cycle_and_is_shared_per_step() {
        for c in BuiltinCycle::ALL {
            let s = c.sampled(0.1).unwrap();
            assert_eq!(*s, DriveCycle::builtin(c).resample(0.1).unwrap());
            assert!(Arc::ptr_eq(&s, &c.sampled(0.1).unwrap()));
            assert_eq!(c.sampled(0.5).unwrap().dt_s, 0.5);
        }
        assert!(BuiltinCycle::Udds.sampled(0.0).is_err());
    }

    use super::{io, BuiltinCycle, PHASES_CSV};
    use crate::cycle::DriveCycle;
    use crate::error::Error;
    use crate::units::{mps_to_mph, M_PER_MILE};

    /// The shared reference data the embedded files were copied from. From simcore's manifest directory
    /// (`<repo>/simcore`) it is `<repo>/../shared/data/cycles`; adjust here if the layout moves.
    const SHARED_CYCLES_DIR: &str =
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/data/cycles");

    fn miles(c: &DriveCycle) -> f64 {
        c.distance_m() / M_PER_MILE
    }

    fn within(value: f64, published: f64, rel: f64) -> bool {
        (value - published).abs() <= rel * published.abs()
    }

    #[test]
    fn durations_match_the_data_files() {
        // Published: UDDS 1369 s, HWFET 765 s, FTP-75 1874 s; US06 is published as 596 s but the file
        // spans 600 s (4 s of standing still, see the data README).
        let expected = [(BuiltinCycle::Udds, 1369.0), (BuiltinCycle::Hwfet, 765.0)];
        let more = [(BuiltinCycle::Us06, 600.0), (BuiltinCycle::Ftp75, 1874.0)];
        for (c, duration_s) in expected.into_iter().chain(more) {
            let cycle = DriveCycle::builtin(c);
            assert_eq!(cycle.duration_s(), duration_s, "{c}");
            assert_eq!(
                cycle.time_s.len(),
                duration_s as usize + 1,
                "{c}: 1 Hz points"
            );
            assert_eq!(cycle.name, c.name());
        }
    }

    #[test]
    fn distances_match_published_values() {
        // (published mi, recomputed from the files in the data README mi)
        let cases = [
            (BuiltinCycle::Udds, 7.45, 7.4504),
            (BuiltinCycle::Hwfet, 10.26, 10.2567),
            (BuiltinCycle::Us06, 8.01, 8.0080),
            (BuiltinCycle::Ftp75, 11.04, 11.0414),
        ];
        for (c, published, recomputed) in cases {
            let mi = miles(&DriveCycle::builtin(c));
            assert!(within(mi, published, 0.005), "{c}: {mi} mi vs {published}");
            assert!(
                (mi - recomputed).abs() < 1e-4,
                "{c}: {mi} mi vs {recomputed}"
            );
        }
    }

    #[test]
    fn top_speeds_match_published_values() {
        let cases = [
            (BuiltinCycle::Udds, 56.7),
            (BuiltinCycle::Hwfet, 59.9),
            (BuiltinCycle::Us06, 80.3),
            (BuiltinCycle::Ftp75, 56.7),
        ];
        for (c, published_mph) in cases {
            let top = DriveCycle::builtin(c)
                .speed_mps
                .iter()
                .fold(0.0, |a: f64, &v| a.max(v));
            assert!((mps_to_mph(top) - published_mph).abs() < 1e-9, "{c}");
        }
    }

    #[test]
    fn phase_distances_match_published_bags() {
        let phase_mi = |c: BuiltinCycle| -> Vec<(String, f64)> {
            let cycle = DriveCycle::builtin(c);
            let mi = |p: &super::Phase| cycle.distance_between_m(p.start_s, p.end_s) / M_PER_MILE;
            cycle
                .phases
                .iter()
                .map(|p| (p.name.clone(), mi(p)))
                .collect()
        };
        // UDDS bags: 3.59 mi (EPA), 3.859 mi (EPA OMEGA); recomputed 3.5910 and 3.8594 mi.
        let udds = phase_mi(BuiltinCycle::Udds);
        assert_eq!(udds[0].0, "bag1_cold_transient");
        assert_eq!(udds[1].0, "bag2_stabilized");
        assert!(within(udds[0].1, 3.59, 0.005) && (udds[0].1 - 3.5910).abs() < 1e-4);
        assert!(within(udds[1].1, 3.859, 0.005) && (udds[1].1 - 3.8594).abs() < 1e-4);
        // FTP-75: bags 1 and 2 as UDDS, bag 3 a repeat of bag 1 (OMEGA: 3.591, 3.859, 3.591 mi).
        let ftp = phase_mi(BuiltinCycle::Ftp75);
        assert_eq!(ftp.len(), 3);
        assert_eq!(ftp[2].0, "bag3_hot_transient");
        for (got, published) in ftp.iter().zip([3.591, 3.859, 3.591]) {
            assert!(within(got.1, published, 0.005), "{got:?}");
        }
        assert!((ftp[2].1 - ftp[0].1).abs() < 1e-12);
        // US06: highway 6.235 mi, city (city_1 + city_2) 1.772 mi (EPA OMEGA).
        let us06 = phase_mi(BuiltinCycle::Us06);
        let names: Vec<&str> = us06.iter().map(|p| p.0.as_str()).collect();
        assert_eq!(names, ["city_1", "highway", "city_2"]);
        assert!(within(us06[1].1, 6.235, 0.005), "{us06:?}");
        assert!(within(us06[0].1 + us06[2].1, 1.772, 0.005), "{us06:?}");
        // HWFET is not split: one phase, the whole cycle.
        let hwfet = phase_mi(BuiltinCycle::Hwfet);
        assert_eq!(hwfet.len(), 1);
        assert!(within(hwfet[0].1, 10.26, 0.005));
    }

    #[test]
    fn phases_cover_each_cycle_end_to_end() {
        for c in BuiltinCycle::ALL {
            let cycle = DriveCycle::builtin(c);
            let p = &cycle.phases;
            assert_eq!(p[0].start_s, 0.0, "{c}");
            assert_eq!(p[p.len() - 1].end_s, cycle.duration_s(), "{c}");
            for w in p.windows(2) {
                assert_eq!(w[0].end_s, w[1].start_s, "{c}");
            }
        }
    }

    #[test]
    fn ftp75_is_udds_then_its_first_505_s() {
        let udds = DriveCycle::builtin(BuiltinCycle::Udds);
        let ftp = DriveCycle::builtin(BuiltinCycle::Ftp75);
        assert_eq!(ftp.speed_mps[..1370], udds.speed_mps[..]);
        assert_eq!(ftp.speed_mps[1369..], udds.speed_mps[..506]);
    }

    #[test]
    fn mph_and_mps_columns_agree() {
        for c in BuiltinCycle::ALL {
            let from_mps = io::parse_trace("f", c.csv_text(), &["speed_mph"]).unwrap();
            let from_mph = io::parse_trace("f", c.csv_text(), &["speed_mps"]).unwrap();
            let worst = from_mps
                .speed_mps
                .iter()
                .zip(&from_mph.speed_mps)
                .fold(0.0, |a: f64, (x, y)| a.max((x - y).abs()));
            assert!(worst < 1e-12, "{c}: {worst}");
        }
    }

    #[test]
    fn names_round_trip() {
        for c in BuiltinCycle::ALL {
            assert_eq!(c.to_string().parse::<BuiltinCycle>().unwrap(), c);
            let json = serde_json::to_string(&c).unwrap();
            assert_eq!(json, format!("\"{c}\""));
            assert_eq!(serde_json::from_str::<BuiltinCycle>(&json).unwrap(), c);
        }
        assert_eq!(
            " US06 ".parse::<BuiltinCycle>().unwrap(),
            BuiltinCycle::Us06
        );
        match "la92".parse::<BuiltinCycle>() {
            Err(Error::UnknownName { name, known, .. }) => {
                assert_eq!(name, "la92");
                assert!(known.contains("ftp75"));
            }
            other => panic!("expected an unknown-name error, got {other:?}"),
        }
    }

    #[test]
    fn embedded_files_are_the_shared_reference_data() {
        let dir = Path::new(SHARED_CYCLES_DIR);
        if !dir.join("udds.csv").exists() {
            println!("skipped: shared cycle data not found at {}", dir.display());
            return;
        }
        let files = BuiltinCycle::ALL.map(|c| (format!("{c}.csv"), c.csv_text()));
        let phases = [("cycle_phases.csv".to_string(), PHASES_CSV)];
        for (file, embedded) in files.into_iter().chain(phases) {
            let shared = std::fs::read(dir.join(&file)).unwrap();
            assert!(
                shared == embedded.as_bytes(),
                "{file} differs from the shared copy"
            );
        }
    }
}
