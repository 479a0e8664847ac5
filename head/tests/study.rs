//! Studies: expansion, inheritance and the refusals, each naming its line.

use cafesim_head::study::{expand, Dim};

/// A conventional study of the demo's dimensions (288 variants, 16 references).
const DEMO: &str = include_str!("fixtures/conventional.toml");

fn err(text: &str) -> String {
    expand("s.toml", text).unwrap_err().to_string()
}

#[test]
fn demo_expands_with_references_first_and_the_report_rule() {
    let s = expand("demo.toml", DEMO).unwrap();
    // 2 classes x 1 performance x 1 powertrain x 4 engines x 3 transmissions x 3 MR x 2 AERO x 2 ROLL.
    assert_eq!(s.variants.len(), 2 * 4 * 3 * 3 * 2 * 2);
    // References: one per class, engine and sized MR level (MR0, MR3; MR1 inherits from MR0).
    assert_eq!(s.references(), 2 * 4 * 2);
    let first_dependent = s
        .variants
        .iter()
        .position(|v| v.reference.is_some())
        .unwrap();
    assert!(
        s.variants[first_dependent..]
            .iter()
            .all(|v| v.reference.is_some()),
        "references come first"
    );
    let keys: std::collections::HashSet<_> = s.variants.iter().map(|v| s.key(v)).collect();
    assert_eq!(keys.len(), s.variants.len(), "keys are unique");
    for v in &s.variants {
        let key = s.key(v);
        match v.reference {
            None => {
                let k = key.as_str();
                assert!(
                    k.contains("/6AU/") && k.ends_with("/AERO0/ROLL0") && !k.contains("/MR1/"),
                    "{k}"
                );
            }
            Some(r) => {
                let r = &s.variants[r as usize];
                assert!(r.reference.is_none(), "a reference is sized itself");
                let rk = s.key(r);
                let parts: Vec<&str> = key.as_str().split('/').collect();
                let mr = if parts[5] == "MR1" { "MR0" } else { parts[5] };
                let expected = format!(
                    "{}/{}/{}/{}/6AU/{mr}/AERO0/ROLL0",
                    parts[0], parts[1], parts[2], parts[3]
                );
                assert_eq!(rk.as_str(), expected, "reference of {key}");
            }
        }
    }
    assert_eq!(
        s.names[Dim::Engine as usize],
        vec!["eng01", "eng02", "eng12", "eng19"]
    );
}

#[test]
fn bad_names_duplicates_and_cycles_name_their_line() {
    let e = err(&DEMO.replace("\"eng19\"", "\"eng99\""));
    assert!(e.contains("line 7") && e.contains("eng99"), "{e}");
    let e = err(&DEMO.replace("\"10AUp\"", "\"6AU\""));
    assert!(
        e.contains("line 8") && e.contains("twice") && e.contains("duplicate keys"),
        "{e}"
    );
    let e = err(&DEMO.replace("\"MR3\"", "\"AERO3\""));
    assert!(e.contains("line 9") && e.contains("not a MR level"), "{e}");
    let e = err(&DEMO.replace("[\"conv\"]", "[\"bev\"]"));
    assert!(
        e.contains("line 6") && e.contains("not modelled yet"),
        "{e}"
    );
    let e = err(&DEMO.replace("\"eng19\"", "\"eng4a\""));
    assert!(e.contains("heavy-duty"), "{e}");
    let e = err(&format!("{DEMO}colour = \"red\"\n"));
    assert!(e.contains("colour"), "{e}");
    let cyc = format!(
        "{DEMO}[inheritance]\nreference_transmission = \"6AU\"\nreference_aero = \"AERO0\"\nreference_rolling = \"ROLL0\"\nmass_reduction_from = [[\"MR1\", \"MR3\"], [\"MR3\", \"MR1\"]]\n"
    );
    let e = err(&cyc);
    assert!(e.contains("cycle") && e.contains("line 17"), "{e}");
    let e = err(&DEMO.replace("\"6AU\", ", ""));
    assert!(e.contains("6AU") && e.contains("inheritance"), "{e}");
}

