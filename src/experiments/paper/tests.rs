//! The preset table: every panel valid, listed, and as the paper describes it.

use super::{ids, list, preset, with_continuation, PresetOptions};
#[cfg(feature = "figures")]
use crate::output::write_csv;
use crate::work::Control;
use std::sync::atomic::AtomicBool;

fn resolution(resolution: Option<usize>) -> PresetOptions {
    PresetOptions {
        resolution,
        ..PresetOptions::default()
    }
}

#[test]
fn presets_are_all_valid_and_listed() {
    let list = list();
    assert_eq!(list.len(), 25);
    assert_eq!(list[0].id, "fig1a");
    assert_eq!(ids().count(), 25);
    assert_eq!(
        with_continuation().collect::<Vec<_>>(),
        ["fig1a", "fig1b", "fig1c", "fig1d", "fig6a", "fig6b", "fig6c", "fig6d"]
    );
    let mut total = 0;
    for info in &list {
        let p = preset(info.id, &PresetOptions::default()).unwrap();
        assert!(!info.description.is_empty());
        let title = p
            .experiment
            .run_any(Control::new(&AtomicBool::new(true)))
            .title();
        assert!(title.contains("—"), "title has parameters: {title}");
        assert!(
            title.starts_with(&format!("Fig. {}", &info.id[3..])),
            "{title}"
        );
        total += p.planned();
    }
    assert!(total > 5000 && total < 12000, "{total} runs in `paper all`");
    assert!(preset("fig12", &PresetOptions::default()).is_err());
    let p = preset("fig2b", &resolution(Some(3))).unwrap();
    assert_eq!(p.planned(), 9);
    assert!(preset("fig2b", &resolution(Some(1))).is_err());
    let continued = PresetOptions {
        continuation: true,
        ..PresetOptions::default()
    };
    let p = preset("fig6b", &continued).unwrap();
    assert_eq!((p.id, p.continuation), ("fig6b", true));
    assert_eq!(p.output_name(), "fig6b-continuation");
    let title = p
        .experiment
        .run_any(Control::new(&AtomicBool::new(true)))
        .title();
    assert!(
        title.starts_with("Fig. 6b: periodic orbits continued in Ω"),
        "{title}"
    );
    assert!(preset("fig10a", &continued).is_err());
}

#[test]
fn the_lines_of_the_list_name_each_panels_parameters() {
    let line = |id: &str| {
        list()
            .into_iter()
            .find(|info| info.id == id)
            .unwrap()
            .description
    };
    assert_eq!(
        line("fig1b"),
        "a1, a2 vs omega2 in [0.40, 0.60], omega = 1.04, f1 = 0.006, ICs A and B"
    );
    assert_eq!(
        line("fig10c"),
        "a1, a2 vs omega2 in [0.40, 0.60] off external resonance, omega = 1.1, c1 = c2 = 0.002, \
         f1 = 0.02, ICs A and B"
    );
    assert_eq!(
        line("fig2a"),
        "basins in (x(0), phi(0)), omega2 = 0.46, omega = 1.04, f1 = 0.002"
    );
    assert_eq!(
        line("fig7"),
        "time series x(t), phi(t): chaotic response, T = 20000; omega2 = 0.51, omega = 1.007, f1 = 0.02"
    );
    assert_eq!(
        line("fig9c"),
        "a2 vs c1 in [0.001, 0.05] for f1 = 0.002, 0.005, 0.01, 0.02; omega2 = 0.51, omega = 0.96, \
         c2 = 0.03, IC A"
    );
}

#[cfg(feature = "figures")]
#[test]
fn a_tiny_preset_runs_and_writes() {
    let p = preset("fig9a", &resolution(Some(2))).unwrap();
    let r = p.run(Control::default()).result;
    assert_eq!(r.completeness().planned, 8);
    assert!(r.completeness().is_complete());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fig9a.csv");
    let tables = r.tables();
    assert_eq!(tables.len(), 1);
    for table in tables {
        write_csv(&path, r.completeness(), table).unwrap();
    }
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(text.lines().count(), 9);
    assert!(text.contains(",A f1=0.02,"), "{text}");
    let png = dir.path().join("fig9a.png");
    crate::figures::write_png(&r.figure().unwrap(), &png).unwrap();
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
}
