//! Electric machine with its inverter (report "Electric Machine Models", Eq 44-52; map sources of
//! Table 68; peak-efficiency scaling and torque ratios of Tables 69-70; mass from the regression of
//! "Electric Drive System Weight Determination").
//!
//! A machine is built once per set of parameters and shared ([`ElectricMachine::shared`]); the
//! time-step loop only reads it. It holds:
//! - the peak torque envelope of Eq 48 and 50: constant torque `T_peak` up to the base speed, then
//!   constant power `P_peak / |ω|` up to the maximum speed, zero beyond; the same for motoring and
//!   regeneration (the source maps are four-quadrant and symmetric). The continuous curves of Eq 47
//!   and 49 are the peak ones divided by the ratio listed after Tables 69-70;
//! - a four-quadrant loss map on an evenly spaced (speed, torque) grid, generated from a physical
//!   loss model of the source machine of Table 68 and scaled to the peak efficiency of Tables 69-70
//!   (`loss_map`; the source machines' published figures are in `sources`);
//! - rotor inertia, mass, and the heat-index time constant of Eq 52.
//!
//! Sign convention: speed and torque are signed; `T ω > 0` is motoring (the machine draws from the
//! bus), `T ω < 0` generating. Electrical power is positive when drawn from the bus.
//!
//! Layout: this file (parameters, build, step functions); `sources` (Table 68's machines as
//! published); `loss_map` (loss model, grid, scaling); `heat` (Eq 46 and 52); tests in `tests`.

mod heat;
pub mod loss_map;
pub mod sources;
#[cfg(test)]
mod tests;

use std::sync::Arc;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::cache::Memo;
use crate::catalog::electrification::{
    em_map_source, em_mass_kg, em_peak_efficiency, fixed_em_peak_power_w,
    peak_to_continuous_torque_ratio, ElectrifiedPowertrain, EmMapId, Fleet, Motor,
};
use crate::error::{Error, Result};
use crate::num;

pub use heat::{EmHeatState, HEAT_INDEX_START, HEAT_TIME_CONSTANT_S};
pub use loss_map::{LossMap, LossSplit, LOSS_SPLIT};
pub use sources::{source_machine, SourceMachine, ROTOR_INERTIA_KGM2_PER_NM};

/// Component name used in errors.
const COMPONENT: &str = "electric_machine";

/// Parameters of an electric machine as a vehicle file gives them. Values left out come from the
/// catalog for the vehicle's powertrain and fleet ([`CatalogContext`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElectricMachineParams {
    /// Map of Table 68 (`"EM1"` … `"EM5"`).
    #[serde(
        serialize_with = "serialize_map_id",
        deserialize_with = "deserialize_map_id"
    )]
    pub map: EmMapId,
    /// Peak mechanical power (kW).
    pub power_kw: f64,
    /// Peak efficiency the map is scaled to (%); default Tables 69-70.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_efficiency_pct: Option<f64>,
    /// Peak over continuous torque; default the lists after Tables 69-70.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_to_continuous_torque_ratio: Option<f64>,
    /// Heat-index time constant τ of Eq 52 (s); default [`HEAT_TIME_CONSTANT_S`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heat_time_constant_s: Option<f64>,
    /// Rotor inertia (kg·m²); default [`ROTOR_INERTIA_KGM2_PER_NM`] times the peak torque.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia_kgm2: Option<f64>,
    /// Whether the machine can regenerate; default true except for micro-HEVs (report "Electric
    /// Machines": the 12 V machine has no regenerative braking).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regen: Option<bool>,
}

/// The powertrain a machine belongs to, for the parameters a vehicle file leaves out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CatalogContext {
    /// Fleet (Tables 69 or 70).
    pub fleet: Fleet,
    /// Powertrain.
    pub powertrain: ElectrifiedPowertrain,
    /// Which machine of the powertrain.
    pub motor: Motor,
}

fn serialize_map_id<S: Serializer>(id: &EmMapId, s: S) -> std::result::Result<S::Ok, S::Error> {
    s.serialize_str(id.label())
}

fn deserialize_map_id<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<EmMapId, D::Error> {
    let s = String::deserialize(d)?;
    parse_map_id(&s).map_err(serde::de::Error::custom)
}

