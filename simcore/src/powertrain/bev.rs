//! The battery-electric vehicle: one traction machine (Table 68's EM4, 98 % peak, continuous
//! torque equal to peak: Table 69 and the list after it) driving the wheels through a single
//! reduction (`vehicle::build_bev`; the final-drive loss model of Eq 71-74), fed by a high-energy
//! battery (report "High Energy Battery Model"; BatPaC Tables 20-22, 32-37; 90 % window) that also
//! carries the accessories (Table 71, BEV column).
//!
//! The report gives no BEV vehicle controller ("Vehicle-Level Control Algorithms" has no BEV
//! subsection), so the controller is the plain one a single-machine vehicle leaves: the driver's
//! wheel-force demand is turned into a machine torque through the reduction and its loss, within
//! the machine's torque curves and the battery's power limits ([`Drive`]). Braking is
//! regenerative as far as the machine's generating torque and the battery's charge power allow,
//! the friction brakes taking the rest, as the parallel hybrid brakes (the report's rule of
//! regenerative braking for the hybrids). Machine, reduction and wheels turn as one body: the
//! rotor's inertia (kg·m², through the ratio squared) is in the equivalent mass (Eq 17, 60).
//!
//! At rest and asked to stay there, the brakes hold the vehicle and only the accessories draw.

use std::sync::Arc;

use crate::components::battery::{Battery, BatteryState};
use crate::components::electric_machine::{ElectricMachine, EmHeatState};
use crate::components::final_drive::FinalDrive;
use crate::num;
use crate::powertrain::electric_drive::Drive;
use crate::powertrain::{Body, Demand, StepEnv, StepOut};

/// The sized values a BEV was built from (the record's knobs, which a dependent inherits).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BevRating {
    /// Machine peak power (kW).
    pub motor_power_kw: f64,
    /// Battery total energy (kWh).
    pub battery_energy_kwh: f64,
    /// Battery rated power (kW).
    pub battery_power_kw: f64,
    /// Range design (mi).
    pub range_mi: u32,
}

/// A battery-electric powertrain, built once per vehicle.
#[derive(Debug, Clone)]
pub struct Bev {
    /// The traction machine.
    pub machine: Arc<ElectricMachine>,
    /// The traction battery.
    pub battery: Battery,
    /// The single reduction, machine to wheels.
    pub reduction: FinalDrive,
    /// What it was built from.
    pub rating: BevRating,
    /// Eq 19's charging efficiencies: battery while charging, charger.
    pub charge_efficiencies: (f64, f64),
}

/// State of a BEV between steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BevState {
    /// The battery.
    pub battery: BatteryState,
    /// The machine's heat index.
    pub heat: EmHeatState,
}

impl BevState {
    /// Equal to the bit.
    pub fn same_bits(&self, o: &Self) -> bool {
        self.battery.same_bits(&o.battery) && self.heat.index.to_bits() == o.heat.index.to_bits()
    }
}

impl Bev {
    /// At standstill with the battery at `soc` (default: full, the top of its window).
    pub fn initial_state(&self, soc: Option<f64>) -> BevState {
        BevState {
            battery: BatteryState::at_rest(soc.unwrap_or_else(|| self.battery.soc_window().1)),
            heat: EmHeatState::default(),
        }
    }

    /// The powertrain prepared for stepping with `body`.
    pub fn prepare<'a>(&'a self, body: &'a Body) -> Prepared<'a> {
        let r = body.wheel.radius_m;
        let k = self.reduction.ratio;
        let j_wheels = if body.chassis.road_load.is_coastdown() {
            body.wheel.driven_inertia_kgm2
        } else {
            body.wheel.inertia_kgm2
        };
        let j = j_wheels + self.reduction.inertia_kgm2 + self.machine.inertia_kgm2 * k * k;
        let m = body.chassis.mass_kg;
        let m_eq = m + j / (r * r);
        Prepared {
            pt: self,
            body,
            kr: k / r,
            r,
            m_eq,
            inv_m_eq: 1.0 / m_eq,
            f_brake_max: body.wheel.max_brake_torque_nm / r,
            f_traction: body.wheel.traction_force(m),
            coastdown: body.chassis.road_load.is_coastdown(),
        }
    }
}

/// A BEV prepared for one body.
#[derive(Debug, Clone, Copy)]
pub struct Prepared<'a> {
    pt: &'a Bev,
    body: &'a Body,
    /// Machine speed per vehicle speed (rad/m).
    kr: f64,
    r: f64,
    /// Equivalent mass: the vehicle and every rotating part, machine included (kg).
    m_eq: f64,
    inv_m_eq: f64,
    f_brake_max: f64,
    f_traction: f64,
    coastdown: bool,
}

