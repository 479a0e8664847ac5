//! The battery's time step: current from terminal power (Eq 40), polarization currents by the exact
//! solution of Eq 41 over the step, SOC by coulomb counting (Eq 42-43), and the power limits against
//! SOC ("maximum power as a function of SOC", report "Energy Storage Model").

use super::Battery;

/// Per-step battery state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BatteryState {
    /// State of charge (fraction of the pack capacity).
    pub soc: f64,
    /// Polarization current `I_p` of each RC branch (A); the second is zero in the high-power model.
    pub polarization_a: [f64; 2],
    /// Net charge drawn since the start, `∫ I dt` (C; positive = discharged).
    pub net_charge_c: f64,
}

impl BatteryState {
    /// Equal to the bit.
    pub fn same_bits(&self, o: &Self) -> bool {
        let b = |x: f64, y: f64| x.to_bits() == y.to_bits();
        b(self.soc, o.soc)
            && b(self.polarization_a[0], o.polarization_a[0])
            && b(self.polarization_a[1], o.polarization_a[1])
            && b(self.net_charge_c, o.net_charge_c)
    }

    /// A pack at rest at a SOC.
    pub fn at_rest(soc: f64) -> Self {
        Self {
            soc,
            polarization_a: [0.0; 2],
            net_charge_c: 0.0,
        }
    }
}

/// The quantities of a battery state at its SOC ([`Battery::point`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BatteryPoint {
    /// Open-circuit voltage (V).
    pub voc: f64,
    /// `V_oc − V_p` (V).
    pub e: f64,
    /// Discharge resistance R0 (Ω).
    pub r_discharge: f64,
    /// Charge resistance R0 (Ω).
    pub r_charge: f64,
}

/// Which limit, if any, cut the requested power of a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PowerLimit {
    /// The request was delivered.
    None,
    /// Cut to [`Battery::max_discharge_power_w`].
    Discharge,
    /// Cut to [`Battery::max_charge_power_w`].
    Charge,
    /// The request was not a finite number; nothing was delivered.
    NotFinite,
}

/// What one step gives. Signs: positive = discharge. `internal_power_w = terminal_power_w +
/// loss_power_w` holds to rounding.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BatteryStep {
    /// Pack current (A).
    pub current_a: f64,
    /// Terminal voltage (V).
    pub terminal_voltage_v: f64,
    /// Open-circuit voltage at the start-of-step SOC (V).
    pub ocv_v: f64,
    /// Chemical power `V_oc · I` (W).
    pub internal_power_w: f64,
    /// Power lost in R0 and taken by the polarization branches, `(V_oc − V_t) · I` (W). It is
    /// `R0 I² + V_p I`; the polarization part can be briefly negative while the branch capacitors
    /// give back their charge after the current reversed.
    pub loss_power_w: f64,
    /// Power delivered at the terminals, `V_t · I` (W): the request, or the limit it was cut to.
    pub terminal_power_w: f64,
    /// Power that was asked for (W).
    pub requested_power_w: f64,
    /// Which limit cut the request.
    pub limit: PowerLimit,
    /// Net chemical energy of the step, `V_oc · I · dt` (J), the `∫ V_oc I dt` of the PHEV
    /// procedure's energy balance (report Eq 13).
    pub net_energy_j: f64,
}

impl Battery {
    /// Polarization voltage `Σ R_p · I_p` (V) of a state.
    #[inline]
    pub fn polarization_voltage_v(&self, st: &BatteryState) -> f64 {
        let mut v = 0.0;
        for k in 0..self.n_branches {
            v += self.branches[k].resistance_ohm * st.polarization_a[k];
        }
        v
    }

    /// The quantities of a state the limits and the step read: the OCV, `E = V_oc − V_p` and the
    /// resistances at its SOC, looked up once (a step's limits and the step itself share them).
    #[inline]
    pub fn point(&self, st: &BatteryState) -> BatteryPoint {
        let voc = self.ocv.at(st.soc);
        let (r_discharge, r_charge) = match self.r0_constant {
            Some(r) => r,
            None => (self.r0_discharge.at(st.soc), self.r0_charge.at(st.soc)),
        };
        BatteryPoint {
            voc,
            e: voc - self.polarization_voltage_v(st),
            r_discharge,
            r_charge,
        }
    }

    /// Largest terminal power (W) the pack can give in this state: zero at or below the SOC
    /// window's minimum; otherwise the power at the lowest allowed terminal voltage (the cell
    /// minimum × Ns, or [`BatteryParams::min_voltage_fraction_of_ocv`](super::BatteryParams) of
    /// the OCV if higher), or the quadratic's vertex `E²/(4 R0)` (`E = V_oc − V_p`) when that
    /// voltage is below `E/2`.
    pub fn max_discharge_power_w(&self, st: &BatteryState) -> f64 {
        self.max_discharge_power_at(st, &self.point(st))
    }

