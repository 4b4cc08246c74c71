//! The moment law's table, `[controller.moment]`, and its validation:
//! the shape of the file is the shape of the law ([`super::moment_law`]).
//!
//! ```toml
//! [controller.moment]                  # the PI
//! kp = 160.0                           # Kmp (N m per N m)
//! ki = 4000.0                          # Kmi (N m per N m s)
//! integral_limit_n_m = 10.0            # L (N m)
//!
//! [controller.moment.admittance]       # optional: the PI with an admittance
//! rate = "fixed"                       # or "aligned"
//! gain_rad_per_n_m_s = [1.667, 0.0, 15.0]
//! rate_limit_rad_s = 1.6
//! filter_hz = 10.0
//! # under rate = "aligned" only: gain_per_s, floor_rad_s, cop_fraction
//!
//! [controller.moment.admittance.gate]  # optional: the centre-of-pressure gate
//! cop_fraction = [0.1, 0.3]
//! ```
//!
//! Where the centre-of-pressure fraction lives: the weight
//! `w = cop_weight([f0, f1])` is read by two parts of the law, the gate and
//! the aligned rate bound, and each carries its own `[f0, f1]`: the gate's
//! is `gate.cop_fraction`, the aligned bound's is `cop_fraction` beside
//! `rate = "aligned"`. The paper configuration gates a fixed-rate admittance
//! (`gate.cop_fraction`), the tuned one aligns an ungated one
//! (`cop_fraction`); a law that both gates and aligns writes both (the flat
//! keys this table replaces forced them equal). So a fraction is never
//! written where nothing reads it, and a gate cannot be written without an
//! admittance: it is a table inside it.
//!
//! serde refuses a key that does not belong to the law written
//! (`deny_unknown_fields`): `gain_per_s` under `rate = "fixed"`, a gate key
//! other than `cop_fraction`. The flat keys of `[controller]` this table
//! replaces are refused with their new place ([`moved_key`]).

use serde::{Deserialize, Serialize};

use super::moment_law::{Admittance, EdgeWeight, MomentLaw, RateBound};
use crate::params::{ParamError, check_nonneg, check_positive};

/// The moment law's gains: the scenario's `[controller.moment]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MomentParams {
    /// Moment proportional gain Kmp (N m per N m; default 160).
    #[serde(default = "default_kp")]
    pub kp: f64,
    /// Moment integral gain Kmi (N m per N m s; default 4000).
    #[serde(default = "default_ki")]
    pub ki: f64,
    /// Anti-windup: bound on each component of `Kmi int(m_err)` (N m;
    /// default 10).
    #[serde(default = "default_integral_limit")]
    pub integral_limit_n_m: f64,
    /// The moment admittance (`[controller.moment.admittance]`); omitted,
    /// the PI alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub admittance: Option<AdmittanceParams>,
}

fn default_kp() -> f64 {
    160.0
}
fn default_ki() -> f64 {
    4000.0
}
fn default_integral_limit() -> f64 {
    10.0
}
fn default_filter_hz() -> f64 {
    10.0
}
fn default_floor() -> f64 {
    0.0
}
fn default_cop_fraction() -> [f64; 2] {
    [0.5, 0.8]
}

impl Default for MomentParams {
    fn default() -> Self {
        Self {
            kp: default_kp(),
            ki: default_ki(),
            integral_limit_n_m: default_integral_limit(),
            admittance: None,
        }
    }
}

/// The centre-of-pressure gate, `[controller.moment.admittance.gate]`:
/// the admittance's rate is weighted by `w`, the PI's proportional term by
/// `1 - w`, its integral held while `w > 0` ([`super::moment_law`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GateParams {
    /// The weight's `[f0, f1]` (fractions of the pad's half-extent,
    /// 0 <= f0 < f1 <= 1; default [0.5, 0.8]).
    #[serde(default = "default_cop_fraction")]
    pub cop_fraction: [f64; 2],
}

