//! The one planner-settings type: it round-trips through TOML and JSON, it is what a scenario
//! file's `[planner]` table reads, and the `plan` command's options are its keys, each listed in
//! the help with its default.

#![cfg(all(feature = "scenario", feature = "plot"))]

use std::time::Duration;

mod common;

use covplan::metric::CostRule;
use covplan::planner::{
    Algorithm, Choice, HeuristicKind, MetricKind, PlannerSettings, PolicyKind, SettingsError,
    SettingsFile, Space,
};
use covplan::scenario::Problem;
use covplan::search::{INFINITE_LOOKAHEAD, Limits};

fn samples() -> Vec<PlannerSettings> {
    let default = PlannerSettings::default();
    vec![
        default,
        PlannerSettings {
            algorithm: Algorithm::Lra(INFINITE_LOOKAHEAD),
            rule: CostRule::JointChord,
            heuristic: HeuristicKind::JointDistance,
            limits: Limits {
                max_expansions: Some(123_456),
                time_limit: Some(Duration::from_millis(2500)),
            },
            ..default
        },
        PlannerSettings {
            algorithm: Algorithm::AStar,
            weight: 2.5,
            metric: MetricKind::Euclidean,
            heading_scale: 0.25,
            ik: PolicyKind::Seeded,
            heuristic: HeuristicKind::StraightLine,
            ..default
        },
        PlannerSettings {
            algorithm: Algorithm::Lra(2),
            space: Space::Joint,
            joint_steps: 48,
            shortcut: false,
            ..default
        },
        PlannerSettings {
            algorithm: Algorithm::Lra(7),
            metric: MetricKind::MStar,
            rule: CostRule::GaussLegendre2,
            ..default
        },
        PlannerSettings {
            algorithm: Algorithm::Dijkstra,
            heuristic: HeuristicKind::Zero,
            ..default
        },
    ]
}

#[test]
fn settings_round_trip_through_toml_and_json() {
    for settings in samples() {
        let toml_text = toml::to_string(&settings).unwrap();
        let back: PlannerSettings = toml::from_str(&toml_text).unwrap();
        assert_eq!(back, settings, "{toml_text}");
        let json = serde_json::to_string(&settings).unwrap();
        let back: PlannerSettings = serde_json::from_str(&json).unwrap();
        assert_eq!(back, settings, "{json}");
    }
    let inf = toml::to_string(&samples()[1]).unwrap();
    assert!(inf.contains("lookahead = \"inf\""), "{inf}");
}

#[test]
fn a_scenario_reads_the_same_table() {
    let base = include_str!("../scenarios/three-link.toml");
    for settings in samples() {
        let table = toml::to_string(&settings).unwrap();
        let file = format!("{base}\n[planner]\n{table}");
        let problem = Problem::from_toml(&file, "settings.toml").unwrap();
        assert_eq!(problem.planning, settings, "{table}");
    }
}

#[test]
fn bad_settings_name_their_key() {
    let cases = [
        ("algorithm = \"bfs\"", "algorithm"),
        ("algorithm = \"astar\"\nlookahead = 2", "lookahead"),
        ("algorithm = \"lra\"\nlookahead = 0", "lookahead"),
        ("weight = 0.5", "weight"),
        ("algorithm = \"dijkstra\"\nweight = 2", "weight"),
        ("metric = \"manhattan\"", "metric"),
        ("heading_scale = -1", "heading_scale"),
        ("max_expansions = 0", "max_expansions"),
        ("time_limit = 0", "time_limit"),
    ];
    for (table, key) in cases {
        let file: SettingsFile = toml::from_str(table).unwrap();
        let error: SettingsError = PlannerSettings::try_from(file).unwrap_err();
        assert_eq!(error.key(), key, "{table}: {error}");
        let through_serde = toml::from_str::<PlannerSettings>(table).unwrap_err();
        assert!(
            through_serde.message().contains(&format!("`{key}`")),
            "{through_serde}"
        );
    }
    assert!(toml::from_str::<PlannerSettings>("speed = 3").is_err());
}

#[test]
fn overriding_the_algorithm_keeps_what_goes_with_it() {
    let mut settings = PlannerSettings {
        algorithm: Algorithm::Lra(4),
        ..PlannerSettings::default()
    };
    let lra = SettingsFile {
        algorithm: Some("lra".into()),
        ..SettingsFile::default()
    };
    settings.apply(&lra).unwrap();
    assert_eq!(
        settings.algorithm,
        Algorithm::Lra(4),
        "a bare `lra` keeps α"
    );
    let weighted = PlannerSettings {
        weight: 2.0,
        ..PlannerSettings::default()
    };
    let mut dijkstra = weighted;
    let error = dijkstra
        .apply(&SettingsFile {
            algorithm: Some("dijkstra".into()),
            ..SettingsFile::default()
        })
        .unwrap_err();
    assert_eq!(error.key(), "weight");
    assert!(error.to_string().contains("not dijkstra"), "{error}");
    assert_eq!(dijkstra, weighted, "refused, so unchanged");
    // Fields set directly are checked before planning.
    let direct = PlannerSettings {
        algorithm: Algorithm::Dijkstra,
        ..weighted
    };
    assert!(direct.check(3).is_err());
    let joint_distance = PlannerSettings {
        heuristic: HeuristicKind::JointDistance,
        ..PlannerSettings::default()
    };
    assert!(joint_distance.check(4).is_ok() && joint_distance.check(5).is_err());
}

