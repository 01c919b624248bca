//! Corpus build on small hand-made fixtures in each source's format, and (when the shared
//! data is present) on the real sources.

use clarifind_core::corpus::{InstanceRecord, Split};
use clarifind_core::Schema;
use clarifind_corpus::{build, split, BuildError, BuildOptions, CorpusStats, Progress, RawRecord};
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/sources")
}

/// Lays the fixtures out under the upstream file names in a fresh folder.
fn raw_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("clarifind-corpus-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    let f = fixtures();
    for (from, to) in [
        ("ai2thor.json", "ai2thor/ai2thor-object-metadata.json"),
        ("housekeep.csv", "housekeep/housekeep-votes.csv"),
        ("vicomte-colour.json", "vicomte/color-dist.jsonl"),
        ("vicomte-material.json", "vicomte/material-dist.jsonl"),
        ("tidybot.yml", "tidybot/scenarios.yml"),
        ("visual_genome/objects.json", "visual_genome/objects.json"),
        (
            "visual_genome/attributes.json",
            "visual_genome/attributes.json",
        ),
        (
            "visual_genome/relationships.json",
            "visual_genome/relationships.json",
        ),
        ("conceptnet4.graph.gz", "conceptnet/conceptnet4-en.graph.gz"),
        (
            "conceptnet5.tsv",
            "conceptnet/conceptnet5-household-edges.tsv",
        ),
        ("coco.json", "coco/coco-cooccurrence.json"),
    ] {
        let dst = d.join(to);
        std::fs::create_dir_all(dst.parent().unwrap()).unwrap();
        std::fs::copy(f.join(from), dst).unwrap();
    }
    for file in ["combined_room_object_list.json", "category_mapping.csv"] {
        let dst = d.join(format!("behavior/bddl-3.6.0/bddl/generated_data/{file}"));
        std::fs::create_dir_all(dst.parent().unwrap()).unwrap();
        std::fs::copy(f.join(format!("behavior/{file}")), dst).unwrap();
    }
    for task in ["tidy_bathroom", "wash_pan", "broken_task"] {
        let dst = d.join(format!(
            "behavior/bddl-3.6.0/bddl/activity_definitions/{task}/problem0.bddl"
        ));
        std::fs::create_dir_all(dst.parent().unwrap()).unwrap();
        // Hand-made set-ups, laid out under the upstream file name.
        std::fs::copy(f.join(format!("behavior/{task}.bddl")), dst).unwrap();
    }
    d
}

fn run_open(raw: &Path) -> clarifind_corpus::Build {
    build(
        &Schema::default_schema(),
        &BuildOptions::new(raw),
        &Progress::hidden(),
    )
    .unwrap()
}

fn feats(r: &InstanceRecord) -> Vec<String> {
    let mut v: Vec<String> = r.features.iter().map(|(t, v)| format!("{t}={v}")).collect();
    v.sort();
    v
}

fn find<'a>(records: &'a [InstanceRecord], source: &str, id: &str) -> &'a InstanceRecord {
    records
        .iter()
        .find(|r| r.source == source && r.source_id == id)
        .unwrap_or_else(|| panic!("no {source} instance {id}"))
}

fn run(raw: &Path) -> clarifind_corpus::Build {
    build(
        &Schema::paper(),
        &BuildOptions::new(raw),
        &Progress::hidden(),
    )
    .unwrap()
}

