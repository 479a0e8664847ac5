//! Validation data of the report: the gear-shifting events of the Ford F-150 10-speed on test
//! (Table 3) and of Argonne's simulation of the 10-speed pickup (Table 4), by cycle and gear pair.
//! Both tables count upshift events: their columns are upshift pairs, and the 1-3 count equals the
//! number of launches of each cycle. As printed, Table 4's highway and US06 pairs add up to 14
//! and 45 while its totals say 13 and 46; both are kept as printed.

use serde::Serialize;

use super::CsvTable;
use crate::error::{Error, Result};

/// Shift events of one cycle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShiftEvents {
    /// Cycle label as printed (`UDDS`, `Highway`, `US06`).
    pub cycle: String,
    /// (from gear, to gear, count) for each printed pair.
    pub pairs: Vec<(u8, u8, u32)>,
    /// Total.
    pub total: u32,
}

fn read(name: &'static str, text: &'static str) -> Result<Vec<ShiftEvents>> {
    let t = CsvTable::parse(name, text)?;
    let total = t.col("total_shifts")?;
    let mut out = Vec::new();
    for (i, row) in t.rows.iter().enumerate() {
        let mut pairs = Vec::new();
        for (c, h) in t.header.iter().enumerate() {
            let Some(pair) = h.strip_prefix("shifts_") else {
                continue;
            };
            let mut it = pair.split("_to_");
            let (Some(a), Some(b)) = (it.next(), it.next()) else {
                continue;
            };
            let (a, b) = (a.parse::<u8>(), b.parse::<u8>());
            let (Ok(a), Ok(b)) = (a, b) else {
                return Err(Error::Parse {
                    file: name.into(),
                    line: 1,
                    reason: format!("bad column `{h}`"),
                });
            };
            if !row[c].trim().is_empty() {
                pairs.push((a, b, t.num(i, c)? as u32));
            }
        }
        out.push(ShiftEvents {
            cycle: row[0].clone(),
            pairs,
            total: t.num(i, total)? as u32,
        });
    }
    Ok(out)
}

/// Table 3: the F-150 10-speed on test.
pub fn f150_test() -> Result<Vec<ShiftEvents>> {
    read(
        "t03_f150_10speed_shift_events.csv",
        include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/data/catalog/t03_f150_10speed_shift_events.csv"
        )),
    )
}

/// Table 4: Argonne's simulated 10-speed pickup (eng12, MR0, AERO0, ROLL0).
pub fn argonne_10_speed() -> Result<Vec<ShiftEvents>> {
    read(
        "t04_argonne_10speed_shift_events.csv",
        include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/data/catalog/t04_argonne_10speed_shift_events.csv"
        )),
    )
}

#[cfg(test)]
mod tests {
    use super::{argonne_10_speed, f150_test};

    #[test]
    fn totals_are_the_sums_of_the_pairs() {
        for (t, slack) in [(f150_test().unwrap(), 0), (argonne_10_speed().unwrap(), 1)] {
            assert_eq!(t.len(), 3);
            for c in &t {
                let sum = c.pairs.iter().map(|p| p.2).sum::<u32>();
                // As printed, Table 4's highway pairs add up to 14 (total 13) and its US06 pairs to
                // 45 (total 46); Table 3 adds up exactly.
                assert!(
                    sum.abs_diff(c.total) <= slack,
                    "{}: {sum} vs {}",
                    c.cycle,
                    c.total
                );
                assert!(c.pairs.iter().all(|p| p.1 > p.0), "upshift pairs only");
            }
        }
        let a = argonne_10_speed().unwrap();
        assert_eq!(
            a.iter().map(|c| c.total).collect::<Vec<_>>(),
            vec![73, 13, 46]
        );
    }
}
