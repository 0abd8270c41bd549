//! The config schema: every section and key of the TOML config with its type, whether it is
//! required, its meaning, unit, default and allowed range.
//!
//! One table serves three purposes: the structural validation of a parsed document (unknown
//! keys, missing keys, wrong types, see [`crate::config`]), the comments of `show-config`, and
//! the test that `docs/config.md` documents every key.

/// The type of a config value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ValueKind {
    /// A float; TOML integers are accepted and converted.
    Float,
    /// An integer that must fit in `u32`.
    Integer,
    /// A string from a fixed list.
    Choice(&'static [&'static str]),
    /// An array of floats (TOML integers accepted), of a length given in the key's range.
    FloatList,
}

/// One key of the config.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KeySpec {
    /// Dotted path, e.g. `robot.leg_length_m`.
    pub path: &'static str,
    /// Value type.
    pub kind: ValueKind,
    /// Whether the key must be present (within its profile kinds, for profile keys).
    pub required: bool,
    /// For keys of `[gait.profile]` other than `kind`: the profile kinds that have this key.
    /// Empty for every other key.
    pub profile_kinds: &'static [&'static str],
    /// What the key means.
    pub meaning: &'static str,
    /// SI unit, or `-` for dimensionless values.
    pub unit: &'static str,
    /// The default in words (`required` for required keys).
    pub default: &'static str,
    /// The allowed values in words.
    pub range: &'static str,
}

impl KeySpec {
    /// The section path (`robot`, `gait`, `gait.profile`, `simulation`).
    pub fn section(&self) -> &'static str {
        self.path.rsplit_once('.').map_or("", |(s, _)| s)
    }

    /// The key's own name, the last path segment.
    pub fn name(&self) -> &'static str {
        self.path.rsplit_once('.').map_or(self.path, |(_, k)| k)
    }

    /// Whether the key belongs to a profile of kind `kind` (always true for other keys).
    pub fn applies_to_profile(&self, kind: &str) -> bool {
        self.profile_kinds.is_empty() || self.profile_kinds.contains(&kind)
    }
}

/// One table of the config.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SectionSpec {
    /// Dotted path of the table.
    pub path: &'static str,
    /// Whether the table must be present.
    pub required: bool,
    /// What the table holds.
    pub meaning: &'static str,
}

/// Profile kinds, as the library's `Profile` tags them.
pub const PROFILE_KINDS: &[&str] = &["constant_rate", "constant_acceleration", "smooth", "spline"];

/// Force models, as the library's `ForceModel` names them.
pub const FORCE_MODELS: &[&str] = &["particle", "min_norm", "min_friction"];

/// Impact models, as the library's `ImpactModel` names them.
pub const IMPACT_MODELS: &[&str] = &["paper", "rigid_body"];

/// Every table, in document order.
pub const SECTIONS: &[SectionSpec] = &[
    SectionSpec {
        path: "robot",
        required: true,
        meaning: "The robot: a circular core with N equispaced diametral legs (2N leg ends, 180/N deg apart).",
    },
    SectionSpec {
        path: "gait",
        required: true,
        meaning: "The gait: the start pose of Phase I, the rear-leg actuation and the impact model.",
    },
    SectionSpec {
        path: "gait.profile",
        required: true,
        meaning: "Phase I actuation r1(t) of the rear leg; `kind` selects the profile and its keys.",
    },
    SectionSpec {
        path: "simulation",
        required: false,
        meaning: "Run parameters (the whole table is optional).",
    },
    SectionSpec {
        path: "forces",
        required: false,
        meaning: "Force analysis: the model that resolves the Phase I contact forces and decides the force checks, and optional actuator limits.",
    },
];

