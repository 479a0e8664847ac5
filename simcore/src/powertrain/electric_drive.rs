//! A traction or belt machine fed from a battery that also carries the electrical accessories:
//! what the machine may give and take in a step within its torque curves (Eq 47-51), its heat index
//! (Eq 52) and the battery's power limits (Eq 43), the step run again when the machine's electrical
//! power left those limits, and the battery, heat index and energy ledger booked afterwards. The
//! mild (BISG) and parallel hybrids share it; each decides what it asks the machine for.

use crate::components::battery::{Battery, BatteryPoint, BatteryState, PowerLimit};
use crate::components::electric_machine::{ElectricMachine, EmHeatState};
use crate::num;
use crate::powertrain::StepOut;

/// Share of the battery's power limits a controller plans with, so that the step (whose machine
/// speed moves within it) stays inside them.
pub const LIMIT_MARGIN: f64 = 0.98;

/// Most runs of one step (the first and up to three with a cut machine limit).
const MAX_TRIES: usize = 4;

/// A machine on a shaft and the battery feeding it and the electrical accessories.
#[derive(Debug, Clone, Copy)]
pub struct Drive<'a> {
    /// The machine.
    pub machine: &'a ElectricMachine,
    /// Machine speed per shaft speed (a belt's ratio; 1 on the shaft itself).
    pub ratio: f64,
    /// The battery.
    pub battery: &'a Battery,
    /// Electrical accessory power on the bus (W).
    pub accessory_w: f64,
}

/// What the machine may do this step, in shaft torques (N·m, ≥ 0), and the battery's limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Largest motoring torque at the shaft.
    pub assist_nm: f64,
    /// Largest generating torque at the shaft.
    pub regen_nm: f64,
    /// Battery discharge power limit (W).
    pub max_discharge_w: f64,
    /// Battery charge power limit (W).
    pub max_charge_w: f64,
    /// The battery state's quantities the limits were worked out from, for the step.
    pub point: BatteryPoint,
}

/// A step served by the machine: the machine's torque, mean speed and electrical power (positive
/// drawn).
#[derive(Debug, Clone, Copy)]
pub struct Served {
    /// Machine torque (N·m, at the machine).
    pub torque_nm: f64,
    /// Machine speed at the middle of the step (rad/s).
    pub speed_mid_radps: f64,
    /// Machine electrical power (W).
    pub electrical_w: f64,
    /// The battery state's quantities at the start of the step.
    pub point: BatteryPoint,
}