#[test]
fn an_excluded_reference_is_an_impossible_combination() {
    let text = format!("{DEMO}[[exclude]]\nengines = [\"eng02\"]\ntransmissions = [\"6AU\"]\n");
    let e = err(&text);
    assert!(
        e.contains("inherits from") && e.contains("eng02/6AU") && e.contains("exclude rule 1"),
        "{e}"
    );
    // Excluding an engine entirely is fine.
    let text = format!("{DEMO}[[exclude]]\nreason = \"test\"\nengines = [\"eng02\"]\n");
    let s = expand("s.toml", &text).unwrap();
    assert_eq!(s.variants.len(), 2 * 3 * 3 * 3 * 2 * 2);
}

#[test]
fn the_full_light_duty_tree() {
    let s = expand(
        "ldv.toml",
        include_str!("../../studies/ldv-conventional.toml"),
    )
    .unwrap();
    // 5 classes x 2 x 31 engines (eng26 excluded) x 14 transmissions x 6 MR x 5 AERO x 4 ROLL.
    assert_eq!(s.variants.len(), 5 * 2 * 31 * 14 * 6 * 5 * 4);
    // Sized: MR0, MR3, MR4, MR5 of each class, performance and engine.
    assert_eq!(s.references(), 5 * 2 * 31 * 4);
}

#[test]
fn the_full_light_duty_tree_with_every_powertrain_modelled() {
    let s = expand("ldv-full.toml", include_str!("../../studies/ldv-full.toml")).unwrap();
    // The conventional tree six times over (conv, micro, bisg, par_hev, par_phev20, par_phev50)
    // and five BEV ranges without engine or transmission; references for the conventional and
    // the three parallel powertrains, and for each BEV range.
    assert_eq!(
        s.variants.len(),
        6 * 5 * 2 * 31 * 14 * 6 * 5 * 4 + 5 * 5 * 2 * 6 * 5 * 4
    );
    assert_eq!(s.references(), 4 * 5 * 2 * 31 * 4 + 5 * 5 * 2 * 4);
}

/// Micro and mild (BISG) hybrids inherit from the conventional reference of their class, engine and mass level
/// (report "Inheritance"); a study of hybrids without conventional vehicles is refused, saying
/// what to add.
#[test]
fn micro_and_mild_hybrids_inherit_from_their_conventional_reference() {
    let s = expand(
        "stop-start.toml",
        include_str!("../../studies/stop-start.toml"),
    )
    .unwrap();
    assert_eq!(s.variants.len(), 24);
    assert_eq!(s.references(), 4);
    let mut hybrids = 0;
    for v in &s.variants {
        let key = s.key(v).to_string();
        if let Some(r) = v.reference {
            let rk = s.key(&s.variants[r as usize]).to_string();
            let expected = key
                .replace("/micro/", "/conv/")
                .replace("/bisg/", "/conv/")
                .replace("/8AU/", "/6AU/");
            assert_eq!(rk, expected, "{key}");
            hybrids += usize::from(!key.contains("/conv/"));
        } else {
            assert!(key.contains("/conv/") && key.contains("/6AU/"), "{key}");
        }
    }
    assert_eq!(hybrids, 16);
    let e = err(&include_str!("../../studies/stop-start.toml").replace(
        r#"powertrains = ["conv", "micro", "bisg"]"#,
        r#"powertrains = ["micro"]"#,
    ));
    assert!(
        e.contains("`micro` inherits its sizing from `conv`") && e.contains("powertrains"),
        "{e}"
    );
}

/// Parallel HEVs and PHEV20/50 are references of their own (report "Inheritance", Figures
/// 224-227): each is sized on the reference transmission, drag and rolling levels of its own
/// powertrain, and its other variants inherit from it; micro and BISG still take the conventional
/// one.
#[test]
fn parallel_hybrids_and_plug_ins_inherit_from_references_of_their_own() {
    let s = expand("hybrids.toml", include_str!("../../studies/hybrids.toml")).unwrap();
    assert_eq!(s.variants.len(), 48);
    assert_eq!(s.references(), 16);
    for v in &s.variants {
        let key = s.key(v).to_string();
        match v.reference {
            Some(r) => {
                let rk = s.key(&s.variants[r as usize]).to_string();
                let expected = key
                    .replace("/micro/", "/conv/")
                    .replace("/bisg/", "/conv/")
                    .replace("/8AU/", "/6AU/");
                assert_eq!(rk, expected, "{key}");
            }
            None => assert!(
                key.contains("/6AU/")
                    && ["/conv/", "/par_hev/", "/par_phev20/", "/par_phev50/"]
                        .iter()
                        .any(|p| key.contains(p)),
                "{key}"
            ),
        }
    }
}

