//! Unit tests of the BatPaC tables: the report's mild-BISG example, exactness at every grid point,
//! hand-computed interpolation, errors outside the grid and in blank regions, pack designs.

use super::{
    BatpacQuantity, BatpacTable, ClassGroup, MicroHevBattery, PackAssumptions, PackDesign, PackKind,
};
use crate::catalog::classes::{Performance, VehicleClass};

fn table(kind: PackKind) -> BatpacTable {
    BatpacTable::new(kind).unwrap_or_else(|e| panic!("{kind}: {e}"))
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(1.0)
}

#[test]
fn mild_bisg_example_of_the_report() {
    // "0.403 kWh total energy with 7.69 kW power output ... a manufacturing cost of $294 with a pack
    // mass value of 9.4 kg" (scalars mild_bisg_pack_*). 7.69 kW is a row of Table 25; 0.403 kWh lies
    // 1.5 % of the way from the 0.40 to the 0.60 kWh column, so the interpolation moves the printed
    // (7.69 kW, 0.40 kWh) values by 0.015 of the step to the next column.
    let t = table(PackKind::MildBisg);
    let p = t.lookup(7.69, 0.403).unwrap();
    assert!(close(p.cost_usd, 294.0 + 0.015 * (319.0 - 294.0)), "{p:?}"); // 294.375
    assert!(close(p.mass_kg, 9.4 + 0.015 * (11.4 - 9.4)), "{p:?}"); // 9.43
    assert!(close(p.capacity_ah, 8.59 + 0.015 * (12.80 - 8.59)), "{p:?}"); // 8.653
    assert_eq!(p.cost_usd.round(), 294.0);
    assert_eq!((p.mass_kg * 10.0).round() / 10.0, 9.4);
    // At the grid point itself the printed values come back exactly.
    let g = t.lookup(7.69, 0.40).unwrap();
    assert_eq!((g.cost_usd, g.mass_kg, g.capacity_ah), (294.0, 9.4, 8.59));
}

#[test]
fn every_printed_value_is_returned_at_its_grid_point() {
    for kind in PackKind::ALL {
        let t = table(kind);
        let (file, text) = kind.csv();
        let mut rdr = csv::Reader::from_reader(text.as_bytes());
        let h = rdr.headers().unwrap().clone();
        let col = |name: &str| h.iter().position(|c| c == name).unwrap();
        let (cp, ce) = (col("pack_power_kw"), col("pack_energy_kwh"));
        let mut rows = 0;
        for rec in rdr.records() {
            let rec = rec.unwrap();
            let p: f64 = rec[cp].parse().unwrap();
            let e: f64 = rec[ce].parse().unwrap();
            let i = t.power_axis_kw().iter().position(|&v| v == p).unwrap();
            let j = t.energy_axis_kwh().iter().position(|&v| v == e).unwrap();
            for q in BatpacQuantity::ALL {
                let cell = &rec[col(q.column())];
                let at = t.lookup_quantity(q, p, e);
                if cell.is_empty() {
                    assert_eq!(t.grid_value(q, i, j), None, "{file} ({p}, {e})");
                    assert!(at.is_err(), "{file} ({p}, {e}) {q:?} is blank");
                } else {
                    let v: f64 = cell.parse().unwrap();
                    assert_eq!(t.grid_value(q, i, j), Some(v), "{file} ({p}, {e})");
                    assert_eq!(at.unwrap(), v, "{file} ({p}, {e}) {q:?}");
                }
            }
            rows += 1;
        }
        assert_eq!(rows, t.power_axis_kw().len() * t.energy_axis_kwh().len());
    }
}

#[test]
fn bilinear_inside_a_cell_and_on_grid_lines() {
    let t = table(PackKind::MildBisg);
    // Centre of the first cell: mean of 280, 294, 281, 294.
    let c = t
        .lookup_quantity(BatpacQuantity::CostUsd, 5.5, 0.35)
        .unwrap();
    assert!(close(c, (280.0 + 294.0 + 281.0 + 294.0) / 4.0));
    // A quarter of the way from 9 to 10 kW on the 1.20 kWh column: 17.0 both ends.
    let m = t
        .lookup_quantity(BatpacQuantity::MassKg, 9.25, 1.2)
        .unwrap();
    assert!(close(m, 17.0));
    // Table 26 on the 0.5 kWh line between 10 kW ($509) and 20 kW ($527): the blank 0.3 kWh
    // column has no weight there.
    let hev = table(PackKind::FullHevCompactMidsize);
    let c = hev
        .lookup_quantity(BatpacQuantity::CostUsd, 15.0, 0.5)
        .unwrap();
    assert!(close(c, 518.0));
    assert_eq!(hev.lookup(20.0, 0.5).unwrap().cost_usd, 527.0);
    let si = hev.lookup_si(15.0e3, 0.5 * 3.6e6).unwrap();
    assert!(close(si.cost_usd, 518.0));
    assert!(close(si.capacity_c(), si.capacity_ah * 3600.0));
}