/// The moment admittance, `[controller.moment.admittance]`, by how its rate
/// is bounded (`rate`). The two variants share the first four keys.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "rate", rename_all = "lowercase", deny_unknown_fields)]
pub enum AdmittanceParams {
    /// The fixed bound `rate_limit_rad_s` on every moment axis.
    Fixed {
        /// A_i per tool rotation axis (rad/s per N m).
        gain_rad_per_n_m_s: [f64; 3],
        /// The bound b on each component of the rate (rad/s).
        rate_limit_rad_s: f64,
        /// Cut-off f_c of the rate's low-pass (Hz; default 10).
        #[serde(default = "default_filter_hz")]
        filter_hz: f64,
        /// The centre-of-pressure gate; omitted, ungated.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        gate: Option<GateParams>,
    },
    /// The bound slowed as an edge contact nears flush:
    /// `b - w (b - clamp(k |e|, b_0, b))` ([`super::alignment`]).
    Aligned {
        /// A_i per tool rotation axis (rad/s per N m).
        gain_rad_per_n_m_s: [f64; 3],
        /// The bound b on each component of the rate (rad/s).
        rate_limit_rad_s: f64,
        /// Cut-off f_c of the rate's low-pass (Hz; default 10).
        #[serde(default = "default_filter_hz")]
        filter_hz: f64,
        /// The centre-of-pressure gate; omitted, ungated.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        gate: Option<GateParams>,
        /// The alignment gain k (1/s, > 0).
        gain_per_s: f64,
        /// The bound's floor b_0 (rad/s; default 0).
        #[serde(default = "default_floor")]
        floor_rad_s: f64,
        /// The `[f0, f1]` of the weight w that blends the aligned bound in
        /// (default [0.5, 0.8]).
        #[serde(default = "default_cop_fraction")]
        cop_fraction: [f64; 2],
    },
}

/// The keys only `rate = "aligned"` has: what switching the rate to
/// `fixed` drops (`--set controller.moment.admittance.rate=fixed`).
pub const ALIGNED_ONLY_KEYS: [&str; 3] = ["gain_per_s", "floor_rad_s", "cop_fraction"];

/// The new place of a flat `[controller]` key the moment table replaced
/// (`moment_kp` gives `controller.moment.kp`); None for any other key.
pub fn moved_key(flat: &str) -> Option<&'static str> {
    Some(match flat {
        "moment_kp" => "controller.moment.kp",
        "moment_ki" => "controller.moment.ki",
        "moment_integral_limit_n_m" => "controller.moment.integral_limit_n_m",
        "moment_admittance_rad_per_n_m_s" => "controller.moment.admittance.gain_rad_per_n_m_s",
        "moment_rate_limit_rad_s" => "controller.moment.admittance.rate_limit_rad_s",
        "moment_rate_filter_hz" => "controller.moment.admittance.filter_hz",
        "moment_admittance_cop_gate" => "controller.moment.admittance.gate (a table)",
        "moment_admittance_cop_fraction" => {
            "controller.moment.admittance.gate.cop_fraction, or controller.moment.admittance.cop_fraction with rate = \"aligned\""
        }
        "moment_rate_alignment_gain_per_s" => {
            "controller.moment.admittance.gain_per_s with rate = \"aligned\""
        }
        "moment_rate_floor_rad_s" => {
            "controller.moment.admittance.floor_rad_s with rate = \"aligned\""
        }
        _ => return None,
    })
}

/// serde's message refusing a flat moment key of `[controller]`
/// (`unknown field `moment_kp`, expected ...`) as one line naming the key's
/// new place; None for any other message.
pub fn moved_message(serde_message: &str) -> Option<String> {
    let field = serde_message
        .strip_prefix("unknown field `")?
        .split('`')
        .next()?;
    let to = moved_key(field)?;
    Some(format!(
        "`controller.{field}` moved to `{to}` (the moment law's table [controller.moment])"
    ))
}