/// Parses a map label of Table 68 (`EM1` … `EM5`, any case).
pub fn parse_map_id(s: &str) -> Result<EmMapId> {
    const IDS: [EmMapId; 5] = [
        EmMapId::Em1,
        EmMapId::Em2,
        EmMapId::Em3,
        EmMapId::Em4,
        EmMapId::Em5,
    ];
    IDS.into_iter()
        .find(|id| id.label().eq_ignore_ascii_case(s.trim()))
        .ok_or_else(|| Error::UnknownName {
            kind: "electric machine map (Table 68)".into(),
            name: s.into(),
            known: "EM1, EM2, EM3, EM4, EM5".into(),
        })
}

/// Fully resolved machine parameters, SI: the key of the machine cache.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResolvedParams {
    /// Map of Table 68.
    pub map: EmMapId,
    /// Peak power (W).
    pub peak_power_w: f64,
    /// Peak efficiency (fraction).
    pub peak_efficiency: f64,
    /// Peak over continuous torque.
    pub torque_ratio: f64,
    /// Heat-index time constant (s).
    pub heat_time_constant_s: f64,
    /// Rotor inertia (kg·m²); `None` for the scaling rule.
    pub inertia_kgm2: Option<f64>,
    /// Regeneration available.
    pub regen: bool,
}

impl ElectricMachineParams {
    /// Fills the values left out from the catalog (`context`), converts to SI and checks ranges.
    /// A value left out with no context to take it from is refused, naming the field.
    pub fn resolve(&self, context: Option<CatalogContext>) -> Result<ResolvedParams> {
        let missing = |field: &str, what: &str| {
            Error::param(
                COMPONENT,
                field,
                format!("not given, and no powertrain and fleet to take {what} from"),
            )
        };
        let peak_efficiency = match (self.peak_efficiency_pct, context) {
            (Some(pct), _) => pct / 100.0,
            (None, Some(c)) => em_peak_efficiency(c.fleet, c.powertrain)?,
            (None, None) => return Err(missing("peak_efficiency_pct", "Tables 69-70")),
        };
        let torque_ratio = match (self.peak_to_continuous_torque_ratio, context) {
            (Some(r), _) => r,
            (None, Some(c)) => peak_to_continuous_torque_ratio(c.fleet, c.powertrain, c.motor)?,
            (None, None) => {
                return Err(missing(
                    "peak_to_continuous_torque_ratio",
                    "the ratios after Tables 69-70",
                ))
            }
        };
        let regen = self.regen.unwrap_or_else(
            || !matches!(context, Some(c) if c.powertrain == ElectrifiedPowertrain::Micro),
        );
        let resolved = ResolvedParams {
            map: self.map,
            peak_power_w: self.power_kw * 1e3,
            peak_efficiency,
            torque_ratio,
            heat_time_constant_s: self.heat_time_constant_s.unwrap_or(HEAT_TIME_CONSTANT_S),
            inertia_kgm2: self.inertia_kgm2,
            regen,
        };
        resolved.validate()?;
        Ok(resolved)
    }
}

impl ResolvedParams {
    /// Checks every value's range, naming the parameter (as a vehicle file spells it).
    pub fn validate(&self) -> Result<()> {
        let check = |ok: bool, field: &str, reason: String| {
            if ok {
                Ok(())
            } else {
                Err(Error::param(COMPONENT, field, reason))
            }
        };
        let p_kw = self.peak_power_w / 1e3;
        check(
            p_kw.is_finite() && p_kw > 0.0 && p_kw <= 2000.0,
            "power_kw",
            format!("{p_kw} must be above 0 and at most 2000 kW"),
        )?;
        let pct = self.peak_efficiency * 100.0;
        check(
            (50.0..=99.9).contains(&pct),
            "peak_efficiency_pct",
            format!("{pct} must be between 50 and 99.9 %"),
        )?;
        check(
            (1.0..=10.0).contains(&self.torque_ratio),
            "peak_to_continuous_torque_ratio",
            format!("{} must be between 1 and 10", self.torque_ratio),
        )?;
        check(
            self.heat_time_constant_s.is_finite()
                && self.heat_time_constant_s > 0.0
                && self.heat_time_constant_s <= 3600.0,
            "heat_time_constant_s",
            format!(
                "{} must be above 0 and at most 3600 s",
                self.heat_time_constant_s
            ),
        )?;
        if let Some(j) = self.inertia_kgm2 {
            check(
                j.is_finite() && (0.0..=10.0).contains(&j),
                "inertia_kgm2",
                format!("{j} must be between 0 and 10 kg·m²"),
            )?;
        }
        Ok(())
    }