impl Drive<'_> {
    /// The machine's limits at shaft speed `w_shaft` with the battery at `battery` and the heat
    /// index `heat`: its peak (or heat-limited) torques, cut to what the battery can give beyond
    /// the accessories and take with them.
    #[inline(always)]
    pub fn limits(&self, w_shaft: f64, battery: &BatteryState, heat: f64) -> Limits {
        let point = self.battery.point(battery);
        let max_dis = self.battery.max_discharge_power_at(battery, &point);
        let max_chg = self.battery.max_charge_power_at(battery, &point);
        Limits {
            assist_nm: self.assist_nm(w_shaft, heat, max_dis),
            regen_nm: self.regen_nm(w_shaft, heat, max_chg),
            max_discharge_w: max_dis,
            max_charge_w: max_chg,
            point,
        }
    }

    /// [`Self::limits`] on one side only: motoring (`motoring`), the generating limit and the
    /// battery's charge limit left at zero and infinity; or generating, the motoring limit and the
    /// discharge limit so. For a step whose request has one sign (electric drive: traction, or
    /// braking), at half the cost.
    #[inline(always)]
    pub fn limits_one_side(
        &self,
        w_shaft: f64,
        battery: &BatteryState,
        heat: f64,
        motoring: bool,
    ) -> Limits {
        let point = self.battery.point(battery);
        if motoring {
            let max_dis = self.battery.max_discharge_power_at(battery, &point);
            Limits {
                assist_nm: self.assist_nm(w_shaft, heat, max_dis),
                regen_nm: 0.0,
                max_discharge_w: max_dis,
                max_charge_w: f64::INFINITY,
                point,
            }
        } else {
            let max_chg = self.battery.max_charge_power_at(battery, &point);
            Limits {
                assist_nm: 0.0,
                regen_nm: self.regen_nm(w_shaft, heat, max_chg),
                max_discharge_w: f64::INFINITY,
                max_charge_w: max_chg,
                point,
            }
        }
    }

    /// The largest motoring torque at the shaft (≥ 0) at shaft speed `w_shaft`: the machine's
    /// (heat index `heat`), cut to the battery's discharge limit `max_dis` (W) less the accessories;
    /// none at standstill.
    #[inline(always)]
    fn assist_nm(&self, w_shaft: f64, heat: f64, max_dis: f64) -> f64 {
        let (m, k) = (self.machine, self.ratio);
        let w_m = w_shaft * k;
        let p_dis = LIMIT_MARGIN * max_dis - self.accessory_w;
        if w_m > 1.0 && p_dis > 0.0 {
            num::max(
                power_limited_torque(m, w_m, m.max_motor_torque_nm(w_m, heat), p_dis),
                0.0,
            ) * k
        } else {
            0.0
        }
    }

    /// The largest generating torque at the shaft (≥ 0): the machine's, cut to the battery's
    /// charge limit `max_chg` (W) with the accessories; none at standstill.
    #[inline(always)]
    fn regen_nm(&self, w_shaft: f64, heat: f64, max_chg: f64) -> f64 {
        let (m, k) = (self.machine, self.ratio);
        let w_m = w_shaft * k;
        let p_chg = LIMIT_MARGIN * max_chg + self.accessory_w;
        if w_m > 1.0 && p_chg > 0.0 {
            num::max(
                -power_limited_torque(m, w_m, -m.max_regen_torque_nm(w_m, heat), -p_chg),
                0.0,
            ) * k
        } else {
            0.0
        }
    }

    /// The machine's limits at standstill (`w_shaft` below 1 rad/s at the machine): its peak
    /// torque, at most what the battery's power allows at 1 rad/s; no regeneration.
    #[inline(always)]
    pub fn launch_limits(&self, battery: &BatteryState, heat: f64) -> Limits {
        let m = self.machine;
        let point = self.battery.point(battery);
        let max_dis = self.battery.max_discharge_power_at(battery, &point);
        let max_chg = self.battery.max_charge_power_at(battery, &point);
        let p_dis = LIMIT_MARGIN * max_dis - self.accessory_w;
        let assist = if p_dis > 0.0 {
            power_limited_torque(m, 1.0, m.max_motor_torque_nm(1.0, heat), p_dis)
        } else {
            0.0
        };
        Limits {
            assist_nm: num::max(assist, 0.0) * self.ratio,
            regen_nm: 0.0,
            max_discharge_w: max_dis,
            max_charge_w: max_chg,
            point,
        }
    }

    /// Runs a step with the machine within `lim` into `out`: `step(assist_nm, regen_nm, out)`
    /// runs it from the same starting state each time, writes its output and returns the shaft
    /// speed at its end (`w_shaft` is the speed at its start). The machine's speed moves within the
    /// step (a shift, an acceleration), so its electrical power can leave the battery's limits
    /// planned at the start speed; then the step is run again with the machine's limit cut in
    /// proportion (the brakes or the engine take the rest), at most a few times.
    #[inline(always)]
    pub fn serve<F: FnMut(f64, f64, &mut StepOut) -> f64>(
        &self,
        w_shaft: f64,
        lim: Limits,
        out: &mut StepOut,
        mut step: F,
    ) -> Served {
        let m = self.machine;
        let k = self.ratio;
        let p_acc = self.accessory_w;
        let (max_dis, max_chg) = (lim.max_discharge_w, lim.max_charge_w);
        let (mut assist_max, mut regen_max) = (lim.assist_nm, lim.regen_nm);
        let mut tries = 0;
        loop {
            let w_end = step(assist_max, regen_max, out);
            // The machine's electrical power over the step, at its mean speed.
            let t_m = out.machine_torque_nm / k;
            let w_m_mid = 0.5 * (w_shaft + w_end) * k;
            let p_m = if t_m != 0.0 {
                m.electrical_power_w(w_m_mid, t_m)
            } else {
                0.0
            };
            let p = p_m + p_acc;
            tries += 1;
            if p_m == 0.0 || (p <= max_dis && -p <= max_chg) {
                return Served {
                    torque_nm: t_m,
                    speed_mid_radps: w_m_mid,
                    electrical_w: p_m,
                    point: lim.point,
                };
            }
            if tries == MAX_TRIES - 1 {
                // Still outside after the cuts: the last run without the machine.
                (assist_max, regen_max) = (0.0, 0.0);
            } else if p > max_dis {
                assist_max *= num::max((max_dis - p_acc) / p_m, 0.0) * LIMIT_MARGIN;
            } else {
                regen_max *= num::max((max_chg + p_acc) / -p_m, 0.0) * LIMIT_MARGIN;
            }
        }
    }

    /// The machine at rest for a whole step (a vehicle waiting at a stop): no torque, no speed,
    /// no electrical power; booked, the battery feeds the accessories alone.
    #[inline(always)]
    pub fn served_at_rest(&self, battery: &BatteryState) -> Served {
        Served {
            torque_nm: 0.0,
            speed_mid_radps: 0.0,
            electrical_w: 0.0,
            point: self.battery.point(battery),
        }
    }

    /// Books a served step of `dt` into `out`: the machine's heat index, the battery (machine and
    /// accessories), the step's net battery energy (`battery_before_j` already drawn in the step,
    /// a start's) and, with `FULL`, the machine's work and loss, the accessories and the battery
    /// in the ledger.
    #[inline(always)]
    pub fn book<const FULL: bool>(
        &self,
        s: Served,
        out: &mut StepOut,
        (battery, heat): (&mut BatteryState, &mut EmHeatState),
        dt: f64,
        battery_before_j: f64,
    ) {
        let p_acc = self.accessory_w;
        *heat = self
            .machine
            .update_heat(*heat, s.speed_mid_radps, s.torque_nm, dt);
        let b = self
            .battery
            .step_at(battery, &s.point, s.electrical_w + p_acc, dt);
        out.battery_j = battery_before_j + b.net_energy_j;
        if FULL {
            // The accessories take what the battery gave beyond the machine: all they ask unless
            // the battery, at its limit with the machine off, could not give it.
            let acc_w = if b.limit == PowerLimit::None {
                p_acc
            } else {
                b.terminal_power_w - s.electrical_w
            };
            let e = &mut out.energy;
            e.machine_work_j += out.machine_work_j;
            e.machine_loss_j += s.electrical_w * dt - out.machine_work_j;
            e.electrical_accessory_j += acc_w * dt;
            e.battery_internal_j += b.net_energy_j;
            e.battery_terminal_j += b.terminal_power_w * dt;
            e.battery_loss_j += b.loss_power_w * dt;
        }
    }

    /// Draws `electrical_j` from the battery over `duration_s` (a crank or an engine start, before
    /// the step): returns the net battery energy and the terminal energy, and books the battery in
    /// `out`'s ledger with `FULL`.
    #[inline(always)]
    pub fn draw<const FULL: bool>(
        &self,
        battery: &mut BatteryState,
        electrical_j: f64,
        duration_s: f64,
        ledger: &mut crate::powertrain::EnergyLedger,
    ) -> (f64, f64) {
        let b = self
            .battery
            .step(battery, electrical_j / duration_s, duration_s);
        let terminal = b.terminal_power_w * duration_s;
        if FULL {
            ledger.battery_internal_j += b.net_energy_j;
            ledger.battery_terminal_j += terminal;
            ledger.battery_loss_j += b.loss_power_w * duration_s;
        }
        (b.net_energy_j, terminal)
    }
}

