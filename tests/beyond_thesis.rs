//! `grainline reproduce`'s "beyond the thesis" group at the quick scale: three verdicts
//! computed from runs, their files written, and the two physics claims that must hold
//! (two waves only at intermediate damping; the energy balance closing to 1e-9 for RK4,
//! Gear6 and DOP853) holding; the report puts them in their own section.

use grainline::study::thesis::{Scale, Status, beyond, beyond_report};

#[test]
fn beyond_the_thesis_verdicts_come_from_the_runs() {
    let dir = std::env::temp_dir().join(format!("grainline-beyond-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let v = beyond::run_all(&Scale::quick(), &dir).expect("runs");
    assert_eq!(v.len(), 3);
    for x in &v {
        eprintln!("{}: {} — {}", x.figure, x.status.as_str(), x.measured);
        assert!(!x.files.is_empty());
        for f in &x.files {
            assert!(dir.join(f).exists(), "{f}");
        }
    }
    assert_eq!(v[1].status, Status::Reproduced, "{}", v[1].measured);
    assert_eq!(v[2].status, Status::Reproduced, "{}", v[2].measured);
    // Weak damping: the BCA's arrival holds; strong: it does not (so not all-or-nothing).
    assert_eq!(v[0].status, Status::Partly, "{}", v[0].measured);
    let mut s = String::new();
    beyond_report::section(&mut s, &v.iter().collect::<Vec<_>>());
    assert!(s.contains("## Beyond the thesis") && s.contains("Beyond 3"));
    let _ = std::fs::remove_dir_all(&dir);
}