#[test]
fn every_source_maps_its_fixture() {
    let b = run(&raw_dir("all"));
    let r = &b.records;
    let counts = &b.report.instances;
    assert_eq!(counts["ai2thor"], 9, "{counts:?}");
    assert_eq!(counts["housekeep"], 7);
    assert_eq!(counts["vicomte"], 7);
    assert_eq!(counts["tidybot"], 4);
    assert_eq!(counts["visual_genome"], 4);

    // AI2-THOR: location from the parent receptacle, references by distance (knife is
    // nearer than the mug), materials mapped (Ceramic -> porcelain), states as recorded.
    assert_eq!(
        feats(find(r, "ai2thor", "kitchens/0/Fork|1")),
        vec![
            "class=fork",
            "location=counter",
            "material=metal",
            "reference object=cup",
            "reference object=knife",
            "room=kitchen"
        ]
    );
    assert_eq!(
        feats(find(r, "ai2thor", "kitchens/0/Mug|1")),
        vec![
            "class=cup",
            "cleanliness=dirty",
            "fullness=empty",
            "location=counter",
            "material=porcelain",
            "reference object=knife",
            "room=kitchen"
        ]
    );
    // Furniture with no receptacle standing at floor level is on the floor.
    assert_eq!(
        feats(find(r, "ai2thor", "kitchens/0/Fridge|1")),
        vec!["class=refrigerator", "location=floor", "room=kitchen"]
    );
    // A parent receptacle that is a reference class gives the reference, not a location.
    assert_eq!(
        feats(find(r, "ai2thor", "bedrooms/0/Laptop|1")),
        vec![
            "class=laptop",
            "material=metal",
            "material=plastic",
            "reference object=bed",
            "room=bedroom"
        ]
    );
    assert_eq!(
        feats(find(r, "ai2thor", "kitchens/1/Bowl|1")),
        vec![
            "class=bowl",
            "location=kitchen table",
            "material=glass",
            "room=kitchen"
        ]
    );
    let un = &b.report.unmapped["ai2thor"];
    assert_eq!(un["object"]["spatula"], 1);
    assert_eq!(un["material"]["Fabric"], 2);
    assert_eq!(un["receptacle"]["Dresser"], 1);
    assert_eq!(un["scene group (no room label)"]["robothor"], 1);
    assert!(!r.iter().any(|x| x.source_id.starts_with("robothor")));

    // Housekeep: vote weights, shared among the room's receptacles (the fork's kitchen has
    // two readable rows: counter and table), divided by what each room accepts of anything
    // and scaled back to the object's raw mass, room-specific table mapping, receptacle
    // references. The rooms' acceptance, the mean over objects of their mean vote there:
    // kitchen (fork 0.7, plate 0.1) 0.4, bedroom (fork 0.05, laptop 0.7, action figure
    // 0.75, plate 0.5 / 3) 5 / 12. The fork: counter 0.45 / 0.4 = 1.125, table 0.25 / 0.4 =
    // 0.625, bedroom table 0.05 / (5 / 12) = 0.12, scaled to its raw 0.75: the counter
    // 1.125 * 0.75 / 1.87 (it was 0.45 raw).
    let fork = find(r, "housekeep", "fork/kitchen/counter");
    assert!((fork.weight - 1.125 * 0.75 / 1.87 * source_weight("housekeep")).abs() < 1e-12);
    let fork_bedroom = find(r, "housekeep", "fork/bedroom/table");
    assert!((fork_bedroom.weight - 0.12 * 0.75 / 1.87 * source_weight("housekeep")).abs() < 1e-12);
    assert_eq!(
        feats(find(r, "housekeep", "fork/kitchen/table")),
        vec!["class=fork", "location=kitchen table", "room=kitchen"]
    );
    assert_eq!(
        feats(find(r, "housekeep", "fork/bedroom/table")),
        vec!["class=fork", "room=bedroom"]
    );
    assert_eq!(
        feats(find(r, "housekeep", "mug/home_office/shelf")),
        vec!["class=cup", "location=shelf", "room=office"]
    );
    assert_eq!(
        feats(find(r, "housekeep", "laptop/bedroom/bed")),
        vec!["class=laptop", "reference object=bed", "room=bedroom"]
    );
    assert!(
        (find(r, "housekeep", "laptop/bedroom/bed").weight - 0.7 * source_weight("housekeep"))
            .abs()
            < 1e-12
    );
    // The living room and the television room are one schema room: the vase's two
    // receptacles there share its mass (without that, the source's two living rooms made
    // every object twice as likely there). One room, one divisor: the laptop's and the
    // vase's weights are their raw ones.
    let vase = find(r, "housekeep", "vase/living_room/coffee_table");
    assert!((vase.weight - 0.75 / 2.0 * source_weight("housekeep")).abs() < 1e-12);
    let vase_tv = find(r, "housekeep", "vase/television_room/shelf");
    assert!((vase_tv.weight - 0.3 / 2.0 * source_weight("housekeep")).abs() < 1e-12);
    assert_eq!(
        feats(vase_tv),
        vec!["class=vase", "location=shelf", "room=living room"]
    );
    assert!(b.report.unmapped["housekeep"]["object"].contains_key("action figure"));
    assert!(b.report.unmapped["housekeep"]["room"].contains_key("closet"));
    assert!(
        b.report
            .skipped
            .iter()
            .any(|s| s.contains("housekeep-votes.csv:10:") && s.contains("not-a-number")),
        "{:?}",
        b.report.skipped
    );

    // ViComTe: class-level proportions, merged classes (mug + cup) and materials (iron -> metal).
    assert!(
        (find(r, "vicomte", "colour/fork/silver").weight - (0.75) * source_weight("vicomte")).abs()
            < 1e-12
    );
    assert!(
        (find(r, "vicomte", "colour/cup/white").weight - (0.6) * source_weight("vicomte")).abs()
            < 1e-12
    );
    assert!(
        (find(r, "vicomte", "material/fork/metal").weight
            - (25.0 / 30.0) * source_weight("vicomte"))
        .abs()
            < 1e-12
    );
    assert!(
        !r.iter().any(|x| x.source_id.starts_with("colour/clock")),
        "below min_count"
    );
    assert!(b
        .report
        .skipped
        .iter()
        .any(|s| s.contains("'spoon' has 17 counts")));
    assert!(b.report.unmapped["vicomte"]["material"].contains_key("cloth"));

    // TidyBot: object strings through the parser, receptacles through mapping and lexicon.
    assert_eq!(
        feats(find(r, "tidybot", "scenario0/0/silver fork")),
        vec!["class=fork", "colour=silver", "room=kitchen"]
    );
    assert_eq!(
        feats(find(r, "tidybot", "scenario0/1/white mug")),
        vec![
            "class=cup",
            "colour=white",
            "location=shelf",
            "room=kitchen"
        ]
    );
    assert_eq!(
        feats(find(r, "tidybot", "scenario0/3/black laptop")),
        vec![
            "class=laptop",
            "colour=black",
            "reference object=couch",
            "room=kitchen"
        ]
    );
    assert_eq!(
        feats(find(r, "tidybot", "scenario1/0/red book")),
        // A pantry is a kitchen's store room, as every reader maps it.
        vec![
            "class=book",
            "colour=red",
            "location=coffee table",
            "room=kitchen"
        ]
    );
    assert!(b.report.unmapped["tidybot"]["object"].contains_key("lego brick"));
    // A curated list is spelled as meant: a coaster is no typo of the toaster. A name
    // whose first words say what kind of thing it is (a remote control car: a toy) is
    // that kind, unmapped where the schema lacks it, not the remote its words read.
    assert!(b.report.unmapped["tidybot"]["object"].contains_key("coaster"));
    assert!(b.report.unmapped["tidybot"]["object"].contains_key("remote control car"));
    assert!(b.report.unmapped["tidybot"]["receptacle"].contains_key("drawer"));

    // Visual Genome: attributes, place and near relationships, room from one cue only.
    assert_eq!(
        feats(find(r, "visual_genome", "1/10")),
        vec![
            "class=fork",
            "cleanliness=dirty",
            "colour=silver",
            "location=counter",
            "material=metal",
            "reference object=cup",
            "room=kitchen"
        ]
    );
    // Two room cues (bed, couch) in image 2: no room.
    assert_eq!(
        feats(find(r, "visual_genome", "2/20")),
        vec!["class=laptop", "colour=gray", "reference object=bed"]
    );
    assert!(b.report.unmapped["visual_genome"]["predicate"].contains_key("wears"));
}

/// The key that must not straddle splits, recovered from the source id.
fn group_of(r: &InstanceRecord) -> String {
    let parts: Vec<&str> = r.source_id.split('/').collect();
    match r.source.as_str() {
        // Derived from an instance of another source: that instance's group.
        "near" => {
            let original = InstanceRecord {
                source: parts[0].to_string(),
                source_id: parts[1..].join("/"),
                ..r.clone()
            };
            format!("{}:{}", parts[0], group_of(&original))
        }
        // One per (original source, class, split): its own group.
        "hop" => parts[..3].join("/"),
        // One per (kind, class), all training instances.
        "kin" => parts[1..3].join("/"),
        "behavior_scenes" => parts[2].to_string(),
        "conceptnet" => parts[1].to_string(),
        "ai2thor" => format!("{}/{}", parts[0], parts[1]),
        "vicomte" => parts[1].to_string(),
        _ => parts[0].to_string(),
    }
}

