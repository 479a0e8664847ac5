//! Calibrated designs of the light-duty engines of the report's Table 64. Where each value comes
//! from, and which friction constants are calibrated on Table 66, is in
//! docs/engine-map-generator.md.

use super::design::{DeacDesign, EngineDesign, Injection, IntakeClosing, TurboDesign, Valvetrain};
use super::FuelKind;

/// The light-duty preset `name` (Table 64 spelling), or `None`.
pub(crate) fn light_duty(name: &str) -> Option<EngineDesign> {
    let d = match name {
        "eng01" => eng01(),
        "eng02" => eng02(),
        "eng03" => eng03(),
        "eng04" => eng04(),
        "eng5b" => eng5b(),
        "eng6a" => low_friction("eng6a", eng02(), 109.0),
        "eng7a" => low_friction("eng7a", eng03(), 114.0),
        "eng8a" => low_friction("eng8a", eng04(), 114.0),
        "eng12" => eng12(),
        "eng12Deac" => with_deac("eng12Deac", eng12(), false),
        "eng13" => eng13(),
        "eng14" => EngineDesign {
            name: "eng14".into(),
            cooled_egr: true,
            ..eng13()
        },
        "eng17" => eng17(),
        "eng18" => eng18(),
        "eng19" => EngineDesign {
            peak_power_kw: 113.0,
            ..with_deac("eng19", eng01(), false)
        },
        "eng20" => EngineDesign {
            peak_power_kw: 113.0,
            // DEAC hardware friction, calibrated as eng04's on Table 66's 0.380 / 0.270 kg/h.
            fmep_constant_bar: 0.515,
            ..with_deac("eng20", eng02(), false)
        },
        "eng21" => with_deac("eng21", eng18(), false),
        "eng22b" => eng22b(),
        "eng23b" => eng23b(),
        "eng23c" => eng23c(),
        "eng26" => eng26(),
        "eng26a" => eng26a(),
        "eng32" => eng32(),
        "eng33" => EngineDesign {
            name: "eng33".into(),
            cooled_egr: true,
            ..eng32()
        },
        "eng34" => with_deac("eng34", eng32(), false),
        "eng36" => eng36(),
        "eng37" => EngineDesign {
            name: "eng37".into(),
            cooled_egr: true,
            ..eng36()
        },
        "eng38" => EngineDesign {
            peak_power_kw: 113.0,
            ..with_deac("eng38", eng36(), false)
        },
        "eng39" => EngineDesign {
            peak_power_kw: 110.0,
            ..with_deac("eng39", eng36(), true)
        },
        "eng40" => EngineDesign {
            peak_power_kw: 110.0,
            ..with_deac("eng40", eng18(), true)
        },
        "eng45" => eng45(),
        "eng46" => with_diesel_deac("eng46", eng45()),
        _ => return None,
    };
    Some(d)
}

/// Deactivation of half the cylinders (or any number, `advanced`), limited by the firing
/// cylinders' full load.
pub(crate) fn deac(active_cylinders: u32, advanced: bool) -> DeacDesign {
    DeacDesign {
        active_cylinders,
        advanced,
        max_bmep_bar: None,
        min_air_fuel_ratio: None,
    }
}

/// `d` renamed, with half of its cylinders deactivatable (or any number, `advanced`).
fn with_deac(name: &str, d: EngineDesign, advanced: bool) -> EngineDesign {
    EngineDesign {
        name: name.into(),
        deac: Some(deac(d.cylinders / 2, advanced)),
        ..d
    }
}

/// `d` renamed, with the SwRI diesel deactivation: three of six cylinders, air-fuel ratio at
/// least 20 (eng46, eng3c, eng1c).
pub(crate) fn with_diesel_deac(name: &str, d: EngineDesign) -> EngineDesign {
    EngineDesign {
        name: name.into(),
        deac: Some(DeacDesign {
            min_air_fuel_ratio: Some(20.0),
            ..deac(3, false)
        }),
        ..d
    }
}

/// Level-1 friction reduction of the report (0.1 bar everywhere, scalar
/// `fmep_reduction_level1`) plus its low-speed valvetrain share.
fn low_friction(name: &str, d: EngineDesign, peak_power_kw: f64) -> EngineDesign {
    EngineDesign {
        name: name.into(),
        peak_power_kw,
        friction_reduction_bar: 0.1,
        friction_reduction_low_speed_bar: VALVETRAIN_LOW_SPEED_BAR,
        ..d
    }
}

/// Low-speed share of the valvetrain friction reduction (bar at idle), one value for the four
/// friction-reduced engines: it puts eng5b, eng6a, eng7a and eng8a within 3.4% of Table 66.
const VALVETRAIN_LOW_SPEED_BAR: f64 = 0.10;