#[test]
fn outside_the_grid_is_an_error_naming_table_quantity_point_and_ranges() {
    let t = table(PackKind::MildBisg);
    for (p, e) in [(4.99, 0.5), (10.01, 0.5), (7.0, 0.29), (7.0, 1.21)] {
        let msg = t.lookup(p, e).unwrap_err().to_string();
        assert!(msg.contains("BatPaC Table 25 (mild_bisg)"), "{msg}");
        assert!(msg.contains("pack_cost_usd"), "{msg}");
        assert!(msg.contains(&format!("({p} kW, {e} kWh)")), "{msg}");
        assert!(msg.contains("power 5-10 kW, energy 0.3-1.2 kWh"), "{msg}");
    }
    assert!(t.lookup(f64::NAN, 0.5).is_err());
    assert!(t.lookup(7.0, f64::INFINITY).is_err());
    // The corners of the grid are inside.
    assert_eq!(t.lookup(10.0, 1.2).unwrap().mass_kg, 17.0);
    assert_eq!(t.lookup(5.0, 0.3).unwrap().capacity_ah, 6.40);
}

#[test]
fn blank_regions_are_errors() {
    let t = table(PackKind::FullHevCompactMidsize);
    // (25 kW, 0.4 kWh) needs (20, 0.3), (30, 0.3) and (30, 0.5), all blank in Table 26.
    let msg = t.lookup(25.0, 0.4).unwrap_err().to_string();
    assert!(msg.contains("BatPaC Table 26"), "{msg}");
    assert!(
        msg.contains("(20 kW, 0.3 kWh), (30 kW, 0.3 kWh), (30 kW, 0.5 kWh)"),
        "{msg}"
    );
    assert!(msg.contains("power 10-100 kW, energy 0.3-3 kWh"), "{msg}");
    assert!(
        msg.contains("at 20 kW: 0.5-3 kWh, at 30 kW: 0.7-3 kWh"),
        "{msg}"
    );
    // A point next to a blank cell needs it as soon as it leaves the grid line.
    assert!(t.lookup(20.0, 0.4).is_err());
    // Table 26 prints no cost at (100 kW, 1.8/2.0 kWh) although mass and capacity are given.
    let mass = t
        .lookup_quantity(BatpacQuantity::MassKg, 100.0, 1.9)
        .unwrap();
    assert!(close(mass, (29.39 + 30.18) / 2.0));
    let msg = t.lookup(100.0, 1.9).unwrap_err().to_string();
    assert!(msg.contains("pack_cost_usd"), "{msg}");
    assert_eq!(
        t.note(6, 8),
        Some("cost cell blank in source although mass and capacity are given")
    );
}

#[test]
fn every_table_builds_and_names_itself() {
    let numbers: Vec<u8> = PackKind::ALL.iter().map(|k| k.table_number()).collect();
    assert_eq!(numbers, (25..=37).collect::<Vec<u8>>());
    for kind in PackKind::ALL {
        assert_eq!(kind.name().parse::<PackKind>().unwrap(), kind);
        assert!(kind
            .csv()
            .0
            .starts_with(&format!("t{}_", kind.table_number())));
        let t = table(kind);
        assert_eq!(t.kind(), kind);
        assert!(t.power_axis_kw().windows(2).all(|w| w[0] < w[1]));
        assert!(t.energy_axis_kwh().windows(2).all(|w| w[0] < w[1]));
    }
    assert!("bev500".parse::<PackKind>().is_err());
    // Table 35's rebuilt capacities carry their notes.
    let t35 = table(PackKind::Bev300SuvPickup);
    assert!(t35.note(0, 0).unwrap().starts_with("T35 cell capacity"));
}

#[test]
fn designs_and_groups_pick_their_tables() {
    use ClassGroup::{CompactMidsize, Hdpuv, SuvPickup};
    for kind in PackKind::ALL {
        let groups: &[ClassGroup] = if kind == PackKind::MildBisg {
            &[CompactMidsize, SuvPickup, Hdpuv]
        } else if kind.name().contains("compact_midsize") {
            &[CompactMidsize]
        } else {
            &[SuvPickup, Hdpuv]
        };
        for &g in groups {
            assert_eq!(PackKind::for_design(kind.design(), g), kind);
        }
    }
    assert_eq!(ClassGroup::of_class(VehicleClass::Midsize), CompactMidsize);
    assert_eq!(ClassGroup::of_class(VehicleClass::Pickup), SuvPickup);
}