    /// The cache key: every value, floats by their bits.
    fn key(&self) -> (EmMapId, [u64; 5], bool) {
        (
            self.map,
            [
                self.peak_power_w.to_bits(),
                self.peak_efficiency.to_bits(),
                self.torque_ratio.to_bits(),
                self.heat_time_constant_s.to_bits(),
                self.inertia_kgm2.map_or(u64::MAX, f64::to_bits),
            ],
            self.regen,
        )
    }
}

/// Machines already built, by their resolved parameters: one per map and sized power in use
/// (about 80 KB each), so at most ~20 MB.
static MACHINES: Memo<(EmMapId, [u64; 5], bool), ElectricMachine> = Memo::new(256);

/// An electric machine with its inverter, ready for the time-step loop.
#[derive(Debug, Clone, PartialEq)]
pub struct ElectricMachine {
    /// Map of Table 68 the machine was generated from.
    pub map: EmMapId,
    /// Peak mechanical power (W).
    pub peak_power_w: f64,
    /// Peak torque (N·m), from standstill to the base speed.
    pub peak_torque_nm: f64,
    /// Base speed (rad/s), the source machine's.
    pub base_speed_radps: f64,
    /// Maximum speed (rad/s), the source machine's.
    pub max_speed_radps: f64,
    /// Peak over continuous torque (Tables 69-70).
    pub torque_ratio: f64,
    /// Peak efficiency of the map (fraction).
    pub peak_efficiency: f64,
    /// Heat-index time constant τ of Eq 52 (s).
    pub heat_time_constant_s: f64,
    /// Rotor inertia (kg·m²).
    pub inertia_kgm2: f64,
    /// Mass with controller (kg), report regression `0.0639176 · P(kW) + 46.0497`.
    pub mass_kg: f64,
    /// Whether the machine regenerates (false: the regeneration curves are zero).
    pub regen: bool,
    /// The scaled loss map.
    pub loss: LossMap,
    /// Bounds of the electrical power's magnitude anywhere within the torque envelope (W):
    /// motoring `P_peak + max loss`, generating `P_peak − min(min loss, 0)` (the map interpolates
    /// between its nodes, so no value passes them).
    pub max_electrical_w: (f64, f64),
    /// `1 / torque_ratio`.
    continuous_fraction: f64,
    /// `0.3 / τ` (Eq 52), per second.
    heat_rate_per_s: f64,
}

impl ElectricMachine {
    /// Builds a machine (not shared; see [`Self::shared`]).
    pub fn new(p: &ResolvedParams) -> Result<Self> {
        p.validate()?;
        let src = source_machine(p.map);
        let base_speed = src.base_speed_radps();
        let max_speed = src.max_speed_radps();
        let peak_torque = p.peak_power_w / base_speed;
        let loss = loss_map::build(
            &LOSS_SPLIT,
            peak_torque,
            base_speed,
            max_speed,
            p.peak_efficiency,
        )?;
        let (loss_lo, loss_hi) = loss.table.value_range();
        let max_electrical_w = (p.peak_power_w + loss_hi, p.peak_power_w - loss_lo.min(0.0));
        Ok(Self {
            max_electrical_w,
            map: p.map,
            peak_power_w: p.peak_power_w,
            peak_torque_nm: peak_torque,
            base_speed_radps: base_speed,
            max_speed_radps: max_speed,
            torque_ratio: p.torque_ratio,
            peak_efficiency: p.peak_efficiency,
            heat_time_constant_s: p.heat_time_constant_s,
            inertia_kgm2: p
                .inertia_kgm2
                .unwrap_or(ROTOR_INERTIA_KGM2_PER_NM * peak_torque),
            mass_kg: em_mass_kg(p.peak_power_w),
            regen: p.regen,
            loss,
            continuous_fraction: 1.0 / p.torque_ratio,
            heat_rate_per_s: heat::HEAT_RANGE / p.heat_time_constant_s,
        })
    }

