//! Designs of the heavy-duty pickup and van engines of the report's Table 67 (SwRI maps): the
//! Ford 7.3 L V8 gasoline family, the GM Duramax 3.0 L and the Cummins 6.7 L diesels. Where
//! each value comes from is in docs/engine-map-generator.md.

use super::design::{DeacDesign, EngineDesign, Injection, TurboDesign, Valvetrain};
use super::presets::{deac, eng45, with_diesel_deac};
use super::FuelKind;

/// The heavy-duty preset `name` (Table 67 spelling), or `None`.
pub(crate) fn heavy_duty(name: &str) -> Option<EngineDesign> {
    let d = match name {
        "eng4a" => eng4a(),
        "eng4b" => eng4b(),
        "eng4c" => EngineDesign {
            name: "eng4c".into(),
            // One bank of four deactivated, used up to 4 bar BMEP (scalar eng4c_deac_max_bmep).
            deac: Some(DeacDesign {
                max_bmep_bar: Some(4.0),
                ..deac(4, false)
            }),
            ..eng4b()
        },
        "eng4d" => eng4d(),
        "eng3a" => EngineDesign {
            name: "eng3a".into(),
            ..eng45()
        },
        "eng3c" => with_diesel_deac("eng3c", eng45()),
        "eng1a" => eng1a(),
        "eng1c" => with_diesel_deac("eng1c", eng1a()),
        _ => return None,
    };
    Some(d)
}

/// eng4a: Ford 7.3 L NA V8, port injection, cam-in-block two-valve pushrod valvetrain with one
/// cam phaser, CR 10.5, 324 kW; 107.2 x 101 mm bore and stroke, 6,000 rpm.
fn eng4a() -> EngineDesign {
    EngineDesign {
        stroke_to_bore: 101.0 / 107.2,
        compression_ratio: 10.5,
        valvetrain: Valvetrain::Ohv,
        idle_speed_rpm: 600.0,
        max_speed_rpm: 6000.0,
        ..EngineDesign::na_pfi_gasoline("eng4a", 324.0, 7.3, 8)
    }
}

/// eng4b: eng4a with direct injection and CR 11.5.
fn eng4b() -> EngineDesign {
    EngineDesign {
        name: "eng4b".into(),
        injection: Injection::Direct,
        compression_ratio: 11.5,
        ..eng4a()
    }
}

/// eng4d: eng4a turbocharged with DI, four valves and independent cam phasers, CR 9.5, rated
/// 256 kW at 14.5 bar BMEP over a narrower speed range (4,000 rpm). Boost 1.6 assumed.
fn eng4d() -> EngineDesign {
    EngineDesign {
        name: "eng4d".into(),
        peak_power_kw: 256.0,
        injection: Injection::Direct,
        valvetrain: Valvetrain::Dohc,
        compression_ratio: 9.5,
        turbo: Some(TurboDesign {
            max_boost_ratio: 1.6,
            e_charger: false,
        }),
        max_bmep_bar: Some(14.5),
        max_speed_rpm: 4000.0,
        ..eng4a()
    }
}

/// eng1a: Cummins B6.7 I6 diesel (107 x 124 mm, CR 19, variable-geometry turbo): 920 N m
/// (17.3 bar) from 1,300 to 1,900 rpm, 199 kW (Table 67) near 2,400 rpm. Boost 2.5 assumed.
fn eng1a() -> EngineDesign {
    EngineDesign {
        name: "eng1a".into(),
        fuel: FuelKind::Diesel,
        peak_power_kw: 199.0,
        displacement_l: 6.7,
        cylinders: 6,
        stroke_to_bore: 124.0 / 107.0,
        compression_ratio: 19.0,
        injection: Injection::Direct,
        valvetrain: Valvetrain::Ohv,
        vvt: false,
        turbo: Some(TurboDesign {
            max_boost_ratio: 2.5,
            e_charger: false,
        }),
        max_bmep_bar: Some(920.0 * 4.0 * std::f64::consts::PI / 6.7e-3 / 1e5),
        idle_speed_rpm: 700.0,
        max_speed_rpm: 2800.0,
        ..eng4a()
    }
}
