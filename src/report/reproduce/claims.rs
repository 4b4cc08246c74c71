//! The paper's claim, judged case by case: does dynamic
//! impedance beat fixed impedance (Table 5), no impedance, and a fixed
//! impedance matched to it? Each claim is judged on the late-window
//! (`metrics.late_window_s`, 0.5-0.8 s) Fy max error, and "beats" means at
//! least 20 % smaller ([`BEATS_RATIO`]).

use serde::{Deserialize, Serialize};

use crate::control::impedance::ImpedanceMode;

use super::RunRecord;
use super::cases::{Config, PAPER_CASES};
use super::measure::{Statistic, find, stat};

/// "Beats": dynamic's late Fy max error is at most this fraction of the other's.
pub const BEATS_RATIO: f64 = 0.8;

/// The modes dynamic impedance is compared with, and the claim's words.
const AGAINST: [(ImpedanceMode, &str); 3] = [
    (ImpedanceMode::Fixed, "dynamic beats fixed (Table 5)"),
    (ImpedanceMode::None, "dynamic beats none"),
    (ImpedanceMode::Matched, "dynamic beats matched"),
];

/// The numbers a claim is judged on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClaimNumbers {
    /// Late-window Fy max error with dynamic impedance (% of target; null
    /// when the run failed).
    pub dynamic_pct: Option<f64>,
    /// The same with the other mode.
    pub other_pct: Option<f64>,
    /// `dynamic_pct / other_pct`.
    pub ratio: Option<f64>,
}

/// One claim for one case in one configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    /// The case (scenario file stem).
    pub case: String,
    /// The configuration.
    pub config: Config,
    /// The claim in words.
    pub claim: String,
    /// Whether it holds (false when either run failed).
    pub holds: bool,
    /// What it was judged on.
    pub numbers: ClaimNumbers,
}

/// Every claim for every case of both configurations that ran, in
/// configuration, case, claim order.
pub(super) fn claims(runs: &[RunRecord]) -> Vec<Claim> {
    let late = |key: &str, mode| {
        find(runs, key, mode, false)
            .and_then(RunRecord::summary)
            .and_then(|s| stat(s, "Fy", Statistic::MaxLatePct))
    };
    let mut out = Vec::new();
    for config in Config::ALL {
        for case in &PAPER_CASES {
            let key = config.key(case.stem);
            if !runs.iter().any(|r| r.case == key) {
                continue;
            }
            let dynamic = late(&key, ImpedanceMode::Dynamic);
            for (mode, claim) in AGAINST {
                let other = late(&key, mode);
                let ratio = dynamic.zip(other).map(|(d, o)| d / o);
                out.push(Claim {
                    case: case.stem.into(),
                    config,
                    claim: claim.into(),
                    holds: ratio.is_some_and(|r| r <= BEATS_RATIO),
                    numbers: ClaimNumbers {
                        dynamic_pct: dynamic,
                        other_pct: other,
                        ratio,
                    },
                });
            }
        }
    }
    out
}
