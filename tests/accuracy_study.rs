//! The work-precision study on tiny scenes: the table's shape (every method, the BCA as its
//! own point, the JSON keys the issue names), a monotone error ladder for Verlet (whose
//! textbook order 2 survives the contact kinks), and a reference converged far below the
//! ladder's errors.

use grainline::study::{accuracy, accuracy_gas};

fn tiny_chain() -> Vec<String> {
    vec!["chain.grains=30".into(), "run.t_end=30".into()]
}

#[test]
fn chain_study_has_the_issue_shape_and_converges() {
    let study = accuracy::chain("chain", &tiny_chain(), true, &|_, _, _| {}).expect("study runs");
    let methods: Vec<&str> = study.rows.iter().map(|r| r.method.as_str()).collect();
    for m in [
        "gear6 α0=3/20",
        "gear6 α0=3/16",
        "gear6 + impact steps",
        "verlet",
        "verlet + impact steps",
        "rk4",
        "dop853",
        "bca",
        "prediction",
    ] {
        assert!(methods.contains(&m), "no {m} rows in {methods:?}");
    }
    // Fixed-step rows carry dt, adaptive rows a tolerance, the BCA neither.
    for r in &study.rows {
        match r.method.as_str() {
            "dop853" => assert!(r.dt.is_none() && r.tolerance.is_some()),
            "bca" | "prediction" => {
                assert!(r.dt.is_none() && r.tolerance.is_none() && r.steps == 0)
            }
            _ => assert!(r.dt.is_some() && r.tolerance.is_none()),
        }
        assert!(r.error.is_finite() && r.wall_s > 0.0, "{r:?}");
        assert!(r.unstable.is_none(), "{r:?}");
    }
    // The exact-wave prediction is a point of its own, closer to the simulation than the BCA.
    let err = |m: &str| study.rows.iter().find(|r| r.method == m).unwrap().error;
    assert!(err("prediction") < err("bca") / 10.0, "{study:?}");
    let json = serde_json::to_value(&study).unwrap();
    let row = &json["rows"][0];
    for k in [
        "method",
        "dt",
        "tolerance",
        "error",
        "energy_drift",
        "max_energy_drift",
        "wall_s",
        "grain_steps_per_s",
    ] {
        assert!(row.get(k).is_some(), "row has no {k}: {row}");
    }
    assert!(json["reference"]["value"].is_f64());
    assert!(json["orders"].is_array());

    // Reference convergence: its own change between its two steps is far below every
    // fixed-step row's error, and the speed is the BCA's within the sonic-vacuum 2.5 %.
    let r = &study.reference;
    assert!(
        r.self_error < 1e-10,
        "reference self-error {}",
        r.self_error
    );
    let bca = study.rows.iter().find(|r| r.method == "bca").unwrap();
    assert!(
        bca.error > 0.01 && bca.error < 0.035,
        "bca error {}",
        bca.error
    );

    // Verlet: error falls monotonically with dt, at order 2 (±0.2).
    let verlet: Vec<_> = study.rows.iter().filter(|r| r.method == "verlet").collect();
    assert_eq!(verlet.len(), 3);
    for w in verlet.windows(2) {
        assert!(w[0].dt > w[1].dt && w[0].error > w[1].error, "{w:?}");
        assert!(w[1].error > 10.0 * r.self_error);
    }
    let order = study.orders.iter().find(|o| o.method == "verlet").unwrap();
    assert!(
        (order.order - 2.0).abs() < 0.2,
        "verlet order {}",
        order.order
    );
    assert_eq!(order.textbook, Some(2.0));
}

#[test]
fn gas_study_rows_carry_balance_and_temperature() {
    let sets = vec![
        "gas.grains=20".into(),
        "gas.length=20".into(),
        "run.t_end=50".into(),
    ];
    let study = accuracy_gas::gas("gas-soft-m", &sets, true, &|_, _, _| {}).expect("study runs");
    assert_eq!(study.rows[0].method, "event");
    assert!(study.rows.len() >= 3);
    for r in &study.rows {
        assert!(r.error_stderr.is_some_and(|s| s.is_finite()), "{r:?}");
        assert!(r.balance_error.is_some_and(|b| b < 1e-10), "{r:?}");
        assert!(r.temperature_error.is_some_and(f64::is_finite), "{r:?}");
    }
    assert!(
        study.rows[1..]
            .iter()
            .all(|r| r.method == "soft" && r.dt.is_some())
    );
}
