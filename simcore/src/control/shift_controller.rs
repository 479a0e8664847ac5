//! Shift controller: the report's state machine ("Traditional Gear Shifting Controller",
//! Figures 50-53) reading the maps of [`ShiftMap`].
//!
//! ```text
//!            map asks for another gear                 held for τ (low pedal)
//!   Hold ───────────────────────────────▶ Pending ─────────────────────────────┐
//!    ▲  ◀── request disappears ──────────  │ (high pedal: immediately) ─────────┤
//!    │                                                                          ▼
//!    └──────────────── shift duration elapsed ───────────────────────────── Shifting{from,to}
//! ```
//!
//! No upshift is made while braking. An upshift is refused if it would pull the engine under idle, a downshift if it would push it over
//! its maximum speed (Figure 51). Ten-speed boxes skip gears 2 and 4 on light-pedal upshifts
//! (1→3→5, report "Gear Skip-Shifting Strategy", Tables 3-4), and every box may skip several gears on
//! a full-pedal downshift (kick-down).

use crate::control::shift_map::ShiftMap;

/// Controller parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShiftControllerParams {
    /// Time τ a shift request must persist at low pedal before it is executed (s).
    pub pending_time_s: f64,
    /// Pedal above which shifts are immediate.
    pub immediate_pedal: f64,
    /// Skip gears 2 and 4 on light-pedal upshifts (the 10-speed strategy).
    pub skip_shift: bool,
}

impl ShiftControllerParams {
    /// Defaults for a box of `n_gears`: τ = 1.0 s, immediate above 0.8 pedal, skip-shift for 10.
    pub fn for_gears(n_gears: usize) -> Self {
        Self {
            pending_time_s: 1.0,
            immediate_pedal: 0.8,
            skip_shift: n_gears >= 10,
        }
    }
}

/// Controller state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ShiftState {
    /// In gear, no request.
    Hold,
    /// A request for `target` has persisted for `elapsed_s`.
    Pending {
        /// Requested gear.
        target: usize,
        /// Time the request has persisted (s).
        elapsed_s: f64,
    },
    /// Shifting from `from` to `to`, `elapsed_s` into the shift.
    Shifting {
        /// Gear before the shift.
        from: usize,
        /// Gear after the shift.
        to: usize,
        /// Time since the shift started (s).
        elapsed_s: f64,
    },
}

impl ShiftState {
    /// Equal to the bit (floats compared by their bits, so -0 and 0 differ).
    pub fn same_bits(&self, o: &Self) -> bool {
        match (self, o) {
            (ShiftState::Hold, ShiftState::Hold) => true,
            (
                ShiftState::Pending { target, elapsed_s },
                ShiftState::Pending {
                    target: t2,
                    elapsed_s: e2,
                },
            ) => target == t2 && elapsed_s.to_bits() == e2.to_bits(),
            (
                ShiftState::Shifting {
                    from,
                    to,
                    elapsed_s,
                },
                ShiftState::Shifting {
                    from: f2,
                    to: t2,
                    elapsed_s: e2,
                },
            ) => from == f2 && to == t2 && elapsed_s.to_bits() == e2.to_bits(),
            _ => false,
        }
    }
}

/// Inputs of one controller step.
#[derive(Debug, Clone, Copy)]
pub struct ShiftInputs {
    /// Vehicle speed (m/s).
    pub v: f64,
    /// Accelerator pedal (0-1).
    pub pedal: f64,
    /// Engine speed per unit gearbox ratio at this vehicle speed: `k_fd · v / R` (rad/s).
    pub w_per_ratio: f64,
    /// Engine idle speed (rad/s).
    pub idle_radps: f64,
    /// Engine maximum speed (rad/s).
    pub max_radps: f64,
    /// Shift duration (s).
    pub shift_duration_s: f64,
    /// The driver is braking: no upshift then (an upshift under braking would only be undone).
    pub braking: bool,
}

/// The shift controller (parameters; state is kept by the caller).
#[derive(Debug, Clone)]
pub struct ShiftController {
    /// The maps.
    pub map: ShiftMap,
    /// The ratios, first gear first.
    pub ratios: Vec<f64>,
    /// Parameters.
    pub params: ShiftControllerParams,
}

impl ShiftController {
    /// Gear the maps ask for, from gear `g`.
    #[inline(always)]
    fn requested(&self, g: usize, inp: &ShiftInputs) -> usize {
        let n = self.ratios.len();
        let fits_up = |t: usize| self.ratios[t - 1] * inp.w_per_ratio >= inp.idle_radps;
        let fits_down = |t: usize| self.ratios[t - 1] * inp.w_per_ratio <= inp.max_radps;
        // Downshift: one gear, or several at a full-pedal kick-down.
        let kickdown = inp.pedal >= self.map.pedal_perf;
        let mut d = g;
        while d > 1 && inp.v < self.map.down_speed(d - 1, inp.pedal) && fits_down(d - 1) {
            d -= 1;
            if !kickdown {
                break;
            }
        }
        if d < g {
            return d;
        }
        if g < n && !inp.braking && inp.v > self.map.up_speed(g, inp.pedal) && fits_up(g + 1) {
            let light = inp.pedal < self.params.immediate_pedal;
            if self.params.skip_shift && light && (g == 1 || g == 3) && g + 2 <= n {
                // 1→3 and 3→5: wait until the upshift out of the skipped gear is also due.
                if inp.v > self.map.up_speed(g + 1, inp.pedal) && fits_up(g + 2) {
                    return g + 2;
                }
                return g;
            }
            return g + 1;
        }
        g
    }

    /// Advances the state machine by `dt` from gear `gear`; returns the gear engaged after the step
    /// and whether a shift started in this step.
    #[inline(always)]
    pub fn step(
        &self,
        state: &mut ShiftState,
        gear: usize,
        inp: &ShiftInputs,
        dt: f64,
    ) -> (usize, bool) {
        match *state {
            ShiftState::Shifting {
                from,
                to,
                elapsed_s,
            } => {
                let e = elapsed_s + dt;
                if e >= inp.shift_duration_s - crate::num::TIMER_EPS_S {
                    *state = ShiftState::Hold;
                } else {
                    *state = ShiftState::Shifting {
                        from,
                        to,
                        elapsed_s: e,
                    };
                }
                (to, false)
            }
            ShiftState::Hold | ShiftState::Pending { .. } => {
                let req = self.requested(gear, inp);
                if req == gear {
                    *state = ShiftState::Hold;
                    return (gear, false);
                }
                let immediate = inp.pedal >= self.params.immediate_pedal || inp.v < 0.1;
                let elapsed = match *state {
                    ShiftState::Pending { target, elapsed_s }
                        if (target > gear) == (req > gear) =>
                    {
                        elapsed_s + dt
                    }
                    _ => dt,
                };
                if immediate || elapsed >= self.params.pending_time_s - crate::num::TIMER_EPS_S {
                    *state = ShiftState::Shifting {
                        from: gear,
                        to: req,
                        elapsed_s: 0.0,
                    };
                    (req, true)
                } else {
                    *state = ShiftState::Pending {
                        target: req,
                        elapsed_s: elapsed,
                    };
                    (gear, false)
                }
            }
        }
    }
}
