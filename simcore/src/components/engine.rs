//! Engine plant: torque from the command, fuel from the hot map, turbo lag and cylinder deactivation
//! (report "Engine Model", Eq 1-8, "Turbocharged Engines", "Cylinder Deactivation", "Fuel Cutoff").
//!
//! The plant is built once from an [`EngineMap`]; every table the time-step loop reads is prepared
//! here. Decisions (fuel cut-off, deactivation, idle speed) are the controller's
//! (`control::engine_ctrl`); the plant only executes them.

use crate::components::engine_map::EngineMap;
use crate::error::{Error, Result};
use crate::interp::{GridCurves, GridTable2, Table1, Table2};
use crate::num;
use crate::units::rpm_to_radps;

/// Turbo-lag parameters: the torque above the naturally aspirated line builds up as a first-order
/// delay whose time constant falls with engine speed (more exhaust flow), report Figure 11.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurboLag {
    /// Time constant at 1000 rpm (s).
    pub tau_low_s: f64,
    /// Time constant at and above 4000 rpm (s).
    pub tau_high_s: f64,
}

impl Default for TurboLag {
    /// 1.2 s at 1000 rpm falling to 0.25 s at 4000 rpm: the range of published step responses of
    /// small turbocharged gasoline engines (time to 90 % boost of 2-3 s at low speed).
    fn default() -> Self {
        Self {
            tau_low_s: 1.2,
            tau_high_s: 0.25,
        }
    }
}

impl TurboLag {
    /// Time constant (s) at engine speed `w` (rad/s), linear in speed between 1000 and 4000 rpm.
    #[inline]
    pub fn tau_at(&self, w: f64) -> f64 {
        let lo = rpm_to_radps(1000.0);
        let hi = rpm_to_radps(4000.0);
        let f = ((w - lo) / (hi - lo)).clamp(0.0, 1.0);
        self.tau_low_s + f * (self.tau_high_s - self.tau_low_s)
    }
}

/// The engine plant, with its tables.
#[derive(Debug, Clone)]
pub struct Engine {
    /// The map it was built from (kept for reporting and sizing).
    pub map: EngineMap,
    /// Full-load, naturally aspirated and closed-throttle torque over an even speed grid.
    curves: GridCurves<3>,
    /// Fuel map over the same speed grid and an even torque grid.
    fuel: GridTable2,
    deac_fuel: Option<GridTable2>,
    deac_max: Option<GridCurves<1>>,
    /// Lowest torque of the fuel map (N·m): below it fuel is interpolated to zero at CTT (Eq 6).
    min_map_torque_nm: f64,
    /// Idle speed (rad/s).
    pub idle_speed_radps: f64,
    /// Maximum speed (rad/s).
    pub max_speed_radps: f64,
    /// Starting speed (rad/s): below it no fuel, no torque (Eq 2, 7). Half the idle speed.
    pub starting_speed_radps: f64,
    /// Rotating inertia (kg·m²).
    pub inertia_kgm2: f64,
    /// Turbo lag, for turbocharged engines.
    pub turbo: Option<TurboLag>,
    /// Lower heating value (J/kg).
    pub lhv_j_per_kg: f64,
    /// Fuel density (kg/m³).
    pub density_kg_per_m3: f64,
    /// Peak power (W).
    pub peak_power_w: f64,
    /// Peak torque (N·m).
    pub peak_torque_nm: f64,
    /// Speed of peak power (rad/s).
    pub peak_power_speed_radps: f64,
}

/// The torque curves at one engine speed, read with a single look-up of the speed axis (the map's
/// curves and its fuel table share that axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Curves {
    /// Speed (rad/s).
    pub w: f64,
    /// Steady full-load torque (N·m); zero above the maximum speed.
    pub wot: f64,
    /// Naturally aspirated line (N·m), at most `wot`.
    pub na: f64,
    /// Closed-throttle torque (N·m).
    pub ctt: f64,
    cell: usize,
    frac: f64,
}