fn assert_no_leak(records: &[InstanceRecord]) {
    let mut seen: HashMap<(String, String), Split> = HashMap::new();
    for r in records {
        let s = r.split.expect("every built instance has a split");
        let key = (r.source.clone(), group_of(r));
        if let Some(prev) = seen.insert(key.clone(), s) {
            assert_eq!(prev, s, "{key:?} is in two splits");
        }
    }
}

#[test]
fn splits_do_not_leak_and_are_deterministic() {
    let raw = raw_dir("split");
    let a = run(&raw);
    let b = run(&raw);
    assert_eq!(a.records, b.records, "same seed, same corpus");
    assert_no_leak(&a.records);
}

#[test]
fn split_proportions() {
    let records: Vec<RawRecord> = (0..200)
        .map(|i| RawRecord {
            source: "x",
            source_id: format!("g{}/{i}", i / 2),
            group: format!("g{}", i / 2),
            features: vec![("class".into(), "fork".into())],
            weight: 1.0,
        })
        .collect();
    let out = split(records, &BuildOptions::new("unused"));
    let count = |s: Split| out.iter().filter(|r| r.split == Some(s)).count();
    assert_eq!(
        (
            count(Split::Train),
            count(Split::Validation),
            count(Split::Test)
        ),
        (140, 30, 30)
    );
    assert_no_leak(&out);
}

/// A group keeps its split when another comes: 100 groups, then a 101st. The cuts move
/// by at most one place each (70 -> 71 training groups, 15 validation, 15 test), so at
/// most two old groups change split; a shuffle of the list would have dealt most anew.
/// Another seed deals another split.
#[test]
fn a_new_group_moves_only_the_groups_at_the_cuts() {
    let records = |n: usize| -> Vec<RawRecord> {
        (0..n)
            .map(|i| RawRecord {
                source: "x",
                source_id: format!("g{i}/0"),
                group: format!("g{i}"),
                features: vec![("class".into(), "fork".into())],
                weight: 1.0,
            })
            .collect()
    };
    let of = |out: Vec<InstanceRecord>| -> BTreeMap<String, Option<Split>> {
        out.into_iter().map(|r| (r.source_id, r.split)).collect()
    };
    let opts = BuildOptions::new("unused");
    let before = of(split(records(100), &opts));
    let after = of(split(records(101), &opts));
    let moved = before.iter().filter(|(id, s)| after[*id] != **s).count();
    assert!(moved <= 2, "{moved} of 100 groups changed split");
    let count = |m: &BTreeMap<String, Option<Split>>, s: Split| {
        m.values().filter(|v| **v == Some(s)).count()
    };
    assert_eq!(count(&after, Split::Train), 71);
    assert_eq!(count(&after, Split::Validation), 15);
    let mut other = BuildOptions::new("unused");
    other.seed = 1;
    let reseeded = of(split(records(100), &other));
    let differ = before.iter().filter(|(id, s)| reseeded[*id] != **s).count();
    assert!(differ > 20, "seed 1 deals {differ} groups differently");
}

/// Groups whose names share a prefix and differ at the end, as a source's scenes do
/// ("kitchens/0" .. "living_rooms/49"), are dealt to every split: each of the three holds
/// at least a fifth of its share from either kind (a hash ranking whose high bits follow
/// the first bytes had put every living room in the test split).
#[test]
fn groups_that_differ_only_at_the_end_are_spread_over_the_splits() {
    let records: Vec<RawRecord> = ["kitchens", "living_rooms"]
        .iter()
        .flat_map(|kind| (0..50).map(move |i| format!("{kind}/{i}")))
        .map(|g| RawRecord {
            source: "ai2thor",
            source_id: format!("{g}/Fork"),
            group: g,
            features: vec![("class".into(), "fork".into())],
            weight: 1.0,
        })
        .collect();
    let out = split(records, &BuildOptions::new("unused"));
    for (s, share) in [(Split::Train, 35), (Split::Validation, 7), (Split::Test, 7)] {
        for kind in ["kitchens/", "living_rooms/"] {
            let n = out
                .iter()
                .filter(|r| r.split == Some(s) && r.source_id.starts_with(kind))
                .count();
            assert!(n * 5 >= share, "{s:?} holds {n} {kind} groups");
        }
    }
}

#[test]
fn bad_input_is_reported_and_the_build_goes_on() {
    let s = Schema::default_schema();
    let err = build(
        &s,
        &BuildOptions::new("/nonexistent/raw"),
        &Progress::hidden(),
    )
    .unwrap_err();
    assert!(matches!(err, BuildError::MissingRaw(_)));
    let empty = std::env::temp_dir().join(format!("clarifind-empty-{}", std::process::id()));
    std::fs::create_dir_all(&empty).unwrap();
    assert!(matches!(
        build(&s, &BuildOptions::new(&empty), &Progress::hidden()),
        Err(BuildError::NoSources(_))
    ));
    let raw = raw_dir("malformed");
    std::fs::write(
        raw.join("ai2thor/ai2thor-object-metadata.json"),
        "{\"kitchens\": [[{\"objectType\": }]]}",
    )
    .unwrap();
    let b = run(&raw);
    let msg = b
        .report
        .skipped
        .iter()
        .find(|m| m.starts_with("ai2thor skipped"))
        .expect("ai2thor reported");
    assert!(msg.contains("ai2thor-object-metadata.json:1:"), "{msg}");
    assert!(!b.report.instances.contains_key("ai2thor"));
    assert_eq!(
        b.report.instances["housekeep"], 7,
        "the other sources still build"
    );
    std::fs::remove_dir_all(raw.join("visual_genome")).unwrap();
    let b = run(&raw);
    assert!(b
        .report
        .missing
        .iter()
        .any(|m| m.starts_with("visual_genome")));
}