    /// The machine of these parameters, built the first time and shared after that (the same
    /// `Arc` for the same parameters; a shared machine is bitwise the one [`Self::new`] builds).
    pub fn shared(p: &ResolvedParams) -> Result<Arc<Self>> {
        p.validate()?;
        MACHINES.get_or_try_insert(p.key(), || Self::new(p))
    }

    /// The machine of a vehicle file's parameters, the values left out taken from `context`.
    pub fn from_params(
        params: &ElectricMachineParams,
        context: Option<CatalogContext>,
    ) -> Result<Arc<Self>> {
        Self::shared(&params.resolve(context)?)
    }

    /// The catalog's machine for one motor of a powertrain in a fleet: map from Table 68, peak
    /// efficiency and torque ratio from Tables 69-70, regeneration except for micro-HEVs. The
    /// peak power is `peak_power_w`, or when `None` the fixed power of micro-HEVs (5 kW) and BISG
    /// mild hybrids (10 kW).
    pub fn from_catalog(
        fleet: Fleet,
        powertrain: ElectrifiedPowertrain,
        motor: Motor,
        peak_power_w: Option<f64>,
    ) -> Result<Arc<Self>> {
        let row = em_map_source(fleet, powertrain)?;
        let map = match motor {
            Motor::Motor1 => row.motor1.id,
            Motor::Motor2 => {
                row.motor2
                    .ok_or_else(|| {
                        Error::param(
                            COMPONENT,
                            "motor",
                            format!(
                                "Table 68 gives {powertrain} ({}) a single machine, no motor 2",
                                row.label
                            ),
                        )
                    })?
                    .id
            }
        };
        let power_w = peak_power_w
            .or_else(|| fixed_em_peak_power_w(powertrain))
            .ok_or_else(|| {
                Error::param(
                    COMPONENT,
                    "power_kw",
                    format!("{powertrain} machines are sized: a peak power is needed"),
                )
            })?;
        let params = ElectricMachineParams {
            map,
            power_kw: power_w / 1e3,
            peak_efficiency_pct: None,
            peak_to_continuous_torque_ratio: None,
            heat_time_constant_s: None,
            inertia_kgm2: None,
            regen: None,
        };
        Self::from_params(
            &params,
            Some(CatalogContext {
                fleet,
                powertrain,
                motor,
            }),
        )
    }

    // -----------------------------------------------------------------------------------------
    // Torque curves (Eq 47-50).

    /// Peak motoring torque magnitude (N·m) at speed `w` (rad/s), Eq 48: `T_peak` up to the base
    /// speed, `P_peak / |w|` above, zero beyond the maximum speed.
    #[inline]
    pub fn peak_motor_torque_nm(&self, w: f64) -> f64 {
        let w = w.abs();
        if w > self.max_speed_radps {
            0.0
        } else if w <= self.base_speed_radps {
            self.peak_torque_nm
        } else {
            self.peak_power_w / w
        }
    }

    /// Continuous motoring torque magnitude (N·m), Eq 47: the peak one over the torque ratio.
    #[inline]
    pub fn continuous_motor_torque_nm(&self, w: f64) -> f64 {
        self.peak_motor_torque_nm(w) * self.continuous_fraction
    }

    /// Peak regenerative (braking) torque magnitude (N·m), Eq 50: the motoring curve, or zero for
    /// a machine without regeneration.
    #[inline]
    pub fn peak_regen_torque_nm(&self, w: f64) -> f64 {
        if self.regen {
            self.peak_motor_torque_nm(w)
        } else {
            0.0
        }
    }

    /// Continuous regenerative torque magnitude (N·m), Eq 49.
    #[inline]
    pub fn continuous_regen_torque_nm(&self, w: f64) -> f64 {
        self.peak_regen_torque_nm(w) * self.continuous_fraction
    }

    /// Largest motoring torque magnitude (N·m) at speed `w` and heat index `h`, Eq 46:
    /// `T_cont h + T_peak (1 − h)`, with `h` held to [0, 1].
    #[inline]
    pub fn max_motor_torque_nm(&self, w: f64, heat_index: f64) -> f64 {
        let h = num::clamp(heat_index, 0.0, 1.0);
        let peak = self.peak_motor_torque_nm(w);
        peak * self.continuous_fraction * h + peak * (1.0 - h)
    }