/// Most cells of the even grids the engine's tables are resampled on (per axis).
const MAX_CELLS: usize = 512;

/// Per-step engine state carried between steps.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EngineState {
    /// Boost torque built up above the NA line (N·m), turbo engines only.
    pub boost_torque_nm: f64,
}

impl Engine {
    /// Builds the plant from a map.
    pub fn new(map: EngineMap) -> Result<Self> {
        let w = map.speed_radps.clone();
        let wot = Table1::new("engine wot torque", w.clone(), map.wot_torque_nm.clone())?;
        let na = Table1::new("engine na torque", w.clone(), map.na_torque_nm.clone())?;
        let ctt = Table1::new(
            "engine closed-throttle torque",
            w.clone(),
            map.ctt_torque_nm.clone(),
        )?;
        let curves = GridCurves::resample("engine torque curves", [&wot, &na, &ctt], MAX_CELLS)?;
        let speed_grid = *curves.grid();
        let fuel = GridTable2::resample(
            "engine fuel map",
            &map.fuel_table()?,
            Some(speed_grid),
            (MAX_CELLS, MAX_CELLS),
        )?;
        let (deac_fuel, deac_max) = match &map.deac {
            Some(d) => (
                Some(GridTable2::resample(
                    "engine deactivation fuel",
                    &Table2::new(
                        "engine deactivation fuel",
                        w.clone(),
                        map.torque_nm.clone(),
                        d.fuel_kgps.clone(),
                    )?,
                    Some(speed_grid),
                    (MAX_CELLS, MAX_CELLS),
                )?),
                Some(GridCurves::resample(
                    "engine deactivation max torque",
                    [&Table1::new(
                        "engine deactivation max torque",
                        w,
                        d.max_torque_nm.clone(),
                    )?],
                    MAX_CELLS,
                )?),
            ),
            None => (None, None),
        };
        if !(map.idle_speed_radps > 0.0 && map.max_speed_radps > map.idle_speed_radps) {
            return Err(Error::param(
                "engine",
                "idle_speed",
                "idle speed must be below max speed",
            ));
        }
        let (lhv, rho) = (map.fuel.lhv_j_per_kg(), map.fuel.density_kg_per_m3());
        Ok(Self {
            min_map_torque_nm: map.torque_nm[0],
            idle_speed_radps: map.idle_speed_radps,
            max_speed_radps: map.max_speed_radps,
            starting_speed_radps: 0.5 * map.idle_speed_radps,
            inertia_kgm2: map.inertia_kgm2,
            turbo: map.turbo.then(TurboLag::default),
            lhv_j_per_kg: lhv,
            density_kg_per_m3: rho,
            peak_power_w: map.peak_power_w(),
            peak_torque_nm: map.peak_torque_nm(),
            peak_power_speed_radps: peak_power_speed(&wot, map.max_speed_radps),
            curves,
            fuel,
            deac_fuel,
            deac_max,
            map,
        })
    }

    /// The torque curves at speed `w`.
    #[inline(always)]
    pub fn curves(&self, w: f64) -> Curves {
        let (cell, frac) = self.curves.grid().locate(w);
        let [wot, na, ctt] = self.curves.at_located(cell, frac);
        let wot = if w > self.max_speed_radps { 0.0 } else { wot };
        Curves {
            w,
            wot,
            na: num::min(na, wot),
            ctt,
            cell,
            frac,
        }
    }

    /// Steady-state full-load torque (N·m) at speed `w`.
    #[inline]
    pub fn wot_torque(&self, w: f64) -> f64 {
        self.curves(w).wot
    }

    /// Naturally aspirated torque line (N·m); equals WOT for NA engines.
    #[inline]
    pub fn na_torque(&self, w: f64) -> f64 {
        self.curves(w).na
    }

