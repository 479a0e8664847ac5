//! Studies that would expand without bound or into nonsense are refused before anything is built:
//! two spellings of one technology, more variants than the study's limit, a procedure listed twice,
//! every variant excluded. The largest single allocation of each test is measured.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use cafesim_head::study::{expand, Dim};

/// The system allocator, recording the largest allocation of each thread (each test runs on its
/// own thread).
struct Largest;

thread_local! {
    static LARGEST: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Largest {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LARGEST.with(|l| l.set(l.get().max(layout.size())));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LARGEST.with(|l| l.set(l.get().max(new_size)));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOC: Largest = Largest;

fn largest_allocation_of<T>(f: impl FnOnce() -> T) -> (T, usize) {
    LARGEST.with(|l| l.set(0));
    let r = f();
    (r, LARGEST.with(|l| l.get()))
}

/// A conventional study of the demo's dimensions (288 variants, 16 references).
const DEMO: &str = include_str!("fixtures/conventional.toml");
const LDV: &str = include_str!("../../studies/ldv-conventional.toml");

fn err(text: &str) -> String {
    expand("s.toml", text).unwrap_err().to_string()
}

/// A list of `n` spellings of the names, padded with spaces, which the catalog look-ups take for
/// the same name.
fn spellings(names: &[&str], n: usize) -> String {
    let mut out = Vec::new();
    for i in 0..n {
        let name = names[i % names.len()];
        let pad = " ".repeat(i / names.len());
        out.push(format!("\"{pad}{name}{pad}\""));
    }
    format!("[{}]", out.join(", "))
}

#[test]
fn a_study_of_aliases_expanding_to_a_billion_variants_is_refused_without_building_it() {
    let lists: [(&str, &[&str], usize); 8] = [
        (
            "classes",
            &["compact", "midsize", "small_suv", "midsize_suv", "pickup"],
            20,
        ),
        ("performance", &["base", "premium"], 10),
        ("powertrains", &["conv"], 1),
        (
            "engines",
            &[
                "eng01", "eng02", "eng03", "eng04", "eng12", "eng13", "eng14", "eng17",
            ],
            8,
        ),
        (
            "transmissions",
            &["6AU", "8AU", "10AUp", "CVT", "6DCT", "8DCT", "5AU"],
            60,
        ),
        ("mass_reduction", &["MR0", "MR1", "MR2", "MR3", "MR4"], 30),
        ("aero", &["AERO0", "AERO1", "AERO2", "AERO3", "AERO4"], 30),
        ("rolling", &["ROLL0", "ROLL1", "ROLL2", "ROLL3"], 12),
    ];
    let raw: u64 = lists.iter().map(|(_, _, n)| *n as u64).product();
    // 1.04e9 combinations from a 3 KB file.
    assert_eq!(raw, 1_036_800_000);
    let mut text = String::from("name = \"runaway\"\n");
    for (field, names, n) in lists {
        text.push_str(&format!("{field} = {}\n", spellings(names, n)));
    }
    text.push_str("procedures = [\"epa2cycle\"]\n");
    let (e, largest) = largest_allocation_of(|| err(&text));
    assert!(
        e.contains("s.toml: line 2: classes:")
            && e.contains("` compact ` and `compact` (line 2)")
            && e.contains("twice"),
        "{e}"
    );
    assert!(largest < 1 << 20, "largest allocation {largest} bytes");
}

#[test]
fn two_spellings_of_one_technology_are_refused_naming_both() {
    for (from, to, field, both) in [
        (
            "\"MR3\"]",
            "\"MR3\", \"MR00\"]",
            "mass_reduction",
            "`MR00` and `MR0` (line 9) are both `MR0`",
        ),
        (
            "\"10AUp\"]",
            "\"10AUp\", \"10AU+\"]",
            "transmissions",
            "`10AU+` and `10AUp` (line 8) are both `10AUp`",
        ),
        (
            "\"eng19\"]",
            "\"eng19\", \" ENG01\"]",
            "engines",
            "` ENG01` and `eng01` (line 7) are both `eng01`",
        ),
        (
            "\"pickup\"]",
            "\"pickup\", \"Midsize \"]",
            "classes",
            "`Midsize ` and `midsize` (line 4) are both `midsize`",
        ),
    ] {
        let e = err(&DEMO.replace(from, to));
        assert!(
            e.contains(&format!("{field}: {both}, listed twice")),
            "{field}: {e}"
        );
    }
}

#[test]
fn aliases_give_the_catalog_names_in_keys_exclusions_and_inheritance() {
    let text = DEMO
        .replace("\"MR0\"", "\"mr00\"")
        .replace("\"10AUp\"", "\"10au+\"")
        .replace("\"eng01\"", "\" ENG01 \"")
        .replace("\"midsize\"", "\"Midsize\"");
    let text = format!("{text}[[exclude]]\nengines = [\"Eng02\"]\ntransmissions = [\"10AU+\"]\n");
    let s = expand("s.toml", &text).unwrap();
    assert_eq!(s.names[Dim::MassReduction as usize], ["MR0", "MR1", "MR3"]);
    assert_eq!(s.names[Dim::Transmission as usize], ["6AU", "8AU", "10AUp"]);
    assert_eq!(s.names[Dim::Engine as usize][0], "eng01");
    assert_eq!(s.names[Dim::Class as usize][0], "midsize");
    // The rule takes out eng02 on 10AUp: 2 classes x 3 MR x 2 AERO x 2 ROLL.
    assert_eq!(s.variants.len(), 288 - 2 * 3 * 2 * 2);
    // MR1 still inherits from MR0 under the default rule: 16 references as in the demo.
    assert_eq!(s.references(), 16);
    assert!(s
        .variants
        .iter()
        .any(|v| s.key(v).as_str() == "midsize/base/conv/eng01/10AUp/MR0/AERO0/ROLL0"));
}

#[test]
fn a_study_above_its_limit_is_refused_with_the_count_and_how_to_raise_it() {
    let (e, largest) = largest_allocation_of(|| err(&format!("max_variants = 500000\n{LDV}")));
    assert!(
        e.contains("s.toml: line 1:")
            && e.contains("520800 variants (537600 combinations, 16800 excluded)")
            && e.contains("limit of 500000")
            && e.contains("max_variants = N"),
        "{e}"
    );
    assert!(largest < 1 << 20, "largest allocation {largest} bytes");
    // At the limit it expands.
    let s = expand("s.toml", &format!("max_variants = 520800\n{LDV}")).unwrap();
    assert_eq!(s.variants.len(), 520_800);
    let e = err(&format!("max_variants = 0\n{DEMO}"));
    assert!(e.contains("line 1") && e.contains("max_variants"), "{e}");
}

#[test]
fn a_procedure_listed_twice_is_refused_naming_the_field() {
    let e = err(&DEMO.replace("[\"epa2cycle\"]", "[\"udds\", \"epa2cycle\", \" UDDS\"]"));
    assert!(
        e.contains("line 12: procedures: ` UDDS` is listed twice (first on line 12)"),
        "{e}"
    );
}

#[test]
fn a_study_that_excludes_every_variant_is_refused_naming_the_rules() {
    let text = format!(
        "{DEMO}[[exclude]]\nreason = \"no pickups\"\nclasses = [\"pickup\"]\n\
         [[exclude]]\nclasses = [\"midsize\"]\n"
    );
    let e = err(&text);
    assert!(
        e.contains("every variant is excluded")
            && e.contains("all 288 combinations")
            && e.contains("rule 1 on line 15: no pickups; rule 2 on line 17"),
        "{e}"
    );
    let e = err(&format!("{DEMO}[[exclude]]\nreason = \"all\"\n"));
    assert!(
        e.contains("rule 1 (no list: matches every variant): all"),
        "{e}"
    );
}
