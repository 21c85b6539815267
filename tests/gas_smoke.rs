mod gas_support;
use gas_support::*;
use grainline::physics::gas::GasSim;

#[test]
fn smoke() {
    let g = gas(1000, 1000.0, Some((M, 1e-4)), Some((3.0, 6.0)));
    let mut s = GasSim::new(&g, &observe(), 1, Some(2000.0));
    let t = std::time::Instant::now();
    s.run_until(Some(2000.0), None);
    let el = t.elapsed().as_secs_f64();
    let sm = s.summary();
    eprintln!(
        "coll {} in {el:.3}s = {:.3e}/s; bal {:e}; q_hot {} q_cold {} T {:?} warm {} win {}",
        sm.collisions,
        sm.collisions as f64 / el,
        sm.balance_error,
        sm.q_hot,
        sm.q_cold,
        sm.temperature_profile,
        sm.warmup,
        sm.window
    );
}