    /// Closed-throttle (motoring) torque (N·m, ≤ 0).
    #[inline]
    pub fn ctt_torque(&self, w: f64) -> f64 {
        self.curves(w).ctt
    }

    /// Torque available now (N·m): full load for NA engines; for turbo engines the NA line plus the
    /// boost torque built so far.
    #[inline]
    pub fn available_torque(&self, w: f64, st: &EngineState) -> f64 {
        self.available_at(&self.curves(w), st)
    }

    /// [`Self::available_torque`] from curves already read.
    #[inline]
    pub fn available_at(&self, c: &Curves, st: &EngineState) -> f64 {
        match self.turbo {
            None => c.wot,
            Some(_) => (c.na + st.boost_torque_nm).min(c.wot),
        }
    }

    /// Eq 1: torque from the command fraction `cmd` ∈ [0, 1] blended between CTT and the available
    /// maximum. Below the starting speed the engine makes no torque (Eq 1a, 2).
    #[inline]
    pub fn torque_from_command(&self, w: f64, cmd: f64, st: &EngineState) -> f64 {
        if w < self.starting_speed_radps {
            return 0.0;
        }
        let c = cmd.clamp(0.0, 1.0);
        (1.0 - c) * self.ctt_torque(w) + c * self.available_torque(w, st)
    }

    /// Command fraction that gives torque `t` at speed `w` with the torque available now.
    #[inline]
    pub fn command_for_torque(&self, w: f64, t: f64, st: &EngineState) -> f64 {
        let lo = self.ctt_torque(w);
        let hi = self.available_torque(w, st);
        if hi - lo <= 1e-9 {
            return 0.0;
        }
        ((t - lo) / (hi - lo)).clamp(0.0, 1.0)
    }

    /// Advances the turbo state over `dt` for a torque request `t_req` at speed `w`: the boost torque
    /// follows the request above the NA line with the speed-dependent first-order lag, and falls at
    /// once when less is asked (the throttle/wastegate open instantly).
    #[inline]
    pub fn update_turbo(&self, w: f64, t_req: f64, dt: f64, st: &mut EngineState) {
        self.update_turbo_at(&self.curves(w), t_req, dt, st);
    }

    /// [`Self::update_turbo`] from curves already read.
    #[inline]
    pub fn update_turbo_at(&self, c: &Curves, t_req: f64, dt: f64, st: &mut EngineState) {
        if let Some(lag) = self.turbo {
            let target = (t_req - c.na).clamp(0.0, c.wot - c.na);
            if target > st.boost_torque_nm {
                let a = dt / (lag.tau_at(c.w) + dt);
                st.boost_torque_nm += a * (target - st.boost_torque_nm);
            } else {
                st.boost_torque_nm = target;
            }
        }
    }

    /// True when the engine has a deactivation map and the active cylinders can make torque `t`.
    #[inline]
    pub fn deac_can_make(&self, w: f64, t: f64) -> bool {
        match &self.deac_max {
            Some(m) => t <= m.at(w)[0],
            None => false,
        }
    }

    /// True when the engine has cylinder deactivation hardware.
    pub fn has_deac(&self) -> bool {
        self.deac_fuel.is_some()
    }

    /// Hot fuel rate (kg/s) at speed `w` and brake torque `t`, all cylinders or deactivated (Eq 5-7).
    /// Below the map's lowest torque, fuel falls linearly to zero at the closed-throttle torque (Eq 6);
    /// below the starting speed there is no fuel (Eq 7).
    #[inline]
    pub fn fuel_rate(&self, w: f64, t: f64, deac: bool) -> f64 {
        self.fuel_rate_at(&self.curves(w), t, deac)
    }