    /// Largest regenerative torque magnitude (N·m) at speed `w` and heat index `h`, Eq 46.
    #[inline]
    pub fn max_regen_torque_nm(&self, w: f64, heat_index: f64) -> f64 {
        let h = num::clamp(heat_index, 0.0, 1.0);
        let peak = self.peak_regen_torque_nm(w);
        peak * self.continuous_fraction * h + peak * (1.0 - h)
    }

    // -----------------------------------------------------------------------------------------
    // Losses and electrical power.

    /// Loss of machine and inverter (W) at speed `w` (rad/s) and torque `t` (N·m), from the
    /// map; reverse rotation mirrors forward rotation.
    #[inline]
    pub fn loss_w(&self, w: f64, t: f64) -> f64 {
        let t_fwd = if w < 0.0 { -t } else { t };
        self.loss.table.at(w.abs(), t_fwd)
    }

    /// Electrical power drawn from the bus (W, negative when charging it): `T ω + loss`,
    /// inverter losses included.
    #[inline]
    pub fn electrical_power_w(&self, w: f64, t: f64) -> f64 {
        t * w + self.loss_w(w, t)
    }

    /// The torque (N·m) of smallest magnitude whose electrical power at speed `w` is `p_w`
    /// (Eq 51 read backwards: the torque an electrical power limit allows), held to the peak
    /// envelope (and to zero on the regeneration side for a machine without it). At a fixed
    /// speed the electrical power is piecewise linear in torque between the map's torque nodes,
    /// so the result is exact for the map; the search walks at most half the torque axis.
    pub fn torque_for_electrical_power(&self, w: f64, p_w: f64) -> f64 {
        let speed = w.abs();
        let dir = if w < 0.0 { -1.0 } else { 1.0 };
        let table = &self.loss.table;
        let y = table.y_grid();
        let (i, fx) = table.x_grid().locate(speed);
        let p_at = |t: f64| t * speed + table.at_x_located(i, fx, t);
        let mid = y.cells() / 2;
        let p0 = p_at(y.node(mid));
        let up = p_w >= p0;
        let mut prev_t = y.node(mid);
        let mut prev_p = p0;
        let mut found = None;
        for k in 1..=mid {
            let j = if up { mid + k } else { mid - k };
            let t = y.node(j);
            let p = p_at(t);
            if (up && p >= p_w) || (!up && p <= p_w) {
                let f = if p != prev_p {
                    (p_w - prev_p) / (p - prev_p)
                } else {
                    0.0
                };
                found = Some(prev_t + f * (t - prev_t));
                break;
            }
            prev_t = t;
            prev_p = p;
        }
        let t = found.unwrap_or(prev_t);
        let t = if t >= 0.0 {
            num::min(t, self.peak_motor_torque_nm(speed))
        } else {
            num::max(t, -self.peak_regen_torque_nm(speed))
        };
        t * dir
    }

    /// Bus current (A) for an electrical power (W) at bus voltage `v` (V), Eq 44: `I = P / V`;
    /// `v` must be positive (it is the battery's terminal voltage).
    #[inline]
    pub fn current_a(p_elec_w: f64, v: f64) -> f64 {
        p_elec_w / v
    }

    /// Efficiency at a point: `P_mech / P_elec` motoring, `P_elec / P_mech` generating, zero at
    /// zero mechanical power (and when generating does not cover the losses).
    pub fn efficiency(&self, w: f64, t: f64) -> f64 {
        let p_mech = t * w;
        let p_elec = self.electrical_power_w(w, t);
        if p_mech > 0.0 {
            p_mech / p_elec
        } else if p_mech < 0.0 {
            num::max(p_elec / p_mech, 0.0)
        } else {
            0.0
        }
    }

    // -----------------------------------------------------------------------------------------
    // Heat index (Eq 46 and 52).

    /// The heat index after a step of `dt_s` at speed `w` and torque `t` (Eq 52); see
    /// [`EmHeatState`].
    #[inline]
    pub fn update_heat(&self, state: EmHeatState, w: f64, t: f64, dt_s: f64) -> EmHeatState {
        let speed = num::min(w.abs(), self.max_speed_radps);
        let t_cont = self.peak_motor_torque_nm(speed) * self.continuous_fraction;
        state.advanced(self.heat_rate_per_s * (t.abs() / t_cont - 1.0), dt_s)
    }
}