/// Every key, grouped by section in document order.
pub const KEYS: &[KeySpec] = &[
    // [robot]
    KeySpec {
        path: "robot.core_radius_m",
        kind: ValueKind::Float,
        required: true,
        profile_kinds: &[],
        meaning: "Core radius r",
        unit: "m",
        default: "required",
        range: "> 0, finite",
    },
    KeySpec {
        path: "robot.legs",
        kind: ValueKind::Integer,
        required: true,
        profile_kinds: &[],
        meaning: "Number N of diametral legs; leg k carries ends k and k+N",
        unit: "-",
        default: "required",
        range: "integer in 2..=1000",
    },
    KeySpec {
        path: "robot.leg_length_m",
        kind: ValueKind::Float,
        required: true,
        profile_kinds: &[],
        meaning: "Total length L of each leg; the two ends of a leg protrude L - 2r in total",
        unit: "m",
        default: "required",
        range: ">= 2 * robot.core_radius_m, finite",
    },
    KeySpec {
        path: "robot.core_mass_kg",
        kind: ValueKind::Float,
        required: true,
        profile_kinds: &[],
        meaning: "Core mass M_d",
        unit: "kg",
        default: "required",
        range: "> 0, finite",
    },
    KeySpec {
        path: "robot.core_inertia_kgm2",
        kind: ValueKind::Float,
        required: false,
        profile_kinds: &[],
        meaning: "Core moment of inertia I_c about its centre C",
        unit: "kg m^2",
        default: "absent: 1/2 M_d r^2 (uniform disc)",
        range: ">= 0, finite",
    },
    KeySpec {
        path: "robot.gravity_mps2",
        kind: ValueKind::Float,
        required: false,
        profile_kinds: &[],
        meaning: "Gravitational acceleration g",
        unit: "m/s^2",
        default: "9.81",
        range: "> 0, finite",
    },
    KeySpec {
        path: "robot.min_protrusion_m",
        kind: ValueKind::Float,
        required: false,
        profile_kinds: &[],
        meaning: "Least protrusion any leg end must keep beyond the core surface",
        unit: "m",
        default: "0",
        range: ">= 0 and <= (L - 2r) / 2",
    },
    KeySpec {
        path: "robot.friction_coefficient",
        kind: ValueKind::Float,
        required: false,
        profile_kinds: &[],
        meaning: "Available Coulomb friction coefficient at the ground contacts (reserved for the force checks; not used by the current simulation)",
        unit: "-",
        default: "0.8",
        range: ">= 0, finite",
    },
    KeySpec {
        path: "robot.leg_mass_kg",
        kind: ValueKind::Float,
        required: false,
        profile_kinds: &[],
        meaning: "Mass M_r of each leg, a uniform rod (recorded; the current simulation treats legs as massless, as the paper's simulations do)",
        unit: "kg",
        default: "0",
        range: ">= 0, finite",
    },
    // [gait]
    KeySpec {
        path: "gait.theta0_deg",
        kind: ValueKind::Float,
        required: true,
        profile_kinds: &[],
        meaning: "theta0: angle between the rear leg and the ground at the start of Phase I",
        unit: "deg",
        default: "required",
        range: "(90 - 90/N, 90]",
    },
    KeySpec {
        path: "gait.r10_m",
        kind: ValueKind::Float,
        required: true,
        profile_kinds: &[],
        meaning: "r_{1,0}: protrusion of the rear leg end at the start of Phase I (also the pivot protrusion in Phase II)",
        unit: "m",
        default: "required",
        range: ">= 0, finite",
    },
    KeySpec {
        path: "gait.impact_model",
        kind: ValueKind::Choice(IMPACT_MODELS),
        required: false,
        profile_kinds: &[],
        meaning: "Impact model of the braking and touchdown transitions: `paper` scales the centre's speed by cos(theta0 + 180/N - 90) (Eq. 4); `rigid_body` is the plastic impact of the core with its inertia I_c",
        unit: "-",
        default: "\"paper\"",
        range: "\"paper\" or \"rigid_body\"",
    },
    // [gait.profile]
    KeySpec {
        path: "gait.profile.kind",
        kind: ValueKind::Choice(PROFILE_KINDS),
        required: true,
        profile_kinds: &[],
        meaning: "Profile kind: `constant_rate` (r1-dot constant, the paper's), `constant_acceleration` (r1-ddot constant), `smooth` (rate blended from start to end with zero r1-ddot at both ends of the blend) or `spline` (rate through K knots equispaced in Phase I time, a monotone cubic: PCHIP)",
        unit: "-",
        default: "required",
        range: "\"constant_rate\", \"constant_acceleration\", \"smooth\" or \"spline\"",
    },
    KeySpec {
        path: "gait.profile.rate_mps",
        kind: ValueKind::Float,
        required: true,
        profile_kinds: &["constant_rate"],
        meaning: "Constant extension rate r1-dot of the rear leg",
        unit: "m/s",
        default: "required for kind = \"constant_rate\" (the paper uses 0.25)",
        range: "> 0, finite",
    },
    KeySpec {
        path: "gait.profile.start_rate_mps",
        kind: ValueKind::Float,
        required: true,
        profile_kinds: &["constant_acceleration", "smooth"],
        meaning: "Extension rate r1-dot at the start of Phase I",
        unit: "m/s",
        default: "required for kind = \"constant_acceleration\" or \"smooth\"",
        range: ">= 0, finite",
    },
    KeySpec {
        path: "gait.profile.acceleration_mps2",
        kind: ValueKind::Float,
        required: true,
        profile_kinds: &["constant_acceleration"],
        meaning: "Constant extension acceleration r1-ddot",
        unit: "m/s^2",
        default: "required for kind = \"constant_acceleration\"",
        range: "finite; may be negative only if the rate stays >= 0 until r1 reaches the end of Phase I",
    },
    KeySpec {
        path: "gait.profile.end_rate_mps",
        kind: ValueKind::Float,
        required: true,
        profile_kinds: &["smooth"],
        meaning: "Extension rate at the end of the blend (kept after it)",
        unit: "m/s",
        default: "required for kind = \"smooth\"",
        range: ">= 0, finite; > 0 unless the blend (with no duration_s) ends exactly with Phase I from a start rate > 0",
    },
    KeySpec {
        path: "gait.profile.duration_s",
        kind: ValueKind::Float,
        required: false,
        profile_kinds: &["smooth"],
        meaning: "Blend duration T",
        unit: "s",
        default: "absent: solved so the blend ends exactly when Phase I ends",
        range: "> 0, finite",
    },
    KeySpec {
        path: "gait.profile.rates_mps",
        kind: ValueKind::FloatList,
        required: true,
        profile_kinds: &["spline"],
        meaning: "Knot rates of r1-dot at t = i T / (K - 1), i = 0..K-1, over the Phase I duration T; between knots a monotone cubic (PCHIP), so the rate stays between neighbouring knots and r1, r1-dot, r1-ddot are continuous; T = travel / mean rate (closed form); equal knots are exactly constant_rate",
        unit: "m/s",
        default: "required for kind = \"spline\"",
        range: "1 to 12 numbers, each > 0 and finite",
    },
    // [simulation]
    KeySpec {
        path: "simulation.cycles",
        kind: ValueKind::Integer,
        required: false,
        profile_kinds: &[],
        meaning: "Number K of gait cycles (Phase I + Phase II each); `--cycles` overrides it",
        unit: "-",
        default: "3",
        range: "integer in 1..=10000",
    },
    KeySpec {
        path: "simulation.sample_rate_hz",
        kind: ValueKind::Float,
        required: false,
        profile_kinds: &[],
        meaning: "Output sample rate of trajectory.csv and legs.csv; 0 writes only the event instants",
        unit: "Hz",
        default: "1000",
        range: ">= 0 and <= 1e6",
    },
    KeySpec {
        path: "simulation.check_points_per_mode",
        kind: ValueKind::Integer,
        required: false,
        profile_kinds: &[],
        meaning: "Interior instants per mode at which the clearance checks are evaluated (independent of the sample rate)",
        unit: "-",
        default: "64",
        range: "integer in 8..=100000",
    },
    // [forces]
    KeySpec {
        path: "forces.model",
        kind: ValueKind::Choice(FORCE_MODELS),
        required: false,
        profile_kinds: &[],
        meaning: "Force model deciding the force checks: `particle` (the paper's: core as a particle, legs carry only axial force), `min_norm` (rigid core with I_c, minimum-norm bearing forces: the pseudo-inverse), `min_friction` (rigid core, least largest friction ratio); the summary also reports what the other two need",
        unit: "-",
        default: "\"min_norm\"",
        range: "\"particle\", \"min_norm\" or \"min_friction\"",
    },
    KeySpec {
        path: "forces.max_actuator_force_n",
        kind: ValueKind::Float,
        required: false,
        profile_kinds: &[],
        meaning: "Largest |F_m| any leg actuator may exert; sets the `actuator_force_limit` check",
        unit: "N",
        default: "absent: no limit (the check is skipped)",
        range: "> 0, finite",
    },
    KeySpec {
        path: "forces.max_actuator_speed_mps",
        kind: ValueKind::Float,
        required: false,
        profile_kinds: &[],
        meaning: "Largest |extension rate| any leg actuator may move at; sets the `actuator_speed_limit` check",
        unit: "m/s",
        default: "absent: no limit (the check is skipped)",
        range: "> 0, finite",
    },
];