/// With `receptacle_baseline = 1` a Housekeep vote counts by how far it stands above the
/// receptacle's mean over every object of the source (the plate's rows set the means in the
/// fixture), is shared among the object's receptacles in that room as before, and each
/// object's instances are then scaled to the mass its raw votes give it: the baseline
/// changes where an object is, not how much of the source it is.
#[test]
fn housekeep_votes_can_count_above_the_receptacle_mean() {
    let raw = raw_dir("baseline");
    let shipped = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data/mappings");
    let mappings = raw.join("mappings");
    std::fs::create_dir_all(&mappings).unwrap();
    for entry in std::fs::read_dir(&shipped).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_owned();
        std::fs::copy(&path, mappings.join(name)).unwrap();
    }
    let hk = mappings.join("housekeep.toml");
    let text = std::fs::read_to_string(&hk).unwrap();
    assert!(
        text.contains("receptacle_baseline = 0.0"),
        "shipped: raw votes"
    );
    // The receptacle baseline alone (the room baseline off).
    assert!(
        text.contains("room_baseline = 1.0"),
        "shipped: the room baseline"
    );
    std::fs::write(
        &hk,
        text.replace("receptacle_baseline = 0.0", "receptacle_baseline = 1.0")
            .replace("room_baseline = 1.0", "room_baseline = 0.0"),
    )
    .unwrap();
    let mut options = BuildOptions::new(&raw);
    options.mappings = Some(mappings);
    let b = build(&Schema::paper(), &options, &Progress::hidden()).unwrap();
    let r = &b.records;
    let w = source_weight("housekeep");
    // The fork's raw mass: kitchen counter 9 and table 5 votes, halved over its two
    // readable kitchen receptacles, and 0.5 at the bedroom table: 0.45 + 0.25 + 0.05 = 0.75.
    // Above the means: counter 9 against (9 + 1) / 2 = 5, (9 - 5) / 10 / 2 = 0.2; table 5
    // against 3, 0.1; the bedroom table's 0.5 is below its mean of 1.75, so no instance.
    // Scaled by 0.75 / 0.3 = 2.5.
    let weight = |id: &str| find(r, "housekeep", id).weight;
    assert!((weight("fork/kitchen/counter") - 0.5 * w).abs() < 1e-12);
    assert!((weight("fork/kitchen/table") - 0.25 * w).abs() < 1e-12);
    assert!(!r
        .iter()
        .any(|x| x.source == "housekeep" && x.source_id == "fork/bedroom/table"));
    // One row each, above its mean (office shelf: mug 6, plate 0; bed: laptop 7, plate
    // 1): the raw mass, as without the baseline.
    assert!((weight("mug/home_office/shelf") - 0.6 * w).abs() < 1e-12);
    assert!((weight("laptop/bedroom/bed") - 0.7 * w).abs() < 1e-12);
    // One living room: coffee table 7.5 against 5.5 (0.2 / 2), television-room shelf 3
    // against 2 (0.1 / 2); raw 0.375 + 0.15, so scaled by 0.525 / 0.15 = 3.5.
    assert!((weight("vase/living_room/coffee_table") - 0.35 * w).abs() < 1e-12);
    assert!((weight("vase/television_room/shelf") - 0.175 * w).abs() < 1e-12);
    assert_eq!(b.report.instances["housekeep"], 6);
    let _ = std::fs::remove_dir_all(&raw);
}

#[test]
fn real_sources_headline_counts() {
    let raw = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/raw");
    if !raw.exists() {
        eprintln!("skipping: {} not present", raw.display());
        return;
    }
    let b = run_open(&raw);
    let c = &b.report.instances;
    assert_eq!(c["ai2thor"], 4373);
    assert_eq!(c["housekeep"], 31629);
    assert_eq!(c["vicomte"], 3822);
    assert_eq!(c["tidybot"], 1268);
    assert_eq!(c["behavior"], 6382);
    assert_eq!(c["behavior_scenes"], 1899);
    assert_eq!(c["conceptnet"], 5402);
    assert_eq!(c["coco"], 765);
    assert_eq!(c["near"], 37589);
    assert_eq!(c["hop"], 19379);
    assert_eq!(c["kin"], 3171);
    assert_eq!(c["neighbour"], 5014);
    assert_no_leak(&b.records);
    // TidyBot's scenarios as spelled: its Lego, RC and remote control cars are toys, not
    // cars in living rooms, and its coasters no toasters.
    let tidybot_class = |class: &str| {
        b.records
            .iter()
            .filter(|r| r.source == "tidybot")
            .filter(|r| r.features.iter().any(|(t, v)| t == "class" && v == class))
            .count()
    };
    assert_eq!(tidybot_class("car"), 0);
    assert_eq!(tidybot_class("toaster"), 0);
    assert_eq!(tidybot_class("coaster"), 2);
    let schema = Schema::default_schema();
    // A room name means one room to every reader: a child's room is a bedroom whichever
    // source names it, and no reader leaves out a room name that another reader maps.
    let spelled = |name: &str| name.to_lowercase().replace('_', " ");
    let mut mapped: BTreeMap<String, (String, &str)> = BTreeMap::new();
    for source in c.keys() {
        let m = clarifind_corpus::mapping::Mapping::load(None, source, &schema).unwrap();
        for name in m.keys("rooms") {
            let room = m.get("rooms", name).unwrap_or_default().to_string();
            if let Some((other, by)) = mapped.get(&spelled(name)) {
                assert_eq!(&room, other, "{source} maps room {name} apart from {by}");
            }
            mapped.insert(spelled(name), (room, source.as_str()));
        }
    }
    for (source, kinds) in &b.report.unmapped {
        for name in kinds.get("room").into_iter().flat_map(|rooms| rooms.keys()) {
            assert!(
                !mapped.contains_key(&spelled(name)),
                "{source} leaves out room {name}, which {} maps",
                mapped[&spelled(name)].1
            );
        }
    }
    let stats = CorpusStats::from_records(&b.records);
    let gaps = stats.uncovered(&schema);
    // Every room and location has instances (BEHAVIOR places things on walls).
    assert!(!gaps.contains_key("room"), "{gaps:?}");
    assert!(!gaps.contains_key("location"), "{gaps:?}");
    // Breadth: hundreds of classes carry room evidence from some source.
    let with_room: std::collections::BTreeSet<&str> = b
        .records
        .iter()
        .filter(|r| r.features.iter().any(|(t, _)| t == "room"))
        .filter_map(|r| r.features.iter().find(|(t, _)| t == "class"))
        .map(|(_, v)| v.as_str())
        .collect();
    assert!(with_room.len() >= 400, "{}", with_room.len());
    for everyday in [
        "towel",
        "toothbrush",
        "skillet",
        "shampoo",
        "pillow",
        "stapler",
        "hammer",
        // Read since the vocabulary takes a listed object's every WordNet sense, paper
        // goods and listed stuff: toilet paper, a plunger, glue, shoes.
        "toilet paper",
        "plunger",
        "glue",
        "shoe",
    ] {
        assert!(
            with_room.contains(everyday),
            "{everyday} has no room evidence"
        );
    }
    // The shipped corpus build is this build.
    let shipped = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../corpus/instances.jsonl");
    let on_disk = CorpusStats::read(&shipped).unwrap();
    let first_diff = on_disk.iter().zip(&b.records).position(|(a, b)| a != b);
    assert!(
        on_disk.len() == b.records.len() && first_diff.is_none(),
        "corpus/ is stale (first difference at {first_diff:?}, {} vs {} instances): rerun `clarifind corpus build`",
        on_disk.len(),
        b.records.len()
    );
}