/// Checks the `[f0, f1]` of a centre-of-pressure weight under `key`.
fn check_fraction(key: &str, [f0, f1]: [f64; 2]) -> Result<(), ParamError> {
    if f0.is_finite() && f1.is_finite() && 0.0 <= f0 && f0 < f1 && f1 <= 1.0 {
        Ok(())
    } else {
        Err(ParamError::new(
            key,
            format!("[{f0}, {f1}]"),
            "[f0, f1] with 0 <= f0 < f1 <= 1",
        ))
    }
}

impl MomentParams {
    /// Checks every gain finite and non-negative, the filter cut-off and
    /// the alignment gain positive, the fractions ordered in [0, 1]. Keys
    /// are dotted scenario keys (`controller.moment.admittance.filter_hz`).
    pub fn validate(&self) -> Result<(), ParamError> {
        for (name, g) in [
            ("kp", self.kp),
            ("ki", self.ki),
            ("integral_limit_n_m", self.integral_limit_n_m),
        ] {
            check_nonneg(&format!("controller.moment.{name}"), g)?;
        }
        let Some(a) = &self.admittance else {
            return Ok(());
        };
        let key = |name: &str| format!("controller.moment.admittance.{name}");
        let law = a.law();
        for (i, &g) in law.gain_rad_per_n_m_s.iter().enumerate() {
            check_nonneg(&key(&format!("gain_rad_per_n_m_s[{i}]")), g)?;
        }
        check_nonneg(&key("rate_limit_rad_s"), law.rate_limit_rad_s)?;
        check_positive(&key("filter_hz"), law.filter_hz)?;
        if let Some(gate) = law.gate {
            check_fraction(&key("gate.cop_fraction"), gate.cop_fraction)?;
        }
        if let RateBound::Aligned {
            gain_per_s,
            floor_rad_s,
            edge,
        } = law.rate
        {
            check_positive(&key("gain_per_s"), gain_per_s)?;
            check_nonneg(&key("floor_rad_s"), floor_rad_s)?;
            check_fraction(&key("cop_fraction"), edge.cop_fraction)?;
        }
        Ok(())
    }

    /// The law this table writes: the PI alone without an admittance.
    pub fn law(&self) -> MomentLaw {
        match &self.admittance {
            None => MomentLaw::Pi,
            Some(a) => MomentLaw::Admittance(a.law()),
        }
    }
}