/// The machine torque of sign and at most the magnitude of `t_max` whose electrical power at speed
/// `w` is about `p_limit` (same sign): `t_max` itself when its power is within the limit; else the
/// torque of the power at the mechanical power `p_limit`, corrected once by the loss there (two
/// look-ups instead of a search; a step whose machine still passes the battery's limit is run
/// again with a smaller one, see [`Drive::serve`]).
#[inline(always)]
pub fn power_limited_torque(m: &ElectricMachine, w: f64, t_max: f64, p_limit: f64) -> f64 {
    // A limit above anything the machine can draw or give within its envelope cannot bind.
    let bound = if t_max >= 0.0 {
        m.max_electrical_w.0
    } else {
        m.max_electrical_w.1
    };
    if p_limit.abs() >= bound {
        return t_max;
    }
    let p = m.electrical_power_w(w, t_max);
    if p.abs() <= p_limit.abs() {
        return t_max;
    }
    let t1 = p_limit / w;
    let p1 = m.electrical_power_w(w, t1);
    if p1 * p_limit <= 0.0 {
        return t1;
    }
    let t2 = t1 * p_limit / p1;
    if t2.abs() < t_max.abs() {
        t2
    } else {
        t_max
    }
}

#[cfg(test)]
mod tests {
    use super::power_limited_torque;
    use crate::catalog::electrification::{ElectrifiedPowertrain, Fleet, Motor};
    use crate::components::electric_machine::ElectricMachine;

    /// The bounds that let `power_limited_torque` skip its look-ups hold everywhere within the
    /// envelope, and the torque it gives is the same with and without them.
    #[test]
    fn the_electrical_power_bounds_hold_within_the_envelope() {
        for (fleet, p, kw) in [
            (Fleet::LightDuty, ElectrifiedPowertrain::MildBisg, None),
            (
                Fleet::Hdpuv,
                ElectrifiedPowertrain::ParallelHev,
                Some(38.6e3),
            ),
        ] {
            let m = ElectricMachine::from_catalog(fleet, p, Motor::Motor1, kw).unwrap();
            let (up, down) = m.max_electrical_w;
            for i in 0..=200 {
                let w = m.max_speed_radps * 1.05 * i as f64 / 200.0;
                let t_max = m.peak_motor_torque_nm(w);
                for j in 0..=100 {
                    let t = t_max * (2.0 * j as f64 / 100.0 - 1.0);
                    let e = m.electrical_power_w(w, t);
                    assert!(e <= up && e >= -down, "{p}: {e} W at {w} rad/s, {t} N·m");
                }
                if w > 1.0 {
                    // A limit at the bound returns the envelope's torque, as the search would.
                    assert_eq!(power_limited_torque(&m, w, t_max, up), t_max);
                    assert_eq!(power_limited_torque(&m, w, -t_max, -down), -t_max);
                }
            }
        }
    }
}