/// The demo study: the conventional fixture's 288 variants and the midsize eng01 car as a parallel
/// HEV and PHEV20 on the three transmissions (6 more, 2 more references).
#[test]
fn the_demo_adds_six_electrified_variants_to_the_conventional_dimensions() {
    let s = expand("demo.toml", include_str!("../../studies/demo.toml")).unwrap();
    assert_eq!(s.variants.len(), 288 + 6);
    assert_eq!(s.references(), 16 + 2);
    let electrified: Vec<String> = s
        .variants
        .iter()
        .map(|v| s.key(v).to_string())
        .filter(|k| !k.contains("/conv/"))
        .collect();
    assert_eq!(electrified.len(), 6);
    for k in &electrified {
        assert!(
            k.starts_with("midsize/base/par_")
                && k.contains("/eng01/")
                && k.ends_with("/MR0/AERO0/ROLL0"),
            "{k}"
        );
    }
}

/// BEVs have no engine or transmission: their keys name `none` for both, a study crosses them
/// with neither its engines nor its transmissions, and their references are their own at MR0
/// (MR1 and MR2 inherit, report "Lightweighting").
#[test]
fn bevs_take_no_engine_or_transmission_and_size_their_own_references() {
    let s = expand("bev.toml", include_str!("../../studies/bev.toml")).unwrap();
    // 5 classes x 2 performance categories x 5 ranges x 3 MR levels.
    assert_eq!(s.variants.len(), 5 * 2 * 5 * 3);
    assert_eq!(s.references(), 5 * 2 * 5);
    for v in &s.variants {
        let key = s.key(v).to_string();
        assert!(key.contains("/none/none/"), "{key}");
        match v.reference {
            Some(r) => {
                let rk = s.key(&s.variants[r as usize]).to_string();
                let expected = key.replace("/MR1/", "/MR0/").replace("/MR2/", "/MR0/");
                assert_eq!(rk, expected, "{key}");
            }
            None => assert!(key.contains("/MR0/"), "{key}"),
        }
    }
    // Beside conventional vehicles: the BEV is not crossed with the engines and transmissions,
    // nor the conventional vehicle with `none`.
    let mixed = "name = \"m\"\nclasses = [\"midsize\"]\nperformance = [\"base\"]\n\
                 powertrains = [\"conv\", \"bev300\"]\nengines = [\"eng01\", \"eng12\"]\n\
                 transmissions = [\"6AU\", \"8AU\"]\nmass_reduction = [\"MR0\"]\n\
                 aero = [\"AERO0\", \"AERO1\"]\nrolling = [\"ROLL0\"]\nprocedures = [\"epa2cycle\"]\n";
    let s = expand("m.toml", mixed).unwrap();
    // Conventional: 2 engines x 2 transmissions x 2 AERO; BEV: 2 AERO.
    assert_eq!(s.variants.len(), 2 * 2 * 2 + 2);
    let keys: Vec<String> = s.variants.iter().map(|v| s.key(v).to_string()).collect();
    assert!(keys.contains(&"midsize/base/bev300/none/none/MR0/AERO1/ROLL0".to_string()));
    assert!(
        keys.iter()
            .all(|k| k.contains("/bev300/none/none/")
                || (k.contains("/conv/") && !k.contains("none")))
    );
    // The BEV at AERO1 inherits from the BEV at AERO0.
    let aero1 = s
        .variants
        .iter()
        .find(|v| s.key(v).as_str() == "midsize/base/bev300/none/none/MR0/AERO1/ROLL0")
        .unwrap();
    let r = aero1.reference.expect("a dependent");
    assert_eq!(
        s.key(&s.variants[r as usize]).as_str(),
        "midsize/base/bev300/none/none/MR0/AERO0/ROLL0"
    );
}
