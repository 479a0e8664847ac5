//! Cold-start correction (report "Cold-Start Penalty", Table 72): every run is simulated hot and the
//! FTP's cold bag is corrected afterwards. Bag 1 fuel rises by 14.34 % (naturally aspirated) or
//! 15.77 % (turbocharged), bag 2 by 1.84 % or 1.96 %.
//!
//! Bag 2 is one measurement that enters both halves of the FTP formula (Eq 1), so its penalty applies
//! wherever bag 2 appears; bag 3 (the hot start) is the hot bag 1 and carries none.

use serde::Serialize;

use crate::catalog::classes::cold_start_penalty;
use crate::error::Result;

/// Multipliers on the hot fuel of bags 1 and 2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ColdStart {
    /// Bag 1 multiplier (1 + penalty).
    pub bag1_factor: f64,
    /// Bag 2 multiplier.
    pub bag2_factor: f64,
}

impl ColdStart {
    /// The Table 72 penalties for an engine's aspiration.
    pub fn for_engine(turbo: bool) -> Result<Self> {
        let (p1, p2) = cold_start_penalty(turbo)?;
        Ok(Self {
            bag1_factor: 1.0 + p1,
            bag2_factor: 1.0 + p2,
        })
    }
}