impl Prepared<'_> {
    fn drive(&self) -> Drive<'_> {
        Drive {
            machine: &self.pt.machine,
            ratio: 1.0,
            battery: &self.pt.battery,
            accessory_w: self.body.accessories.power_w,
        }
    }

    /// Machine torque for axle torque `t_axle` at machine speed `w` through the reduction's loss
    /// `c0 + c1·|T_in|` (Eq 72-73): the machine gives the loss when driving, and the wheels give
    /// it when braking.
    #[inline(always)]
    fn machine_torque_for(&self, w: f64, t_axle: f64) -> f64 {
        let (c0, c1) = self.pt.reduction.loss_line(w);
        let u = t_axle / self.pt.reduction.ratio + c0;
        if u >= 0.0 {
            u / (1.0 - c1)
        } else {
            u / (1.0 + c1)
        }
    }

    /// Axle torque for machine torque `t_m` at machine speed `w`.
    #[inline(always)]
    fn axle_torque(&self, w: f64, t_m: f64) -> f64 {
        (t_m - self.pt.reduction.loss_torque(w, t_m)) * self.pt.reduction.ratio
    }

    /// One step.
    pub fn step<const FULL: bool>(
        &self,
        st: &mut BevState,
        demand: Demand,
        env: &StepEnv,
    ) -> StepOut {
        let drive = self.drive();
        let (v, dt) = (env.v, env.dt);
        let at_rest =
            v == 0.0 && env.grade == 0.0 && matches!(demand, Demand::Acceleration(a) if a <= 0.0);
        let mut out = StepOut::default();
        if at_rest {
            out.idling = true;
            out.gear = 1;
            out.ratio = 1.0;
            out.locked = true;
            let served = drive.served_at_rest(&st.battery);
            drive.book::<FULL>(served, &mut out, (&mut st.battery, &mut st.heat), dt, 0.0);
            return out;
        }
        let ch = &self.body.chassis;
        let m = ch.mass_kg;
        let (f_grade, cos_g) = ch.grade_force(env.grade);
        let f_drag = ch.drag_force(v);
        let f_roll = if self.coastdown {
            0.0
        } else {
            self.body.wheel.rolling_force(v, m, cos_g)
        };
        let f_res = f_drag + f_roll + f_grade;
        let w = self.kr * v;
        let heat = st.heat.heat_index();
        let lim = if w <= 1.0 {
            drive.launch_limits(&st.battery, heat)
        } else {
            drive.limits(w, &st.battery, heat)
        };
        let (full, f_dem) = match demand {
            Demand::FullThrottle => (true, f64::INFINITY),
            Demand::Acceleration(a) => (false, self.m_eq * a + f_res),
        };
        let t_req = if full {
            self.machine_torque_for(w, self.f_traction * self.r)
        } else {
            self.machine_torque_for(w, f_dem * self.r)
        };
        // Each run of the step assigns every field it books, so a run again starts clean.
        let served = drive.serve(w, lim, &mut out, |assist_max, regen_max, out| {
            let t_m = num::clamp(t_req, -regen_max, assist_max);
            let f_axle = self.axle_torque(w, t_m) / self.r;
            // The friction brakes take what the machine could not of a braking demand.
            let braking = !full && v > 0.0 && f_axle > f_dem;
            let f_brake = if braking {
                num::min(f_axle - f_dem, self.f_brake_max)
            } else {
                0.0
            };
            let v_next = num::max(v + dt * (f_axle - f_brake - f_res) * self.inv_m_eq, 0.0);
            let w_next = self.kr * v_next;
            let v_mid = 0.5 * (v + v_next);
            let w_mid = 0.5 * (w + w_next);
            out.v_next = v_next;
            out.machine_torque_nm = t_m;
            out.machine_work_j = t_m * w_mid * dt;
            out.accel_pedal = if t_m > 0.0 {
                num::min(t_m / num::max(assist_max, 1.0), 1.0)
            } else {
                0.0
            };
            if FULL {
                let e = &mut out.energy;
                e.final_drive_loss_j = out.machine_work_j - f_axle * v_mid * dt;
                e.vehicle_ke_j = 0.5 * self.m_eq * (v_next * v_next - v * v);
                e.drag_j = f_drag * v_mid * dt;
                e.rolling_j = f_roll * v_mid * dt;
                e.grade_j = f_grade * v_mid * dt;
                // What the axle gave beyond kinetic energy and road load: the brakes' work, and
                // the holding remainder of a step that ends at rest.
                e.brake_j =
                    f_axle * v_mid * dt - e.vehicle_ke_j - e.drag_j - e.rolling_j - e.grade_j;
                out.brake_pedal = if braking {
                    (f_brake / self.f_brake_max).min(1.0)
                } else {
                    0.0
                };
            }
            w_next
        });
        drive.book::<FULL>(served, &mut out, (&mut st.battery, &mut st.heat), dt, 0.0);
        out.gear = 1;
        out.ratio = 1.0;
        out.locked = true;
        out.idling = out.v_next == 0.0 && v < 0.05 && !full && f_dem <= f_res.max(0.0);
        out
    }
}