/// The spec of the key at `path`, if it is a key (not a table).
pub fn key(path: &str) -> Option<&'static KeySpec> {
    KEYS.iter().find(|k| k.path == path)
}

/// The spec of the table at `path`, if it is a table.
pub fn section(path: &str) -> Option<&'static SectionSpec> {
    SECTIONS.iter().find(|s| s.path == path)
}

/// The keys of the table at `section`, in document order.
pub fn keys_of(section: &str) -> impl Iterator<Item = &'static KeySpec> + '_ {
    KEYS.iter().filter(move |k| k.section() == section)
}

/// The direct sub-tables of the table at `parent` (`""` for the document root).
pub fn sections_of(parent: &str) -> impl Iterator<Item = &'static SectionSpec> + '_ {
    SECTIONS
        .iter()
        .filter(move |s| s.path.rsplit_once('.').map_or("", |(p, _)| p) == parent)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_lives_in_a_known_section() {
        for k in KEYS {
            assert!(section(k.section()).is_some(), "{} has no section", k.path);
            assert!(!k.meaning.is_empty() && !k.unit.is_empty() && !k.range.is_empty());
        }
    }

    #[test]
    fn profile_kind_lists_name_real_kinds() {
        for k in KEYS {
            for kind in k.profile_kinds {
                assert!(PROFILE_KINDS.contains(kind), "{}: {kind}", k.path);
            }
            assert_eq!(
                k.profile_kinds.is_empty(),
                k.section() != "gait.profile" || k.name() == "kind",
                "{}",
                k.path
            );
        }
    }

    #[test]
    fn sections_nest() {
        let root: Vec<_> = sections_of("").map(|s| s.path).collect();
        assert_eq!(root, ["robot", "gait", "simulation", "forces"]);
        let gait: Vec<_> = sections_of("gait").map(|s| s.path).collect();
        assert_eq!(gait, ["gait.profile"]);
    }
}