    /// [`Self::fuel_rate`] from curves already read.
    #[inline(always)]
    pub fn fuel_rate_at(&self, c: &Curves, t: f64, deac: bool) -> f64 {
        if c.w < self.starting_speed_radps {
            return 0.0;
        }
        let table = if deac {
            self.deac_fuel.as_ref().unwrap_or(&self.fuel)
        } else {
            &self.fuel
        };
        if t >= self.min_map_torque_nm {
            return table.at_x_located(c.cell, c.frac, t);
        }
        let ctt = c.ctt;
        let at_min = table.at_x_located(c.cell, c.frac, self.min_map_torque_nm);
        if t <= ctt || self.min_map_torque_nm - ctt <= 1e-9 {
            return 0.0;
        }
        at_min * (t - ctt) / (self.min_map_torque_nm - ctt)
    }

    /// Fuel power (W) for a fuel rate (kg/s).
    #[inline]
    pub fn fuel_power(&self, fuel_kgps: f64) -> f64 {
        fuel_kgps * self.lhv_j_per_kg
    }

    /// Brake mean effective pressure (Pa) of a torque: `BMEP = 4π·T / V_d`.
    #[inline]
    pub fn bmep_pa(&self, t: f64) -> f64 {
        4.0 * std::f64::consts::PI * t / self.map.displacement_m3
    }

    /// Maximum BMEP over the full-load curve (Pa).
    pub fn max_bmep_pa(&self) -> f64 {
        self.bmep_pa(self.peak_torque_nm)
    }

    /// Speed (rad/s) in `[w_lo, w_hi]` at which the engine makes power `p` (W) with the least fuel,
    /// searched on `n` + 1 evenly spaced speeds; `w_lo` when no speed there can make it.
    pub fn best_speed_for_power(&self, p: f64, w_lo: f64, w_hi: f64, n: usize) -> f64 {
        let mut best = (f64::INFINITY, w_lo);
        for i in 0..=n {
            let w = w_lo + (w_hi - w_lo) * i as f64 / n as f64;
            let t = p / w;
            if t > self.wot_torque(w) {
                continue;
            }
            let f = self.fuel_rate(w, t, false);
            if f < best.0 {
                best = (f, w);
            }
        }
        best.1
    }
}

/// Speed of peak power on a full-load curve, searched on a 1 rad/s grid up to the maximum speed.
fn peak_power_speed(wot: &Table1, max_speed: f64) -> f64 {
    let mut best = (0.0, max_speed);
    let mut w = wot.axis().first().max(1.0);
    while w <= max_speed {
        let p = wot.at(w) * w;
        if p > best.0 {
            best = (p, w);
        }
        w += 1.0;
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::{Engine, EngineState};
    use crate::catalog::engines;
    use crate::units::rpm_to_radps;

    #[test]
    fn equations_1_6_and_7() {
        let e = Engine::new(engines::map("eng01").unwrap()).unwrap();
        let st = EngineState::default();
        let w = rpm_to_radps(2000.0);
        let (ctt, wot) = (e.ctt_torque(w), e.wot_torque(w));
        // Eq 1: linear blend between the closed-throttle and full-load curves, and its inverse.
        let t = e.torque_from_command(w, 0.25, &st);
        assert!((t - (0.75 * ctt + 0.25 * wot)).abs() < 1e-12);
        assert!((e.command_for_torque(w, t, &st) - 0.25).abs() < 1e-12);
        // Eq 2 / 1a: no torque below the starting speed.
        assert_eq!(
            e.torque_from_command(0.4 * e.idle_speed_radps, 1.0, &st),
            0.0
        );
        // Eq 6: between CTT and the map's lowest torque, fuel is proportional to (T − CTT).
        let f0 = e.fuel_rate(w, 0.0, false);
        let half = 0.5 * ctt;
        assert!((e.fuel_rate(w, half, false) - 0.5 * f0).abs() < 1e-12 * f0.max(1.0));
        assert_eq!(e.fuel_rate(w, ctt, false), 0.0);
        // Eq 7: no fuel below the starting speed.
        assert_eq!(e.fuel_rate(0.4 * e.idle_speed_radps, 50.0, false), 0.0);
    }
}