/// The shipped multiplier of a source's instances (chosen on validation).
fn source_weight(source: &str) -> f64 {
    clarifind_corpus::mapping::Mapping::load(None, source, &Schema::paper())
        .unwrap()
        .number("source_weight", 1.0)
}

#[test]
fn new_sources_map_their_fixtures_on_the_papers_schema() {
    let b = run(&raw_dir("new-paper"));
    let r = &b.records;
    // BEHAVIOR: the room from the support chain, location and reference object from the
    // support, dirt cover and fill as states.
    assert_eq!(
        feats(find(r, "behavior", "tidy_bathroom/toothbrush.n.01_1")),
        vec![
            "class=toothbrush",
            "cleanliness=dirty",
            "location=sink",
            "reference object=sink",
            "room=bathroom"
        ]
    );
    assert_eq!(
        feats(find(r, "behavior", "wash_pan/water_bottle.n.01_1")),
        vec!["class=bottle", "fullness=full", "room=kitchen"]
    );
    // No towel, frying pan or table fork among the paper's classes: counted for the
    // vocabulary, with whether the record placed them.
    let objects = &b.report.unmapped_objects["behavior"];
    assert_eq!(objects["towel"], [1, 1]);
    assert_eq!(objects["frying pan"], [1, 1]);
    assert_eq!(objects["car"], [1, 0], "a garden is no room of the schema");
    assert!(b.report.skipped.iter().any(|m| m.contains("broken_task")));
    // ConceptNet: votes as ln(1 + votes); a zero-vote edge and non-household starts add
    // nothing; LocatedNear runs both ways.
    let e = find(r, "conceptnet", "cn4/toothbrush/AtLocation/bathroom");
    assert_eq!(feats(e), vec!["class=toothbrush", "room=bathroom"]);
    assert!((e.weight - 4f64.ln() * source_weight("conceptnet")).abs() < 1e-12);
    assert_eq!(
        feats(find(r, "conceptnet", "cn4/toothbrush/AtLocation/cup")),
        vec!["class=toothbrush", "reference object=cup"]
    );
    assert!(!r
        .iter()
        .any(|x| x.source_id == "cn4/fork/AtLocation/kitchen"));
    assert!(!r.iter().any(|x| x.source_id.contains("/cat/")));
    // ConceptNet's "mouse" is the rodent (`[not_objects]`): no edge naming it at either
    // end is read, and each is counted; "computer mouse" is the schema's mouse.
    assert!(!r
        .iter()
        .any(|x| x.source == "conceptnet" && x.source_id.split('/').any(|p| p == "mouse")));
    assert_eq!(
        feats(find(
            r,
            "conceptnet",
            "cn4/computer mouse/AtLocation/office"
        )),
        vec!["class=mouse", "room=office"]
    );
    assert_eq!(
        b.report.unmapped["conceptnet"]["concept in another sense"]["mouse"], 3,
        "one AtLocation edge and a LocatedNear edge read both ways"
    );
    assert_eq!(b.report.unmapped_objects["conceptnet"]["towel"], [1, 1]);
    // The excerpt lists the comb (an IsA edge only); ConceptNet 4 places it.
    assert_eq!(b.report.unmapped_objects["conceptnet"]["comb"], [1, 1]);
    // ConceptNet 4's other concepts count only where an edge puts them in a room or at a
    // location of the schema, and apart from the excerpt's objects.
    let concepts = &b.report.unmapped_objects[clarifind_corpus::conceptnet::CONCEPTS];
    assert_eq!(
        concepts["rake"],
        [1, 1],
        "the tree is no place of the schema"
    );
    assert_eq!(concepts["typewriter"], [2, 2]);
    assert!(!concepts.contains_key("computer hacker"));
    assert!(!concepts.contains_key("comb"));
    assert!(
        !b.report.unmapped_objects["conceptnet"].contains_key("bath towel"),
        "only the excerpt's own object may become a class"
    );
    // COCO: P(j | i) as weight, locations through the mapping, no giraffe.
    let e = find(r, "coco", "fork/knife");
    assert_eq!(feats(e), vec!["class=fork", "reference object=knife"]);
    assert!((e.weight - 0.6 * source_weight("coco")).abs() < 1e-12);
    assert_eq!(
        feats(find(r, "coco", "fork/dining table")),
        vec!["class=fork", "location=kitchen table"]
    );
    assert!(b.report.unmapped["coco"]["class"].contains_key("giraffe"));
    // BEHAVIOR scenes: one instance per (scene, room, class) present; two chairs in one
    // kitchen are one; a category missing from the table is read by its name (toaster);
    // walls are no object, a corridor no room, a count of 0 no presence.
    let scenes: Vec<(&str, Vec<String>)> = r
        .iter()
        .filter(|x| x.source == "behavior_scenes")
        .map(|x| (x.source_id.as_str(), feats(x)))
        .collect();
    let want =
        |id, class: &str, room: &str| (id, vec![format!("class={class}"), format!("room={room}")]);
    assert_eq!(
        scenes,
        vec![
            want("house_a/bathroom_0/toilet", "toilet", "bathroom"),
            want("house_a/kitchen_0/chair", "chair", "kitchen"),
            want("house_a/kitchen_0/microwave", "microwave", "kitchen"),
            want("house_a/kitchen_0/toaster", "toaster", "kitchen"),
            want("office_b/private_office_0/book", "book", "office"),
        ]
    );
    let e = find(r, "behavior_scenes", "house_a/kitchen_0/chair");
    assert!((e.weight - source_weight("behavior_scenes")).abs() < 1e-12);
    assert_eq!(
        b.report.unmapped_objects["behavior_scenes"]["straight chair"],
        [1, 1]
    );
    assert_eq!(b.report.unmapped["behavior_scenes"]["room"]["corridor"], 1);
    // Derived: things next to a toothbrush are where toothbrushes are.
    let near = find(r, "near", "behavior/tidy_bathroom/toothbrush.n.01_1");
    assert_eq!(
        feats(near),
        vec!["reference object=toothbrush", "room=bathroom"]
    );
    assert_eq!(
        near.split,
        find(r, "behavior", "tidy_bathroom/toothbrush.n.01_1").split
    );
}

