//! Time-series trace of a simulation, recorded only when asked for (columns, one value per step).

use serde::Serialize;

use crate::powertrain::StepOut;

/// Recorded signals, one entry per step (at the end of the step).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Trace {
    /// Time at the end of the step (s).
    pub time_s: Vec<f64>,
    /// Trace speed (m/s).
    pub trace_speed_mps: Vec<f64>,
    /// Vehicle speed (m/s).
    pub speed_mps: Vec<f64>,
    /// Engine speed (rad/s).
    pub engine_speed_radps: Vec<f64>,
    /// Engine torque (N·m).
    pub engine_torque_nm: Vec<f64>,
    /// Fuel rate (kg/s).
    pub fuel_rate_kgps: Vec<f64>,
    /// Gear.
    pub gear: Vec<u8>,
    /// Accelerator pedal (0-1).
    pub accel_pedal: Vec<f64>,
    /// Brake pedal (0-1).
    pub brake_pedal: Vec<f64>,
    /// Converter locked.
    pub locked: Vec<bool>,
    /// Fuel cut off.
    pub fuel_cut: Vec<bool>,
    /// Cylinders deactivated.
    pub deac: Vec<bool>,
    /// Torque of the electric machine (N·m at the machine, positive motoring); zero without one.
    pub machine_torque_nm: Vec<f64>,
    /// Net chemical power drawn from the traction battery over the step, `V_oc·I` (W, negative
    /// when charging); zero without one.
    pub battery_power_w: Vec<f64>,
    /// Traction battery SOC at the end of the step; `None` without a traction battery.
    pub soc: Vec<Option<f64>>,
}

impl Trace {
    /// An empty trace with room for `n` steps.
    pub fn with_capacity(n: usize) -> Self {
        Self {
            time_s: Vec::with_capacity(n),
            trace_speed_mps: Vec::with_capacity(n),
            speed_mps: Vec::with_capacity(n),
            engine_speed_radps: Vec::with_capacity(n),
            engine_torque_nm: Vec::with_capacity(n),
            fuel_rate_kgps: Vec::with_capacity(n),
            gear: Vec::with_capacity(n),
            accel_pedal: Vec::with_capacity(n),
            brake_pedal: Vec::with_capacity(n),
            locked: Vec::with_capacity(n),
            fuel_cut: Vec::with_capacity(n),
            deac: Vec::with_capacity(n),
            machine_torque_nm: Vec::with_capacity(n),
            battery_power_w: Vec::with_capacity(n),
            soc: Vec::with_capacity(n),
        }
    }

    /// Appends one step (`soc` at its end).
    pub fn push(&mut self, t: f64, trace_v: f64, o: &StepOut, dt: f64, soc: Option<f64>) {
        self.time_s.push(t);
        self.trace_speed_mps.push(trace_v);
        self.speed_mps.push(o.v_next);
        self.engine_speed_radps.push(o.engine_speed_radps);
        self.engine_torque_nm.push(o.engine_torque_nm);
        self.fuel_rate_kgps
            .push(if dt > 0.0 { o.fuel_kg / dt } else { 0.0 });
        self.gear.push(o.gear.min(u8::MAX as usize) as u8);
        self.accel_pedal.push(o.accel_pedal);
        self.brake_pedal.push(o.brake_pedal);
        self.locked.push(o.locked);
        self.fuel_cut.push(o.fuel_cut);
        self.deac.push(o.deac);
        self.machine_torque_nm.push(o.machine_torque_nm);
        self.battery_power_w
            .push(if dt > 0.0 { o.battery_j / dt } else { 0.0 });
        self.soc.push(soc);
    }

    /// The trace as CSV text (SI units, one row per step; the SOC cell empty without a traction
    /// battery).
    pub fn to_csv(&self) -> String {
        let mut s = String::from(
            "time_s,trace_speed_mps,speed_mps,engine_speed_radps,engine_torque_nm,fuel_rate_kgps,gear,accel_pedal,brake_pedal,locked,fuel_cut,deac,machine_torque_nm,battery_power_w,soc\n",
        );
        for i in 0..self.time_s.len() {
            s.push_str(&format!(
                "{:.2},{:.4},{:.4},{:.3},{:.3},{:.6e},{},{:.4},{:.4},{},{},{},{:.3},{:.2},{}\n",
                self.time_s[i],
                self.trace_speed_mps[i],
                self.speed_mps[i],
                self.engine_speed_radps[i],
                self.engine_torque_nm[i],
                self.fuel_rate_kgps[i],
                self.gear[i],
                self.accel_pedal[i],
                self.brake_pedal[i],
                self.locked[i] as u8,
                self.fuel_cut[i] as u8,
                self.deac[i] as u8,
                self.machine_torque_nm[i],
                self.battery_power_w[i],
                self.soc[i].map_or_else(String::new, |x| format!("{x:.6}"))
            ));
        }
        s
    }
}