impl AdmittanceParams {
    /// The admittance this table writes.
    fn law(&self) -> Admittance {
        let edge = |g: &Option<GateParams>| {
            g.map(|g| EdgeWeight {
                cop_fraction: g.cop_fraction,
            })
        };
        match *self {
            AdmittanceParams::Fixed {
                gain_rad_per_n_m_s,
                rate_limit_rad_s,
                filter_hz,
                gate,
            } => Admittance {
                gain_rad_per_n_m_s,
                rate_limit_rad_s,
                filter_hz,
                gate: edge(&gate),
                rate: RateBound::Fixed,
            },
            AdmittanceParams::Aligned {
                gain_rad_per_n_m_s,
                rate_limit_rad_s,
                filter_hz,
                gate,
                gain_per_s,
                floor_rad_s,
                cop_fraction,
            } => Admittance {
                gain_rad_per_n_m_s,
                rate_limit_rad_s,
                filter_hz,
                gate: edge(&gate),
                rate: RateBound::Aligned {
                    gain_per_s,
                    floor_rad_s,
                    edge: EdgeWeight { cop_fraction },
                },
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<MomentParams, toml::de::Error> {
        toml::from_str(text)
    }

    /// The paper configuration's table: a fixed-rate admittance gated by
    /// the centre of pressure.
    #[test]
    fn a_gated_fixed_admittance_is_the_law_it_reads() {
        let p = parse(
            "kp = 160.0\nki = 4000.0\n[admittance]\nrate = \"fixed\"\n\
             gain_rad_per_n_m_s = [1.667, 0.0, 15.0]\nrate_limit_rad_s = 1.6\n\
             [admittance.gate]\ncop_fraction = [0.1, 0.3]\n",
        )
        .unwrap();
        let edge = EdgeWeight {
            cop_fraction: [0.1, 0.3],
        };
        assert_eq!(
            p.law(),
            MomentLaw::Admittance(Admittance {
                gain_rad_per_n_m_s: [1.667, 0.0, 15.0],
                rate_limit_rad_s: 1.6,
                filter_hz: 10.0,
                gate: Some(edge),
                rate: RateBound::Fixed,
            })
        );
        assert_eq!(p.integral_limit_n_m, 10.0);
    }

    #[test]
    fn a_key_of_the_aligned_rate_is_refused_under_fixed() {
        let e = parse(
            "[admittance]\nrate = \"fixed\"\ngain_rad_per_n_m_s = [1.0, 0.0, 1.0]\n\
             rate_limit_rad_s = 1.6\ngain_per_s = 8.0\n",
        )
        .unwrap_err();
        assert!(e.message().contains("unknown field `gain_per_s`"), "{e}");
    }

    /// The keys a switch to `fixed` drops are those `aligned` has beyond
    /// `fixed`'s.
    #[test]
    fn the_aligned_only_keys_are_the_variants_difference() {
        let keys = |a: AdmittanceParams| {
            let t = toml::Table::try_from(a).unwrap();
            t.keys().cloned().collect::<std::collections::BTreeSet<_>>()
        };
        let gate = Some(GateParams {
            cop_fraction: [0.1, 0.3],
        });
        let fixed = keys(AdmittanceParams::Fixed {
            gain_rad_per_n_m_s: [1.0; 3],
            rate_limit_rad_s: 1.0,
            filter_hz: 1.0,
            gate,
        });
        let aligned = keys(AdmittanceParams::Aligned {
            gain_rad_per_n_m_s: [1.0; 3],
            rate_limit_rad_s: 1.0,
            filter_hz: 1.0,
            gate,
            gain_per_s: 1.0,
            floor_rad_s: 0.0,
            cop_fraction: [0.1, 0.3],
        });
        let only: std::collections::BTreeSet<String> =
            ALIGNED_ONLY_KEYS.iter().map(|k| k.to_string()).collect();
        assert_eq!(
            aligned
                .difference(&fixed)
                .cloned()
                .collect::<std::collections::BTreeSet<_>>(),
            only
        );
    }

    #[test]
    fn the_flat_keys_are_refused_naming_their_new_place() {
        let e = "unknown field `moment_kp`, expected one of `kp`, `ki`";
        assert_eq!(
            moved_message(e).unwrap(),
            "`controller.moment_kp` moved to `controller.moment.kp` (the moment law's table [controller.moment])"
        );
        assert_eq!(moved_message("unknown field `kpp`, expected `kp`"), None);
    }

    #[test]
    fn the_fractions_and_the_alignment_gain_are_validated_by_name() {
        let aligned = |gain_per_s, cop_fraction, gate| MomentParams {
            admittance: Some(AdmittanceParams::Aligned {
                gain_rad_per_n_m_s: [1.0, 0.0, 1.0],
                rate_limit_rad_s: 1.6,
                filter_hz: 10.0,
                gate,
                gain_per_s,
                floor_rad_s: 0.05,
                cop_fraction,
            }),
            ..MomentParams::default()
        };
        assert!(aligned(8.0, [0.1, 0.3], None).validate().is_ok());
        for (key, p) in [
            ("gain_per_s", aligned(0.0, [0.1, 0.3], None)),
            ("cop_fraction", aligned(8.0, [0.3, 0.1], None)),
            (
                "gate.cop_fraction",
                aligned(
                    8.0,
                    [0.1, 0.3],
                    Some(GateParams {
                        cop_fraction: [0.5, 1.5],
                    }),
                ),
            ),
        ] {
            assert_eq!(
                p.validate().unwrap_err().key,
                format!("controller.moment.admittance.{key}")
            );
        }
    }
}
