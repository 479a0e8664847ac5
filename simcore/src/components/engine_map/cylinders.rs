//! Cylinder count and layout of a sized engine, from the report's Table 75 ("Determining the
//! Relationship Between Engine Displacement and Number of Cylinders"): the displacement after
//! sizing is rounded to the nearest displacement the table lists for the aspiration, and that
//! listed displacement fixes the number and layout of the cylinders (Figure 244).

/// One listed displacement of Table 75: litres, cylinders, layout.
type Listed = (f64, u32, &'static str);

/// Table 75, naturally aspirated: I4 1.5-2.5 L, V6 3.5-4.3 L, V8 5.3-6.2 L.
const NATURALLY_ASPIRATED: [Listed; 13] = [
    (1.5, 4, "I4"),
    (1.6, 4, "I4"),
    (1.8, 4, "I4"),
    (2.0, 4, "I4"),
    (2.5, 4, "I4"),
    (3.5, 6, "V6"),
    (3.6, 6, "V6"),
    (4.0, 6, "V6"),
    (4.3, 6, "V6"),
    (5.3, 8, "V8"),
    (5.6, 8, "V8"),
    (5.7, 8, "V8"),
    (6.2, 8, "V8"),
];

/// Table 75, turbocharged: I4 1.4-2.0 L, V6 3.0 L.
const TURBOCHARGED: [Listed; 4] = [
    (1.4, 4, "I4"),
    (1.5, 4, "I4"),
    (2.0, 4, "I4"),
    (3.0, 6, "V6"),
];

/// Cylinder count, rounded displacement (L) and layout (`"I4"`, `"V6"`, `"V8"`) of an engine
/// of `displacement_l` litres, naturally aspirated or `turbo`, following Table 75 and
/// Figure 244: the displacement is rounded to the nearest listed displacement of the
/// aspiration, which fixes the cylinders. A displacement half-way between two listed ones
/// rounds up. Below the smallest or above the largest listed displacement the nearest end of
/// the list is taken (a turbocharged 4.5 L is a 3.0 L V6, the largest the table lists); a
/// non-finite or non-positive input gives the smallest listed engine.
///
/// The thresholds this gives (mid-points) are, NA: 4 cylinders below 3.0 L, 6 from 3.0 to
/// 4.8 L, 8 from 4.8 L; turbo: 4 cylinders below 2.5 L, 6 from 2.5 L.
pub fn cylinders_for_displacement(displacement_l: f64, turbo: bool) -> (u32, f64, &'static str) {
    let table: &[Listed] = if turbo {
        &TURBOCHARGED
    } else {
        &NATURALLY_ASPIRATED
    };
    let mut best = table[0];
    if displacement_l.is_finite() && displacement_l > 0.0 {
        for &entry in &table[1..] {
            // Ties go to the larger displacement: the later entry wins on equal distance.
            if (entry.0 - displacement_l).abs() <= (best.0 - displacement_l).abs() + 1e-12 {
                best = entry;
            }
        }
    }
    (best.1, best.0, best.2)
}