/// eng01: 2.0 L NA PFI DOHC dual-VVT, CR 10.2 (Table 64, eng03 text), baseline of the NA family.
fn eng01() -> EngineDesign {
    EngineDesign {
        compression_ratio: 10.2,
        fmep_constant_bar: 0.416,
        ..EngineDesign::na_pfi_gasoline("eng01", 108.0, 2.0, 4)
    }
}

/// eng02: eng01 plus intake VVL.
fn eng02() -> EngineDesign {
    EngineDesign {
        name: "eng02".into(),
        vvl: true,
        fmep_constant_bar: 0.449,
        ..eng01()
    }
}

/// eng03: eng02 with direct injection and CR raised from 10.2 to 11.0; 113 kW.
fn eng03() -> EngineDesign {
    EngineDesign {
        name: "eng03".into(),
        peak_power_kw: 113.0,
        injection: Injection::Direct,
        compression_ratio: 11.0,
        fmep_constant_bar: 0.448,
        ..eng02()
    }
}

/// eng04: eng03 with two of four cylinders deactivatable. Table 66 gives every DEAC engine
/// 0.380 kg/h on all cylinders and 0.270 deactivated, 8.6% above eng03's idle: the switching
/// lifters and their oil control add friction. The constant meets both figures and eng8a's
/// 0.216 about equally well (-3.9%, -0.2%, +3.4%).
fn eng04() -> EngineDesign {
    EngineDesign {
        fmep_constant_bar: 0.51,
        ..with_deac("eng04", eng03(), false)
    }
}

/// eng5b: eng01 with a single overhead camshaft (one phaser, fixed overlap) and the level-1
/// friction reduction, 109 kW.
fn eng5b() -> EngineDesign {
    EngineDesign {
        valvetrain: Valvetrain::Sohc,
        ..low_friction("eng5b", eng01(), 109.0)
    }
}

/// eng18: eng01 with direct injection (SGDI); CR 11 as the DI engines of the family.
fn eng18() -> EngineDesign {
    EngineDesign {
        name: "eng18".into(),
        peak_power_kw: 113.0,
        injection: Injection::Direct,
        compression_ratio: 11.0,
        fmep_constant_bar: 0.503,
        ..eng01()
    }
}

/// eng12: 1.6 L turbo DI DOHC VVT VVL, boost 1.53, "18 bar" (Table 64).
fn eng12() -> EngineDesign {
    EngineDesign {
        name: "eng12".into(),
        peak_power_kw: 132.0,
        displacement_l: 1.6,
        compression_ratio: 10.0,
        injection: Injection::Direct,
        vvl: true,
        turbo: Some(TurboDesign {
            max_boost_ratio: 1.53,
            e_charger: false,
        }),
        fmep_constant_bar: 0.150,
        max_speed_rpm: 6000.0,
        ..eng01()
    }
}

/// eng13: eng12 downsized to 1.2 L, boost 2.04, "24 bar" (Table 64).
fn eng13() -> EngineDesign {
    EngineDesign {
        name: "eng13".into(),
        peak_power_kw: 133.0,
        displacement_l: 1.2,
        compression_ratio: 9.5,
        turbo: Some(TurboDesign {
            max_boost_ratio: 2.04,
            e_charger: false,
        }),
        fmep_constant_bar: 0.275,
        ..eng12()
    }
}

/// eng17: 2.2 L four-cylinder turbodiesel, 140 kW. The report gives no details: CR 16, boost
/// 2.8, 24 bar (420 N m) and a 86 x 94 mm bore and stroke are typical of the class.
fn eng17() -> EngineDesign {
    EngineDesign {
        name: "eng17".into(),
        fuel: FuelKind::Diesel,
        peak_power_kw: 140.0,
        displacement_l: 2.2,
        stroke_to_bore: 94.0 / 86.0,
        compression_ratio: 16.0,
        injection: Injection::Direct,
        turbo: Some(TurboDesign {
            max_boost_ratio: 2.8,
            e_charger: false,
        }),
        max_bmep_bar: Some(24.0),
        fmep_constant_bar: 0.40,
        idle_speed_rpm: 750.0,
        max_speed_rpm: 4600.0,
        ..eng01()
    }
}

/// eng22b: 2.5 L NA Atkinson, DOHC VVT, port injection, CR 14, 132 kW.
fn eng22b() -> EngineDesign {
    EngineDesign {
        name: "eng22b".into(),
        peak_power_kw: 132.0,
        displacement_l: 2.5,
        compression_ratio: 14.0,
        intake_closing: IntakeClosing::Atkinson,
        fmep_constant_bar: ATKINSON_FMEP_CONSTANT_BAR,
        ..eng01()
    }
}