#[test]
fn the_open_schema_keeps_what_the_papers_drops() {
    let b = run_open(&raw_dir("new-open"));
    let r = &b.records;
    assert_eq!(
        feats(find(r, "behavior", "tidy_bathroom/towel.n.01_1")),
        vec![
            "class=towel",
            "cleanliness=clean",
            "location=shelf",
            "room=bathroom"
        ]
    );
    // WordNet's synonyms and kinds of known classes became synonyms in the schema.
    assert_eq!(
        feats(find(r, "behavior", "wash_pan/frying_pan.n.01_1")),
        vec!["class=skillet", "location=counter", "room=kitchen"]
    );
    assert_eq!(
        feats(find(r, "behavior", "wash_pan/tablefork.n.01_1")),
        vec!["class=fork", "reference object=skillet", "room=kitchen"]
    );
    assert_eq!(
        feats(find(r, "behavior", "wash_pan/water_bottle.n.01_1")),
        vec![
            "class=bottle",
            "fullness=full",
            "reference object=cabinet",
            "room=kitchen"
        ]
    );
    assert_eq!(
        feats(find(r, "conceptnet", "cn5/towel/AtLocation/bathroom")),
        vec!["class=towel", "room=bathroom"]
    );
    assert_eq!(
        feats(find(r, "ai2thor", "kitchens/0/Spatula|1"))[0],
        "class=spatula"
    );
    // The open vocabulary has the coaster, and a remote control car is a toy.
    assert_eq!(
        feats(find(r, "tidybot", "scenario0/4/coaster")),
        vec!["class=coaster", "location=shelf", "room=kitchen"]
    );
    assert_eq!(
        feats(find(r, "tidybot", "scenario0/5/remote control car")),
        vec!["class=toy", "location=shelf", "room=kitchen"]
    );
    // ConceptNet's "glasses" hold wine, though a person's "glasses" are spectacles to the
    // schema: the mapping's `[classes]` and `[places_read_as]` read them as the wine
    // glass at either end, of an AtLocation edge and of a LocatedNear edge both ways.
    assert_eq!(
        feats(find(r, "conceptnet", "cn4/glasses/AtLocation/cabinet")),
        vec!["class=wine glass", "reference object=cabinet"]
    );
    assert_eq!(
        feats(find(r, "conceptnet", "cn4/wine/LocatedNear/glasses")),
        vec!["class=wine", "reference object=wine glass"]
    );
    assert_eq!(
        feats(find(r, "conceptnet", "cn4/glasses/LocatedNear/wine")),
        vec!["class=wine glass", "reference object=wine"]
    );
}

fn record(
    source: &str,
    id: &str,
    features: &[(&str, &str)],
    weight: f64,
    split: Split,
) -> InstanceRecord {
    InstanceRecord {
        features: features
            .iter()
            .map(|(t, v)| (t.to_string(), v.to_string()))
            .collect(),
        weight,
        source: source.into(),
        source_id: id.into(),
        split: Some(split),
    }
}

/// A stapler known only by its desk is where desks are: the desk's rooms (3 office, 1
/// bedroom) mixed over the stapler's two desk edges (weights 2 and 1) into H = (0.75,
/// 0.25), carried by the edges' mean weight 1.5 × hop_weight 2 = 3: office 2.25, bedroom
/// 0.75. A location's rooms leave out the class's own instances (the stapler's office
/// shelf), an instance with a room derives nothing, and derived instances keep their
/// originals' split.
#[test]
fn hop_rooms_put_a_class_where_its_furniture_is() {
    use clarifind_corpus::hop_rooms;
    let mut v = vec![
        record(
            "cn",
            "desk/office",
            &[("class", "desk"), ("room", "office")],
            3.0,
            Split::Train,
        ),
        record(
            "cn",
            "desk/bedroom",
            &[("class", "desk"), ("room", "bedroom")],
            1.0,
            Split::Test,
        ),
        record(
            "cn",
            "stapler/desk/1",
            &[("class", "stapler"), ("reference object", "desk")],
            2.0,
            Split::Validation,
        ),
        record(
            "cn",
            "stapler/desk/2",
            &[("class", "stapler"), ("reference object", "desk")],
            1.0,
            Split::Validation,
        ),
    ];
    let got = hop_rooms(&v, 2.0, false);
    let mut rows: Vec<(String, String, f64)> = got
        .iter()
        .map(|r| (r.source_id.clone(), feats(r).join(" "), r.weight))
        .collect();
    rows.sort_by(|a, b| a.0.cmp(&b.0));
    assert_eq!(rows.len(), 2, "{rows:?}");
    assert_eq!(
        rows[0].0,
        "cn/stapler/validation/bedroom/reference object=desk"
    );
    assert_eq!(
        rows[0].1,
        "class=stapler reference object=desk room=bedroom"
    );
    assert!((rows[0].2 - 0.75).abs() < 1e-12, "{rows:?}");
    assert_eq!(rows[1].1, "class=stapler reference object=desk room=office");
    assert!((rows[1].2 - 2.25).abs() < 1e-12, "{rows:?}");
    assert!(got
        .iter()
        .all(|r| r.split == Some(Split::Validation) && r.source == "hop"));
    // With lift, the desk's shares (0.75, 0.25) over the corpus's (the same: the desk is
    // all the corpus has) are even: office 1.5, bedroom 1.5.
    let lifted: Vec<f64> = hop_rooms(&v, 2.0, true).iter().map(|r| r.weight).collect();
    assert!(
        lifted.len() == 2 && lifted.iter().all(|w| (w - 1.5).abs() < 1e-12),
        "{lifted:?}"
    );
    // The shelf's rooms without the stapler's own instance: only the book's bedroom.
    v.push(record(
        "hk",
        "stapler/shelf/office",
        &[
            ("class", "stapler"),
            ("location", "shelf"),
            ("room", "office"),
        ],
        1.0,
        Split::Train,
    ));
    v.push(record(
        "hk",
        "book/shelf/bedroom",
        &[
            ("class", "book"),
            ("location", "shelf"),
            ("room", "bedroom"),
        ],
        1.0,
        Split::Train,
    ));
    v.push(record(
        "hk",
        "stapler/shelf",
        &[("class", "stapler"), ("location", "shelf")],
        1.0,
        Split::Train,
    ));
    let got = hop_rooms(&v, 2.0, false);
    let shelf: Vec<String> = got
        .iter()
        .filter(|r| r.source_id.starts_with("hk/"))
        .map(|r| format!("{} {}", feats(r).join(" "), r.weight))
        .collect();
    assert_eq!(shelf, vec!["class=stapler room=bedroom 2"]);
    assert!(hop_rooms(&v, 0.0, false).is_empty());
}

