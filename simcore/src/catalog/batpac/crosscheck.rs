//! Cross-check of the embedded BatPaC copies against the shared seed tables they were copied from:
//! byte equality of every file, then every value the catalog holds against the shared cell it came
//! from. Skipped, with a message, where the shared folder is absent.

use std::path::{Path, PathBuf};

use super::{
    BatpacQuantity, BatpacTable, ClassGroup, MicroHevBattery, PackAssumptions, PackDesign, PackKind,
};
use crate::catalog::classes::{Performance, VehicleClass};

/// The shared seed tables. From simcore's manifest directory (`<repo>/simcore`) they are
/// `<repo>/../shared/data/seed-tables`; adjust here if the layout moves.
const SHARED_SEED_DIR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../shared/data/seed-tables/"
);

/// The shared folder, or `None` (with a message) when it is not there.
pub(crate) fn shared_dir() -> Option<PathBuf> {
    let dir = Path::new(SHARED_SEED_DIR);
    if dir.is_dir() {
        Some(dir.to_path_buf())
    } else {
        println!("skipped: shared seed tables not found at {SHARED_SEED_DIR}");
        None
    }
}

/// A shared file's text, asserted byte-equal to the embedded copy.
fn shared_copy(dir: &Path, (file, embedded): (&str, &str)) -> String {
    let shared = std::fs::read_to_string(dir.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
    assert!(
        shared.as_bytes() == embedded.as_bytes(),
        "{file}: embedded copy differs"
    );
    shared
}

/// Rows of a CSV as header-keyed string cells.
fn records(text: &str) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut rdr = csv::Reader::from_reader(text.as_bytes());
    let h = rdr.headers().unwrap().clone();
    rdr.records()
        .map(|r| {
            let r = r.unwrap();
            h.iter()
                .map(str::to_string)
                .zip(r.iter().map(str::to_string))
                .collect()
        })
        .collect()
}

fn num(cell: &str) -> f64 {
    cell.parse()
        .unwrap_or_else(|_| panic!("`{cell}` is not a number"))
}

#[test]
fn lookup_tables_equal_the_shared_tables() {
    let Some(dir) = shared_dir() else { return };
    for kind in PackKind::ALL {
        let shared = shared_copy(&dir, kind.csv());
        let t = BatpacTable::new(kind).unwrap();
        let rows = records(&shared);
        assert_eq!(
            rows.len(),
            t.power_axis_kw().len() * t.energy_axis_kwh().len()
        );
        for r in rows {
            let (p, e) = (num(&r["pack_power_kw"]), num(&r["pack_energy_kwh"]));
            let i = t.power_axis_kw().iter().position(|&v| v == p).unwrap();
            let j = t.energy_axis_kwh().iter().position(|&v| v == e).unwrap();
            for q in BatpacQuantity::ALL {
                let cell = &r[q.column()];
                let printed = (!cell.is_empty()).then(|| num(cell));
                assert_eq!(t.grid_value(q, i, j), printed, "{kind} ({p}, {e}) {q:?}");
                if let Some(v) = printed {
                    assert_eq!(t.lookup_quantity(q, p, e).unwrap(), v, "{kind} ({p}, {e})");
                }
            }
            assert_eq!(t.note(i, j).unwrap_or(""), r["note"], "{kind} ({p}, {e})");
        }
    }
}

#[test]
fn pack_assumptions_equal_the_shared_tables() {
    let Some(dir) = shared_dir() else { return };
    for design in PackDesign::ALL {
        let shared = shared_copy(&dir, PackAssumptions::csv(design));
        let rows = records(&shared);
        assert_eq!(rows.len(), ClassGroup::ALL.len());
        for group in ClassGroup::ALL {
            let a = PackAssumptions::get(design, group).unwrap();
            let r = rows
                .iter()
                .find(|r| r["vehicle_class_group"] == group.table_label())
                .unwrap();
            assert_eq!(a.cell_chemistry.table_label(), r["cell_chemistry"]);
            let held = [
                ("cells_per_module", f64::from(a.cells_per_module)),
                ("cells_in_parallel", f64::from(a.cells_in_parallel)),
                ("modules_in_row", f64::from(a.modules_in_row)),
                (
                    "rows_of_modules_per_pack",
                    f64::from(a.rows_of_modules_per_pack),
                ),
                ("modules_per_pack", f64::from(a.modules_per_pack)),
                ("modules_in_parallel", f64::from(a.modules_in_parallel)),
                ("cells_per_pack", f64::from(a.cells_per_pack)),
                (
                    "max_positive_electrode_thickness_um",
                    a.max_positive_electrode_thickness_um,
                ),
                (
                    "batteries_produced_per_year",
                    f64::from(a.batteries_produced_per_year),
                ),
                ("cell_plant_capacity_gwh", a.cell_plant_capacity_gwh),
                ("nominal_pack_voltage_v", a.nominal_pack_voltage_v),
            ];
            for (column, value) in held {
                assert_eq!(
                    value,
                    num(&r[column]),
                    "Table {} {group:?} {column}",
                    design.assumptions_table()
                );
            }
            // Every column of the table is held.
            assert_eq!(r.len(), held.len() + 2);
        }
    }
}

#[test]
fn micro_hev_batteries_equal_the_shared_tables() {
    let Some(dir) = shared_dir() else { return };
    let cost = records(&shared_copy(&dir, MicroHevBattery::cost_csv()));
    let mass = records(&shared_copy(&dir, MicroHevBattery::mass_csv()));
    assert_eq!((cost.len(), mass.len()), (10, 10));
    for class in VehicleClass::ALL {
        for perf in [Performance::Base, Performance::Premium] {
            let b = MicroHevBattery::get(class, perf).unwrap();
            let key = |r: &&std::collections::BTreeMap<String, String>| {
                r["vehicle_class"] == class.table_label()
                    && r["performance_category"] == perf.table_label()
            };
            let c = cost.iter().find(key).unwrap();
            let m = mass.iter().find(key).unwrap();
            assert_eq!(b.cost_usd, num(&c["battery_cost_usd"]));
            assert_eq!(b.mass_gasoline_kg, num(&m["battery_mass_gasoline_kg"]));
            assert_eq!(b.mass_diesel_kg, num(&m["battery_mass_diesel_kg"]));
        }
    }
}

#[test]
fn mild_bisg_and_micro_examples_equal_the_shared_scalars() {
    let Some(dir) = shared_dir() else { return };
    let text = std::fs::read_to_string(dir.join("scalars.csv")).unwrap();
    let scalars = records(&text);
    let scalar = |name: &str| num(&scalars.iter().find(|r| r["name"] == name).unwrap()["value"]);
    let t = BatpacTable::new(PackKind::MildBisg).unwrap();
    let p = t
        .lookup(
            scalar("mild_bisg_pack_power"),
            scalar("mild_bisg_pack_energy"),
        )
        .unwrap();
    // The report prints whole dollars and tenths of a kilogram.
    assert_eq!(p.cost_usd.round(), scalar("mild_bisg_pack_cost"));
    assert_eq!(
        (p.mass_kg * 10.0).round() / 10.0,
        scalar("mild_bisg_pack_mass")
    );
    let micro = MicroHevBattery::get(VehicleClass::MidsizeSuv, Performance::Premium).unwrap();
    assert_eq!(micro.cost_usd, scalar("micro_hev_battery_cost"));
}