/// eng23b: 2.0 L Miller, variable-geometry turbo, VVT, VVL, DI, cooled EGR, CR 12, 139 kW. The
/// report gives no boost level; 1.8 is assumed.
fn eng23b() -> EngineDesign {
    EngineDesign {
        name: "eng23b".into(),
        peak_power_kw: 139.0,
        displacement_l: 2.0,
        compression_ratio: 12.0,
        intake_closing: IntakeClosing::Miller,
        cooled_egr: true,
        turbo: Some(TurboDesign {
            max_boost_ratio: 1.8,
            e_charger: false,
        }),
        ..eng12()
    }
}

/// eng23c: eng23b's Miller engine with an e-charger instead of VVL, 139 kW.
fn eng23c() -> EngineDesign {
    EngineDesign {
        name: "eng23c".into(),
        vvl: false,
        turbo: Some(TurboDesign {
            max_boost_ratio: 1.8,
            e_charger: true,
        }),
        ..eng23b()
    }
}

/// eng26: the MY 2010 Prius 1.8 L Atkinson engine (80.5 x 88.3 mm, CR 13, PFI, cooled EGR,
/// 73 kW at 5,200 rpm), efficiency "scaled up to match the MY 2017 Prius".
fn eng26() -> EngineDesign {
    EngineDesign {
        name: "eng26".into(),
        peak_power_kw: 73.0,
        displacement_l: 1.8,
        stroke_to_bore: 88.3 / 80.5,
        compression_ratio: 13.0,
        intake_closing: IntakeClosing::Atkinson,
        cooled_egr: true,
        fmep_constant_bar: ATKINSON_FMEP_CONSTANT_BAR,
        idle_speed_rpm: 1000.0,
        max_speed_rpm: 5200.0,
        ..eng01()
    }
}

/// eng26a: 2.0 L turbo DI VVT with cooled EGR and a variable compression ratio 9/12, boost
/// 2.09, 180 kW.
fn eng26a() -> EngineDesign {
    EngineDesign {
        name: "eng26a".into(),
        peak_power_kw: 180.0,
        displacement_l: 2.0,
        compression_ratio: 9.0,
        compression_ratio_high: Some(12.0),
        vvl: false,
        cooled_egr: true,
        turbo: Some(TurboDesign {
            max_boost_ratio: 2.09,
            e_charger: false,
        }),
        ..eng12()
    }
}

/// Friction constant of the Atkinson engines, calibrated on eng32's Table 66 idle (0.328 kg/h)
/// and used for eng22b and eng26, which Table 66 does not list.
const ATKINSON_FMEP_CONSTANT_BAR: f64 = 0.160;

/// eng32: 2.5 L NA Atkinson DOHC VVT DI, CR 13, 132 kW.
fn eng32() -> EngineDesign {
    EngineDesign {
        name: "eng32".into(),
        peak_power_kw: 132.0,
        displacement_l: 2.5,
        compression_ratio: 13.0,
        intake_closing: IntakeClosing::Atkinson,
        fmep_constant_bar: ATKINSON_FMEP_CONSTANT_BAR,
        ..eng18()
    }
}

/// eng36: 1.6 L turbo DOHC VVT DI, CR 10.5, boost 1.67, 144 kW (no VVL); eng12's friction.
fn eng36() -> EngineDesign {
    EngineDesign {
        name: "eng36".into(),
        peak_power_kw: 144.0,
        compression_ratio: 10.5,
        vvl: false,
        turbo: Some(TurboDesign {
            max_boost_ratio: 1.67,
            e_charger: false,
        }),
        ..eng12()
    }
}

/// eng45: GM Duramax 3.0 L I6 turbodiesel (SwRI): 84 x 90 mm, CR 15, variable-geometry turbo,
/// 26 bar BMEP flat from 1,500 to 3,000 rpm, 213 kW; boost 3.2 assumed (the report gives none).
pub(crate) fn eng45() -> EngineDesign {
    EngineDesign {
        name: "eng45".into(),
        fuel: FuelKind::Diesel,
        peak_power_kw: 213.0,
        displacement_l: 3.0,
        cylinders: 6,
        stroke_to_bore: 90.0 / 84.0,
        compression_ratio: 15.0,
        injection: Injection::Direct,
        turbo: Some(TurboDesign {
            max_boost_ratio: 3.2,
            e_charger: false,
        }),
        max_bmep_bar: Some(26.0),
        fmep_constant_bar: 0.30,
        idle_speed_rpm: 700.0,
        max_speed_rpm: 4500.0,
        ..eng01()
    }
}