/// A hop instance keeps what its original says of the object but its location: a red
/// cup by a desk (weight 1), a cup by a bed (weight 3) and a cup on a shelf (weight 2),
/// with desks and shelves only in offices and beds only in bedrooms, give mass
/// 1 × 6 / 3 = 2 split by weight: (red cup by a desk, office) 1/3, (cup by a bed,
/// bedroom) 1 and (cup, office) 2/3, the shelf left out. The cup's own rooms (office 1,
/// bedroom 1) are what the mixed H = (0.5, 0.5) gives.
#[test]
fn hop_instances_keep_what_the_original_says_of_the_object() {
    use clarifind_corpus::hop_rooms;
    let v = vec![
        record(
            "cn",
            "desk",
            &[("class", "desk"), ("room", "office")],
            1.0,
            Split::Train,
        ),
        record(
            "cn",
            "bed",
            &[("class", "bed"), ("room", "bedroom")],
            1.0,
            Split::Train,
        ),
        record(
            "cn",
            "book/shelf",
            &[("class", "book"), ("location", "shelf"), ("room", "office")],
            1.0,
            Split::Train,
        ),
        record(
            "cn",
            "cup/desk",
            &[
                ("class", "cup"),
                ("colour", "red"),
                ("reference object", "desk"),
            ],
            1.0,
            Split::Train,
        ),
        record(
            "cn",
            "cup/bed",
            &[("class", "cup"), ("reference object", "bed")],
            3.0,
            Split::Train,
        ),
        record(
            "cn",
            "cup/shelf",
            &[("class", "cup"), ("location", "shelf")],
            2.0,
            Split::Train,
        ),
    ];
    let mut got: Vec<(String, f64)> = hop_rooms(&v, 1.0, false)
        .iter()
        .map(|r| (feats(r).join(" "), r.weight))
        .collect();
    got.sort_by(|a, b| a.0.cmp(&b.0));
    let want = [
        (
            "class=cup colour=red reference object=desk room=office",
            1.0 / 3.0,
        ),
        ("class=cup reference object=bed room=bedroom", 1.0),
        ("class=cup room=office", 2.0 / 3.0),
    ];
    assert_eq!(got.len(), want.len(), "{got:?}");
    for ((features, weight), (want_features, want_weight)) in got.iter().zip(want) {
        assert_eq!(features, want_features);
        assert!((weight - want_weight).abs() < 1e-12, "{got:?}");
    }
}

/// The vocabulary on the fixtures, read through the installed WordNet: which ConceptNet
/// names become classes.
#[test]
fn graph_concepts_become_classes_only_as_objects() {
    let dir = Path::new("/usr/share/wordnet");
    if !dir.join("data.noun").exists() {
        eprintln!("skipped: WordNet is not installed (apt-get install wordnet-base)");
        assert!(std::env::var("CI").is_err(), "CI must install wordnet-base");
        return;
    }
    let wn = clarifind_parse::wordnet::WordNet::load(dir).unwrap();
    let raw = raw_dir("vocabulary");
    let (vocab, _) = clarifind_corpus::vocabulary::propose(
        &Schema::paper(),
        &BuildOptions::new(&raw),
        &wn,
        &Progress::hidden(),
    )
    .unwrap();
    let added: Vec<&str> = vocab.classes.iter().map(|c| c.name.as_str()).collect();
    let dropped = |why: &str, name: &str| vocab.dropped.get(why).is_some_and(|s| s.contains(name));
    // The excerpt's comb, placed by one ConceptNet 4 edge; a typewriter placed twice.
    assert!(added.contains(&"comb"), "{added:?}");
    assert!(added.contains(&"typewriter"), "{added:?}");
    // A concept outside the excerpt is read by WordNet's first sense only: a rake is a
    // libertine first (a source that lists objects may mean the tool).
    assert!(
        dropped("not an object in WordNet", "rake"),
        "{:?}",
        vocab.dropped
    );
    // Placed twice, but a surface, and a category of the schema's chairs, beds and tables.
    assert!(dropped(
        "a graph concept that is a place or surface",
        "pavement"
    ));
    assert!(dropped(
        "a graph concept that is a category of classes",
        "furniture"
    ));
    for name in ["rake", "pavement", "furniture", "computer hacker"] {
        assert!(!added.contains(&name), "{name}");
    }
    // The shipped `[synonyms_moved]` gives "monitor" to the computer monitor, which no
    // fixture names: the word stays the TV's, and the report says why.
    assert!(
        dropped("a synonym to move whose class no source adds", "monitor"),
        "{:?}",
        vocab.dropped
    );
    assert!(vocab.synonyms_moved.is_empty());
}

/// An observed (class, room) instance of a source "src".
fn observed_in(class: &str, room: &str, w: f64, split: Split) -> InstanceRecord {
    record(
        "src",
        &format!("{class}/{room}"),
        &[("class", class), ("room", room)],
        w,
        split,
    )
}

/// A derived source's (room, weight) rows for `class`, by room.
fn derived_rooms(got: &[InstanceRecord], class: &str) -> Vec<(String, f64)> {
    let mut rows: Vec<(String, f64)> = got
        .iter()
        .filter(|r| r.features[0].1 == class)
        .map(|r| (r.features[1].1.clone(), r.weight))
        .collect();
    rows.sort_by(|a, b| a.0.cmp(&b.0));
    rows
}

