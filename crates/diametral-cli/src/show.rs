//! `show-config`: a config rendered as complete, commented TOML that parses back to the
//! same config. Every key gets a comment with its meaning, unit, default and range (taken
//! from [`crate::schema`]).

use std::fmt::Write as _;

use crate::config::{Config, Source};
use crate::presets::{self, INERTIA_NOTE, PAPER_CORE_INERTIA_KGM2};
use crate::schema::{self, KeySpec};

/// Renders `config` (from `source`) as commented TOML.
pub fn render(config: &Config, source: &Source) -> String {
    let table = toml::Table::try_from(config).expect("a config serializes to TOML");
    let mut out = String::new();
    let _ = writeln!(out, "# diametral config: {source}");
    if let Source::Preset(name) = source {
        if let Ok(p) = presets::find(name) {
            let _ = writeln!(out, "# {}", p.description);
        }
    }
    let _ = writeln!(
        out,
        "# Written by diametral {} (`diametral show-config`); `diametral simulate FILE` runs it.",
        env!("CARGO_PKG_VERSION")
    );
    out.push_str(
        "# SI units; angles in degrees (keys ending in _deg). Unknown keys are errors.\n\
         # Each key: meaning [unit], then its default (or Required) and allowed range.\n",
    );
    let profile_kind = table
        .get("gait")
        .and_then(|g| g.get("profile"))
        .and_then(|p| p.get("kind"))
        .and_then(toml::Value::as_str)
        .unwrap_or_default()
        .to_string();
    for section in schema::SECTIONS {
        let _ = writeln!(out, "\n# {}", section.meaning);
        let _ = writeln!(out, "[{}]", section.path);
        for spec in schema::keys_of(section.path) {
            if !spec.applies_to_profile(&profile_kind) {
                continue;
            }
            let value = lookup(&table, spec.path);
            out.push('\n');
            comment(&mut out, spec, value, config);
            match value {
                Some(v) => {
                    let _ = writeln!(out, "{} = {}", spec.name(), v);
                }
                None => {
                    let _ = writeln!(out, "# {} = ...  (left out: {})", spec.name(), spec.default);
                }
            }
        }
    }
    out
}

fn comment(out: &mut String, spec: &KeySpec, value: Option<&toml::Value>, config: &Config) {
    let default = if spec.default == "required" {
        "Required.".to_string()
    } else {
        format!("Default: {}.", spec.default)
    };
    let mut text = format!(
        "{} [{}]. {default} Range: {}.",
        spec.meaning,
        spec.unit,
        spec.range()
    );
    if spec.path == "robot.core_inertia_kgm2" {
        match value.and_then(toml::Value::as_float) {
            Some(v) if v == PAPER_CORE_INERTIA_KGM2 => {
                let _ = write!(text, " Note: {INERTIA_NOTE}.");
            }
            Some(_) => {}
            None => {
                let _ = write!(
                    text,
                    " Here that is {} kg m^2.",
                    config.robot.core_inertia()
                );
            }
        }
    }
    if spec.path == "gait.theta0_deg" {
        let (lo, hi) = diametral::theta0_range_deg(config.robot.legs);
        let _ = write!(text, " Here N = {}: ({lo}, {hi}).", config.robot.legs);
    }
    for line in wrap(&text, 92) {
        let _ = writeln!(out, "# {line}");
    }
}

fn lookup<'a>(table: &'a toml::Table, path: &str) -> Option<&'a toml::Value> {
    let mut parts = path.split('.');
    let mut v = table.get(parts.next()?)?;
    for p in parts {
        v = v.as_table()?.get(p)?;
    }
    Some(v)
}

/// Greedy word wrap to lines of at most `width` characters (longer words stay whole).
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.len() + 1 + word.len() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::parse_str;
    use crate::presets::PRESETS;

    #[test]
    fn every_preset_round_trips() {
        for p in PRESETS {
            let source = Source::Preset(p.name.to_string());
            let text = render(&p.config(), &source);
            let back = parse_str(&text, &Source::File("shown.toml".into()))
                .unwrap_or_else(|e| panic!("{}: {e}\n{text}", p.name));
            assert_eq!(back, p.config(), "{}", p.name);
        }
    }

    #[test]
    fn every_applicable_key_is_written_with_a_comment() {
        let p = presets::find("paper-sim1").unwrap();
        let text = render(&p.config(), &Source::Preset(p.name.into()));
        for spec in schema::KEYS
            .iter()
            .filter(|k| k.applies_to_profile("constant_rate"))
        {
            // A key the config leaves out is written commented out.
            let line = format!("\n{} = ", spec.name());
            let absent = format!("\n# {} = ", spec.name());
            let at = text
                .find(&line)
                .or_else(|| {
                    spec.default
                        .starts_with("absent")
                        .then(|| text.find(&absent))
                        .flatten()
                })
                .unwrap_or_else(|| panic!("{} missing:\n{text}", spec.path));
            let before = &text[..at];
            let last_comment = before.lines().last().unwrap();
            assert!(last_comment.starts_with("# "), "{}", spec.path);
        }
        assert!(text.contains("0.0562"));
        assert!(text.contains("1/2 M_d r^2"));
        assert!(!text.contains("acceleration_mps2 ="));
    }

    #[test]
    fn absent_optionals_round_trip_and_smooth_profiles_show() {
        let mut c = presets::find("paper-sim1").unwrap().config();
        c.robot.core_inertia_kgm2 = None;
        c.gait.profile = diametral::Profile::Smooth {
            start_rate_mps: 0.1,
            end_rate_mps: 0.4,
            duration_s: None,
        };
        let text = render(&c, &Source::File("x.toml".into()));
        assert!(text.contains("# core_inertia_kgm2 = ..."), "{text}");
        assert!(text.contains("# duration_s = ..."), "{text}");
        let back = parse_str(&text, &Source::File("x.toml".into())).unwrap();
        assert_eq!(back, c);
    }

    #[test]
    fn wrap_respects_width() {
        let lines = wrap("aaa bbb ccc ddd", 7);
        assert_eq!(lines, ["aaa bbb", "ccc ddd"]);
    }
}