#[test]
fn pack_assumptions_of_tables_16_to_22() {
    let hev = PackAssumptions::get(PackDesign::FullHev, ClassGroup::CompactMidsize).unwrap();
    assert_eq!(
        (hev.cells_per_pack, hev.nominal_pack_voltage_v),
        (40, 159.0)
    );
    assert_eq!(hev.cell_chemistry.table_label(), "NMC622-G-Power");
    assert!(close(hev.max_positive_electrode_thickness_m(), 70e-6));
    let bev = PackAssumptions::get(PackDesign::Bev400, ClassGroup::SuvPickup).unwrap();
    assert_eq!(
        (
            bev.cells_per_pack,
            bev.cells_in_parallel,
            bev.modules_per_pack
        ),
        (600, 6, 20)
    );
    assert_eq!(bev.batteries_produced_per_year, 60_000);
    for design in PackDesign::ALL {
        for group in ClassGroup::ALL {
            let a = PackAssumptions::get(design, group).unwrap();
            assert_eq!(
                a.modules_in_row * a.rows_of_modules_per_pack,
                a.modules_per_pack
            );
            // Cells multiply out, except the full-HEV SUV/pickup/HDPUV column (60 × 2 printed, 60
            // cells; see `cells_per_pack`).
            let printed_exception =
                design == PackDesign::FullHev && group != ClassGroup::CompactMidsize;
            if !printed_exception {
                assert_eq!(
                    a.cells_per_module * a.modules_per_pack,
                    a.cells_per_pack,
                    "{design}"
                );
            }
            assert_eq!(a.cell_plant_capacity_gwh, 35.0);
            assert_eq!(a.max_positive_electrode_thickness_um, 70.0);
        }
    }
}

#[test]
fn cell_capacity_parallel_cells_and_voltage_give_the_energy() {
    // E ≈ cell Ah × cells in parallel × nominal V: within 1 % at every grid point of every table.
    for kind in PackKind::ALL {
        let group = if kind.name().contains("compact_midsize") || kind == PackKind::MildBisg {
            ClassGroup::CompactMidsize
        } else {
            ClassGroup::SuvPickup
        };
        let a = PackAssumptions::get(kind.design(), group).unwrap();
        let t = table(kind);
        for (j, &e) in t.energy_axis_kwh().iter().enumerate() {
            for i in 0..t.power_axis_kw().len() {
                if let Some(ah) = t.grid_value(BatpacQuantity::CapacityAh, i, j) {
                    let kwh = a.pack_capacity_ah(ah) * a.nominal_pack_voltage_v / 1e3;
                    assert!((kwh / e - 1.0).abs() < 0.01, "{kind} ({i}, {e}): {kwh} kWh");
                }
            }
        }
    }
}

#[test]
fn micro_hev_battery_tables_23_24() {
    for class in VehicleClass::ALL {
        for perf in [Performance::Base, Performance::Premium] {
            let b = MicroHevBattery::get(class, perf).unwrap();
            assert_eq!(b.cost_usd, 113.0, "{class} {perf}"); // scalars micro_hev_battery_cost
            assert!(b.mass_diesel_kg >= b.mass_gasoline_kg);
        }
    }
    let b = MicroHevBattery::get(VehicleClass::Compact, Performance::Base).unwrap();
    assert_eq!((b.mass_gasoline_kg, b.mass_diesel_kg), (15.0, 20.0));
    let b = MicroHevBattery::get(VehicleClass::Pickup, Performance::Premium).unwrap();
    assert_eq!((b.mass_gasoline_kg, b.mass_diesel_kg), (30.0, 35.0));
}

#[test]
fn malformed_csv_is_a_parse_error() {
    let k = PackKind::MildBisg;
    let head = "pack_power_kw,pack_energy_kwh,pack_cost_usd,pack_mass_kg,cell_capacity_ah\n";
    let missing = format!("{head}1,1,1,1,1\n1,2,1,1,1\n2,1,1,1,1\n");
    assert!(BatpacTable::from_csv(k, "m.csv", &missing).is_err());
    let twice = format!("{head}1,1,1,1,1\n1,1,1,1,1\n2,1,1,1,1\n2,2,1,1,1\n");
    assert!(BatpacTable::from_csv(k, "d.csv", &twice).is_err());
    let bad = format!("{head}1,1,x,1,1\n1,2,1,1,1\n2,1,1,1,1\n2,2,1,1,1\n");
    let msg = BatpacTable::from_csv(k, "b.csv", &bad)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("b.csv: line 2"), "{msg}");
    let ok = format!("{head}1,1,1,1,1\n1,2,,1,1\n2,1,1,1,1\n2,2,1,1,1\n");
    let t = BatpacTable::from_csv(k, "ok.csv", &ok).unwrap();
    assert_eq!(t.grid_value(BatpacQuantity::CostUsd, 0, 1), None);
    assert!(BatpacTable::from_csv(k, "h.csv", "power,energy\n1,1\n").is_err());
}