/// Lotion, placed by no source, is where the other toiletries are: its kind one step up
/// (toiletry) has three kin with rooms: toothpaste all bathroom (weights 3), deodorant 1
/// bathroom + 1 bedroom, perfume all bedroom, normalised each and averaged: bathroom
/// (1 + 0.5) / 3 = 0.5, bedroom 0.5, times kin_weight 2: 1.0 each. The lotion's own
/// instances never count (none here); the comb has only two kin under its first kind
/// (fewer than min_kin 3), so its second, device, with the three toiletries and the
/// hammer, is used; a kind with more than max_kin kin stops the search.
#[test]
fn kin_rooms_put_a_class_where_its_kind_is() {
    use clarifind_corpus::kin_rooms;
    use clarifind_corpus::taxonomy::Taxonomy;
    let taxonomy = Taxonomy::parse(
        "lotion\ttoiletry.1\tdevice.2\n\
         toothpaste\ttoiletry.1\tdevice.2\n\
         deodorant\ttoiletry.1\tdevice.2\n\
         perfume\ttoiletry.1\tdevice.2\n\
         comb\thair_care.3\tdevice.2\n\
         brush\thair_care.3\tdevice.2\n\
         hammer\ttool.4\tdevice.2\n",
        "test.tsv",
    )
    .unwrap();
    let at = observed_in;
    let v = vec![
        at("toothpaste", "bathroom", 3.0, Split::Train),
        at("deodorant", "bathroom", 1.0, Split::Test),
        at("deodorant", "bedroom", 1.0, Split::Validation),
        at("perfume", "bedroom", 2.0, Split::Train),
        at("hammer", "garage", 1.0, Split::Train),
        // Derived instances are not knowledge of a class's rooms.
        record(
            "hop",
            "src/hammer/x",
            &[("class", "brush"), ("room", "kitchen")],
            5.0,
            Split::Train,
        ),
    ];
    let got = kin_rooms(&v, &taxonomy, 2.0, 3, 40);
    let of = |class: &str| derived_rooms(&got, class);
    let lotion = of("lotion");
    assert_eq!(lotion.len(), 2, "{lotion:?}");
    assert_eq!(lotion[0].0, "bathroom");
    assert!((lotion[0].1 - 1.0).abs() < 1e-12 && (lotion[1].1 - 1.0).abs() < 1e-12);
    // The comb: device's kin are toothpaste, deodorant, perfume and the hammer (the brush
    // has no observed room): bathroom (1 + 0.5) / 4, bedroom (0.5 + 1) / 4, garage 1/4,
    // each × 2.
    let comb = of("comb");
    let expect = [("bathroom", 0.75), ("bedroom", 0.75), ("garage", 0.5)];
    assert_eq!(comb.len(), 3, "{comb:?}");
    for ((room, w), (er, ew)) in comb.iter().zip(expect) {
        assert_eq!(room, er);
        assert!((w - ew).abs() < 1e-12, "{comb:?}");
    }
    assert!(got
        .iter()
        .all(|r| r.source == "kin" && r.split == Some(Split::Train)));
    assert!(got
        .iter()
        .any(|r| r.source_id == "wordnet/toiletry.1/lotion/bathroom"));
    // max_kin 3: device (4 kin) is too broad, so the comb gets nothing; weight 0: nothing.
    assert!(kin_rooms(&v, &taxonomy, 2.0, 3, 3)
        .iter()
        .all(|r| r.features[0].1 != "comb"));
    assert!(kin_rooms(&v, &taxonomy, 0.0, 3, 40).is_empty());
}

/// A chisel, placed by no source, is where its nearest classes in the word vectors are,
/// weighted by cosine: with count 2, its two nearest neighbours that some observed
/// instance puts in a room are the hammer (cosine 0.6; all garage) and the knife (0.2;
/// kitchen 3, garage 1, shares 0.75 / 0.25); the wrench, nearer than the knife, has no
/// observed room (only a derived one) and is skipped, the saw is the third. Garage (0.6 ×
/// 1 + 0.2 × 0.25) / 0.8 = 0.8125, kitchen 0.2 × 0.75 / 0.8 = 0.1875, each × weight 2.
/// The hammer's own instance never counts for the hammer: its neighbours are the chisel
/// (no room) and the knife, so it is where the knife is.
#[test]
fn neighbour_rooms_put_a_class_where_its_nearest_classes_are() {
    use clarifind_corpus::neighbour_rooms;
    use clarifind_corpus::neighbours::Neighbours;
    let neighbours = Neighbours::parse(
        "chisel\thammer\t0.6\n\
         chisel\twrench\t0.5\n\
         chisel\tknife\t0.2\n\
         chisel\tsaw\t0.1\n\
         hammer\tchisel\t0.6\n\
         hammer\tknife\t0.3\n",
        "test.tsv",
    )
    .unwrap();
    let at = observed_in;
    let v = vec![
        at("hammer", "garage", 2.0, Split::Train),
        at("knife", "kitchen", 3.0, Split::Validation),
        at("knife", "garage", 1.0, Split::Test),
        at("saw", "bedroom", 1.0, Split::Train),
        record(
            "kin",
            "wordnet/tool.1/wrench/garage",
            &[("class", "wrench"), ("room", "living room")],
            5.0,
            Split::Train,
        ),
    ];
    let got = neighbour_rooms(&v, &neighbours, 2.0, 2);
    let of = |class: &str| derived_rooms(&got, class);
    let chisel = of("chisel");
    let expect = [("garage", 2.0 * 0.8125), ("kitchen", 2.0 * 0.1875)];
    assert_eq!(chisel.len(), 2, "{chisel:?}");
    for ((room, w), (er, ew)) in chisel.iter().zip(expect) {
        assert_eq!(room, er);
        assert!((w - ew).abs() < 1e-12, "{chisel:?}");
    }
    let hammer = of("hammer");
    let expect = [("garage", 0.5), ("kitchen", 1.5)];
    for ((room, w), (er, ew)) in hammer.iter().zip(expect) {
        assert_eq!(room, er);
        assert!((w - ew).abs() < 1e-12, "{hammer:?}");
    }
    assert!(got
        .iter()
        .all(|r| r.source == "neighbour" && r.split == Some(Split::Train)));
    assert!(got.iter().any(|r| r.source_id == "vectors/chisel/garage"));
    // With count 3 the saw's bedroom joins: 0.1 / 0.9 of the mixture, × 2.
    let three = neighbour_rooms(&v, &neighbours, 2.0, 3);
    let bedroom = three
        .iter()
        .find(|r| r.features[0].1 == "chisel" && r.features[1].1 == "bedroom")
        .map(|r| r.weight);
    assert!(
        bedroom.is_some_and(|w| (w - 2.0 * 0.1 / 0.9).abs() < 1e-12),
        "{bedroom:?}"
    );
    assert!(neighbour_rooms(&v, &neighbours, 0.0, 2).is_empty());
    assert!(neighbour_rooms(&v, &neighbours, 2.0, 0).is_empty());
}
