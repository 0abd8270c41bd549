//! The config schema: the library's one table of config keys ([`diametral::keys`]),
//! re-exported for the CLI's structural validation of a parsed document (unknown keys,
//! missing keys, wrong types, see [`crate::config`]), the comments of `show-config` and the
//! generated key tables of `docs/config.md`.

pub use diametral::keys::{
    Bounds, Effect, FORCE_MODELS, IMPACT_MODELS, KEYS, KeySpec, PROFILE_KINDS, SECTIONS,
    SectionSpec, ValueKind, key, keys_of, markdown_table, section, sections_of,
};