#[test]
fn applying_overrides_changes_only_what_they_give() {
    let mut settings = samples()[1];
    let before = settings;
    settings
        .apply(&SettingsFile {
            metric: Some("euclidean".into()),
            ..SettingsFile::default()
        })
        .unwrap();
    assert_eq!(settings.metric, MetricKind::Euclidean);
    assert_eq!(
        (settings.algorithm, settings.limits),
        (before.algorithm, before.limits)
    );
    let refused = settings.apply(&SettingsFile {
        rule: Some("simpson".into()),
        ..SettingsFile::default()
    });
    assert!(refused.is_err());
    assert_eq!(
        settings.rule, before.rule,
        "a refused override changes nothing"
    );
}

/// The `plan` example's help.
fn plan_help() -> String {
    String::from_utf8(common::examples::plan(&["--help"]).stdout).unwrap()
}

#[test]
fn the_plan_help_lists_every_setting_with_its_default() {
    let help = plan_help();
    let defaults = serde_json::to_value(PlannerSettings::default()).unwrap();
    let every_key = serde_json::to_value(samples()[1]).unwrap();
    for key in every_key.as_object().unwrap().keys() {
        let option = format!("--{}", key.replace('_', "-"));
        let start = help
            .find(&format!("{option} "))
            .unwrap_or_else(|| panic!("{option} missing from\n{help}"));
        let entry = &help[start..];
        let entry = &entry[..entry[2..].find("\n  -").map_or(entry.len(), |end| end + 2)];
        let shown = match &defaults[key] {
            serde_json::Value::Null if key == "lookahead" => "1".to_owned(),
            serde_json::Value::Null => "no limit".to_owned(),
            serde_json::Value::String(name) => name.clone(),
            number => number.to_string().trim_end_matches(".0").to_owned(),
        };
        assert!(
            entry.contains(&format!("[default: {shown}]")),
            "{option}: expected [default: {shown}] in {entry}"
        );
    }
    // Every name a choice takes, as the settings spell them.
    for names in [
        MetricKind::names(),
        CostRule::names(),
        PolicyKind::names(),
        HeuristicKind::names(),
        Space::names(),
    ] {
        assert!(help.contains(&names), "{names} missing from\n{help}");
    }
}

/// ARA\* and weighted A\* by name: `ara:E` keeps its first weight through TOML, `astar:W` sets the
/// weight, and a first weight below 1 or a weight on ARA\* is refused with the key.
#[test]
fn ara_and_weighted_astar_names_in_settings() {
    let ara: PlannerSettings = toml::from_str("algorithm = \"ara:2.5\"").unwrap();
    assert_eq!(ara.algorithm, Algorithm::Ara(250));
    assert_eq!(ara.algorithm.name_weight(), Some(2.5));
    assert_eq!(ara.algorithm.name(), "ara:2.5");
    let back: PlannerSettings = toml::from_str(&toml::to_string(&ara).unwrap()).unwrap();
    assert_eq!(back, ara);
    assert!(
        !PlannerSettings {
            limits: Limits {
                time_limit: Some(Duration::from_millis(5)),
                ..Limits::default()
            },
            ..ara
        }
        .is_optimal()
    );
    assert!(ara.is_optimal(), "ARA* without a limit runs to the optimum");
    let bare: PlannerSettings = toml::from_str("algorithm = \"ara\"").unwrap();
    assert_eq!(bare.algorithm, Algorithm::Ara(300));
    let focal: PlannerSettings = toml::from_str("algorithm = \"focal:1.25\"").unwrap();
    assert_eq!(focal.algorithm, Algorithm::Focal(125));
    assert_eq!(
        toml::from_str::<PlannerSettings>(&toml::to_string(&focal).unwrap()).unwrap(),
        focal
    );
    assert!(!focal.is_optimal());
    let exact: PlannerSettings = toml::from_str("algorithm = \"focal:1\"").unwrap();
    assert!(exact.is_optimal(), "focal search at weight 1 is optimal");
    let weighted: PlannerSettings = toml::from_str("algorithm = \"astar:1.5\"").unwrap();
    assert_eq!(
        (weighted.algorithm, weighted.weight),
        (Algorithm::AStar, 1.5)
    );
    assert!(!weighted.is_optimal());
    for (text, key) in [
        ("algorithm = \"ara:0.5\"", "algorithm"),
        ("algorithm = \"focal:1.234\"", "algorithm"),
        ("algorithm = \"astar:0.5\"", "algorithm"),
        ("algorithm = \"ara\"\nweight = 2", "weight"),
    ] {
        let error = toml::from_str::<PlannerSettings>(text).unwrap_err();
        assert!(error.to_string().contains(key), "{text}: {error}");
    }
}
