//! The damped chain's ledger lines in the live chain view and the replay: the pulse's peak
//! velocity against the dissipative BCA's at the pulse grain, and the dissipated energy
//! with the balance (E(0) − E − E_dis)/E(0). Empty for a conservative chain.

use super::live::LiveState;
use super::series::num;

/// Rows for `panels::readouts`, short enough for a 26-column panel (80x24).
pub fn rows(s: &LiveState) -> Vec<(&'static str, Option<String>)> {
    let mut out = Vec::new();
    if let Some(b) = s.live("bca_peak") {
        let v = s.live("max_velocity");
        let text = match v {
            Some(v) if b > 0.0 => format!("{}/{} {:+.0}%", num(v), num(b), 100.0 * (b - v) / v),
            Some(v) => format!("{} / {}", num(v), num(b)),
            None => format!("— / {}", num(b)),
        };
        out.push(("v pk/BCA", Some(text)));
    }
    if let Some(d) = s.live("e_dis") {
        let bal = s.live("balance").map_or("—".into(), |b| format!("{b:.0e}"));
        out.push(("E_dis bal", Some(format!("{} {bal}", num(d)))));
    }
    out
}