    /// [`Self::max_discharge_power_w`] with the state's [`Self::point`] given.
    #[inline]
    pub fn max_discharge_power_at(&self, st: &BatteryState, pt: &BatteryPoint) -> f64 {
        if st.soc.is_nan() || st.soc <= self.params.soc_min {
            return 0.0;
        }
        let (voc, e, r) = (pt.voc, pt.e, pt.r_discharge);
        let v_floor = self
            .min_voltage_v
            .max(self.params.min_voltage_fraction_of_ocv * voc);
        if e <= v_floor {
            0.0
        } else if 2.0 * v_floor <= e {
            e * e / (4.0 * r)
        } else {
            v_floor * (e - v_floor) / r
        }
    }

    /// Largest power (W, as a positive number) the pack can take in this state: zero at or above the
    /// SOC window's maximum; otherwise the power at the cell maximum voltage × Ns,
    /// `V_max (V_max − E) / R0`.
    pub fn max_charge_power_w(&self, st: &BatteryState) -> f64 {
        self.max_charge_power_at(st, &self.point(st))
    }

    /// [`Self::max_charge_power_w`] with the state's [`Self::point`] given.
    #[inline]
    pub fn max_charge_power_at(&self, st: &BatteryState, pt: &BatteryPoint) -> f64 {
        if st.soc.is_nan() || st.soc >= self.params.soc_max {
            return 0.0;
        }
        let e = pt.e;
        let v_max = self.max_voltage_v;
        if e >= v_max {
            0.0
        } else {
            v_max * (v_max - e) / pt.r_charge
        }
    }

    /// Advances the pack by `dt_s` delivering `terminal_power_w` (positive = discharge), cut to the
    /// limits of the start-of-step state.
    ///
    /// The current solves `P = (E − R0 I) I` with `E = V_oc − V_p` from the start-of-step state
    /// (Eq 40), in the form `I = 2P / (E + √(E² − 4 R0 P))`, which has no cancellation for either
    /// sign of `P`. Over the step the current is held, so each polarization current follows the
    /// exact solution of Eq 41, `I_p ← I + (I_p − I) e^{−dt/τ}`, and SOC falls by `I dt / Q`
    /// (Eq 42-43). A `dt_s` that is not finite and positive is taken as zero (no change of state).
    pub fn step(&self, st: &mut BatteryState, terminal_power_w: f64, dt_s: f64) -> BatteryStep {
        let pt = self.point(st);
        self.step_at(st, &pt, terminal_power_w, dt_s)
    }

    /// [`Self::step`] with the start-of-step state's [`Self::point`] given.
    #[inline]
    pub fn step_at(
        &self,
        st: &mut BatteryState,
        pt: &BatteryPoint,
        terminal_power_w: f64,
        dt_s: f64,
    ) -> BatteryStep {
        let dt = if dt_s.is_finite() && dt_s > 0.0 {
            dt_s
        } else {
            0.0
        };
        let (p, limit) = if !terminal_power_w.is_finite() {
            (0.0, PowerLimit::NotFinite)
        } else if terminal_power_w > 0.0 {
            let max = self.max_discharge_power_at(st, pt);
            if terminal_power_w > max {
                (max, PowerLimit::Discharge)
            } else {
                (terminal_power_w, PowerLimit::None)
            }
        } else {
            let max = self.max_charge_power_at(st, pt);
            if -terminal_power_w > max {
                (-max, PowerLimit::Charge)
            } else {
                (terminal_power_w, PowerLimit::None)
            }
        };
        let (voc, e) = (pt.voc, pt.e);
        let r = if p >= 0.0 {
            pt.r_discharge
        } else {
            pt.r_charge
        };
        // The limits keep the discriminant non-negative; `max` takes off a rounding residue at
        // the vertex.
        let disc = (e * e - 4.0 * r * p).max(0.0);
        let den = e + disc.sqrt();
        let current = if p == 0.0 || den <= 0.0 {
            0.0
        } else {
            2.0 * p / den
        };
        let vt = e - r * current;
        for k in 0..self.n_branches {
            let a = if dt == self.decay_dt_s {
                self.decay[k]
            } else {
                (-dt / self.branches[k].time_constant_s).exp()
            };
            st.polarization_a[k] = current + (st.polarization_a[k] - current) * a;
        }
        let dq = current * dt;
        st.soc -= dq / self.capacity_c;
        st.net_charge_c += dq;
        let internal = voc * current;
        let terminal = vt * current;
        BatteryStep {
            current_a: current,
            terminal_voltage_v: vt,
            ocv_v: voc,
            internal_power_w: internal,
            loss_power_w: (voc - vt) * current,
            terminal_power_w: terminal,
            requested_power_w: terminal_power_w,
            limit,
            net_energy_j: internal * dt,
        }
    }
}
