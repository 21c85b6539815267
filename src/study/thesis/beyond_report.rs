//! REPORT.md's "beyond the thesis" section: the damped-chain verdicts (`beyond`) in a table
//! of their own, with the regime where the dissipative BCA holds.

use super::common::Verdict;
use std::fmt::Write as _;

/// Where the dissipative BCA is within 5 % of the simulation, from the table printed by
/// `scripts/diss_bca_table.py` (N = 100, sonic vacuum, RK4 dt 5e-4; γ = 1e-4..1e-1,
/// B̃ = 1e-5 and 4, both models). Also in the README.
pub const BCA_REGIME: &str = "Arrival time at grain 80: within 5 % for γ ≤ 1e-3 (both \
    models, B̃ = 1e-5 and 4: 0.1-2.3 %) and for Kuwabara-Kono at γ = 1e-2 (4.9 %, 3.6 %); \
    viscous γ = 1e-2 is 9 % off, and at γ = 1e-1 the approximation breaks (Kuwabara-Kono \
    30 %, viscous ~9x: its pulse stalls). Peak velocity of grain 40: never within 5 % - the \
    BCA carries the whole pulse on one grain, so at weak damping its peak is 21 % (B̃ = 4) to \
    46 % (B̃ = 1e-5) above the solitary wave's; the closest cells (viscous γ = 1e-2: 5.4 %, \
    8.2 %) are where its overestimated decay cancels that.";

pub fn section(s: &mut String, verdicts: &[&Verdict]) {
    if verdicts.is_empty() {
        return;
    }
    let _ = writeln!(s, "\n## Beyond the thesis: damped chains\n");
    let _ = writeln!(
        s,
        "The thesis' §4 names the next step: a binary collision approximation for chains whose \
         contacts dissipate. Contacts here carry f = max(0, F(d) + γ g(d) ḋ) (viscous g = 1, \
         Kuwabara-Kono g = d^(1/2); PHYSICS.md §3); the dissipative BCA chains two-body damped \
         collisions (`grainline bca --dissipation MODEL --gamma G`).\n\n\
         Where the dissipative BCA holds: {BCA_REGIME}\n"
    );
    let _ = writeln!(s, "| Claim | Expected | Measured here | Verdict |");
    let _ = writeln!(s, "|---|---|---|---|");
    for v in verdicts {
        let _ = writeln!(
            s,
            "| {} | {} | {} | **{}** |",
            v.figure.replace('|', "\\|"),
            v.claim.replace('|', "\\|"),
            v.measured.replace('|', "\\|").replace('\n', " "),
            v.status.as_str()
        );
    }
}
