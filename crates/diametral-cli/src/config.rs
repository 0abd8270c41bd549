//! The TOML config: parsing with precise errors, defaults, and conversion to the library's
//! [`Model`] and [`SimulationParams`].
//!
//! Loading a file runs three stages, each reporting the first problem as one
//! [`InputError`] with the dotted path of the field and, where it is in the file, its line
//! and column:
//!
//! 1. TOML syntax (the `toml` crate's parser);
//! 2. structure against [`crate::schema`]: unknown keys, missing required keys, wrong value
//!    types, integers out of range, and profile keys that the chosen `kind` does not have;
//! 3. semantics, by the library itself ([`Config::validate`]: every key against the bounds
//!    of the key table, then the model's rules relating keys), whose [`ParamError`] already
//!    names the field, its value and the allowed range.

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

use clap::Args;
use diametral::forces::ForceConfig;
use diametral::{Model, ParamError, SimulationParams};
use toml::de::{DeTable, DeValue};

use crate::error::InputError;
use crate::presets;
use crate::schema::{self, KeySpec, ValueKind};

/// A complete, effective config: the library's [`diametral::keys::Config`] (robot, gait,
/// run parameters, forces), every default filled in.
pub use diametral::keys::Config;

/// Where the config comes from: a file or a preset, at most one; with neither, every
/// command uses the `paper-sim1` preset.
#[derive(Debug, Args)]
pub struct ConfigSource {
    /// TOML config file (see docs/config.md); with neither CONFIG nor --preset, the
    /// `paper-sim1` preset.
    #[arg(value_name = "CONFIG", conflicts_with = "preset")]
    pub config: Option<PathBuf>,
    /// Use the built-in preset NAME instead of a file (see `diametral presets`).
    #[arg(long, value_name = "NAME")]
    pub preset: Option<String>,
}

/// Where a config came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Source {
    /// A built-in preset, by name.
    Preset(String),
    /// A TOML file, by the path given on the command line.
    File(PathBuf),
}

impl fmt::Display for Source {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Source::Preset(name) => write!(f, "preset `{name}`"),
            Source::File(path) => write!(f, "config `{}`", path.display()),
        }
    }
}

/// A config with its source, ready to validate.
#[derive(Debug, Clone)]
pub struct LoadedConfig {
    /// Where it came from.
    pub source: Source,
    /// The effective config.
    pub config: Config,
    /// The file's text, kept to locate fields in error messages.
    text: Option<String>,
    /// Fields set from the command line, with the flag that set them.
    overrides: Vec<(&'static str, &'static str)>,
}

/// The validated form of a config: what the library runs.
#[derive(Debug, Clone)]
pub struct Validated {
    /// The static model (robot, gait, geometry).
    pub model: Model,
    /// Run parameters.
    pub params: SimulationParams,
    /// Force analysis settings.
    pub forces: ForceConfig,
}

impl LoadedConfig {
    /// Wraps a config that did not come from text (a preset).
    pub fn from_config(source: Source, config: Config) -> Self {
        Self {
            source,
            config,
            text: None,
            overrides: Vec::new(),
        }
    }

    /// Overrides `forces.model`, as `--forces` does.
    pub fn override_force_model(&mut self, model: diametral::forces::ForceModel) {
        self.config.forces.model = model;
        self.overrides.push(("forces.model", "--forces"));
    }

    /// Overrides `simulation.cycles`, as `--cycles` does.
    pub fn override_cycles(&mut self, cycles: u32) {
        self.config.simulation.cycles = cycles;
        self.overrides.push(("simulation.cycles", "--cycles"));
    }

    /// Validates the config with the library: builds the model and checks the run
    /// parameters. Every failure is an [`InputError`] naming the field.
    pub fn validate(&self) -> Result<Validated, InputError> {
        let c = &self.config;
        let model = c.validate().map_err(|e| self.param_error(&e))?;
        Ok(Validated {
            model,
            params: c.simulation.clone(),
            forces: c.forces.clone(),
        })
    }

    /// Turns a library parameter error into a located input error.
    fn param_error(&self, e: &ParamError) -> InputError {
        if let Some((_, flag)) = self.overrides.iter().find(|(f, _)| *f == e.field) {
            return InputError::new(format!("invalid {flag}: {e}"));
        }
        let at = self
            .text
            .as_deref()
            .and_then(|t| locate_value(t, &e.field).map(|s| (t, s)))
            .map(|(t, s)| line_col(t, s.start));
        InputError::new(located(&self.source, at, &e.to_string()))
    }
}

/// Loads the config named on the command line: a file, a preset, or (with neither)
/// `default_preset`, else [`presets::DEFAULT_PRESET`]: every command accepts the same
/// default. Giving both is an error.
pub fn load(
    file: Option<&Path>,
    preset: Option<&str>,
    default_preset: Option<&str>,
) -> Result<LoadedConfig, InputError> {
    match (
        file,
        preset.or(if file.is_none() { default_preset } else { None }),
    ) {
        (Some(_), Some(_)) => Err(InputError::new(
            "give either a CONFIG file or --preset NAME, not both",
        )),
        (Some(path), None) => load_file(path),
        (None, Some(name)) => {
            let p = presets::find(name)?;
            Ok(LoadedConfig::from_config(
                Source::Preset(p.name.to_string()),
                p.config(),
            ))
        }
        // One rule for every command: with neither a file nor a preset, the default preset
        // (`paper-sim1`, the paper's Simulation 1).
        (None, None) => load(None, Some(presets::DEFAULT_PRESET), None),
    }
}

/// Reads and parses a TOML config file.
pub fn load_file(path: &Path) -> Result<LoadedConfig, InputError> {
    let source = Source::File(path.to_path_buf());
    let bytes =
        std::fs::read(path).map_err(|e| InputError::new(format!("cannot read {source}: {e}")))?;
    let text = String::from_utf8(bytes).map_err(|e| {
        InputError::new(format!(
            "cannot read {source}: it is not valid UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ))
    })?;
    LoadedConfig::from_text(source, text)
}

impl LoadedConfig {
    /// Parses TOML `text` from `source` (syntax and structure, as [`load_file`] does); the
    /// text is kept so that [`LoadedConfig::validate`] locates semantic errors in it.
    pub fn from_text(source: Source, text: String) -> Result<Self, InputError> {
        let config = parse_str(&text, &source)?;
        Ok(LoadedConfig {
            source,
            config,
            text: Some(text),
            overrides: Vec::new(),
        })
    }
}

/// Parses TOML text into a config (syntax and structure; the library's semantic checks are
/// [`LoadedConfig::validate`]). `source` names the text in messages.
pub fn parse_str(text: &str, source: &Source) -> Result<Config, InputError> {
    // Stage 1: syntax.
    let table: toml::Table = toml::from_str(text).map_err(|e| {
        let at = e.span().map(|s| line_col(text, s.start));
        InputError::new(located(
            source,
            at,
            &format!("malformed TOML: {}", e.message()),
        ))
    })?;
    let doc = DeTable::parse(text).map_err(|e| {
        InputError::new(located(
            source,
            e.span().map(|s| line_col(text, s.start)),
            &format!("malformed TOML: {}", e.message()),
        ))
    })?;
    // Stage 2: structure.
    let mut checker = Checker {
        text,
        values: &table,
    };
    if let Err(issue) = checker.table(doc.get_ref(), "", doc.span()) {
        return Err(InputError::new(located(
            source,
            issue.at.map(|o| line_col(text, o)),
            &issue.message,
        )));
    }
    // Fill in defaults and convert.
    let mut merged = defaults_table();
    overlay(&mut merged, &table, "");
    toml::Value::Table(merged)
        .try_into::<Config>()
        .map_err(|e| {
            InputError::new(located(
                source,
                None,
                &format!("invalid config: {}", e.message()),
            ))
        })
}

/// The library defaults as a TOML table.
fn defaults_table() -> toml::Table {
    toml::Table::try_from(Config::default()).expect("library defaults serialize to TOML")
}

/// Deep-merges `user` over `base`, except that a user `gait.profile` replaces the default
/// profile whole (its keys depend on its kind).
fn overlay(base: &mut toml::Table, user: &toml::Table, path: &str) {
    for (k, v) in user {
        let full = join(path, k);
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(u)) if full != "gait.profile" => {
                overlay(b, u, &full);
            }
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

/// A structural problem and where it is.
struct Issue {
    at: Option<usize>,
    message: String,
}

struct Checker<'a> {
    text: &'a str,
    values: &'a toml::Table,
}

impl Checker<'_> {
    fn raw(&self, span: Range<usize>) -> &str {
        self.text.get(span).unwrap_or("?").trim()
    }

    /// Checks the table at `path` (`""` for the root), whose header or value is at `span`.
    fn table(&mut self, table: &DeTable<'_>, path: &str, span: Range<usize>) -> Result<(), Issue> {
        let profile_kind = if path == "gait.profile" {
            Some(self.profile_kind(table, span.clone())?)
        } else {
            None
        };
        let mut entries: Vec<_> = table.iter().collect();
        entries.sort_by_key(|(k, _)| k.span().start);
        for (key, value) in entries {
            let name: &str = key.get_ref();
            let full = join(path, name);
            if let Some(section) = schema::section(&full) {
                match value.get_ref() {
                    DeValue::Table(sub) => self.table(sub, &full, key.span())?,
                    other => {
                        return Err(Issue {
                            at: Some(key.span().start),
                            message: format!(
                                "`{full}` must be a table (a [{}] section), found {} `{}`",
                                section.path,
                                other.type_str(),
                                self.raw(value.span())
                            ),
                        });
                    }
                }
            } else if let Some(spec) = schema::key(&full) {
                if let Some(kind) = profile_kind {
                    if !spec.applies_to_profile(kind) {
                        let own: Vec<_> = schema::keys_of(path)
                            .filter(|k| k.profile_kinds.contains(&kind))
                            .map(|k| k.name())
                            .collect();
                        return Err(Issue {
                            at: Some(key.span().start),
                            message: format!(
                                "`{full}` is not a key of profile kind \"{kind}\" (its keys: kind, {}; `{}` belongs to kind {})",
                                own.join(", "),
                                name,
                                spec.profile_kinds
                                    .iter()
                                    .map(|k| format!("\"{k}\""))
                                    .collect::<Vec<_>>()
                                    .join(" or ")
                            ),
                        });
                    }
                }
                self.value(spec, value.get_ref(), value.span())?;
            } else {
                let allowed: Vec<_> = schema::sections_of(path)
                    .map(|s| s.path.rsplit('.').next().unwrap_or(s.path))
                    .chain(
                        schema::keys_of(path)
                            .filter(|k| profile_kind.is_none_or(|kind| k.applies_to_profile(kind)))
                            .map(|k| k.name()),
                    )
                    .collect();
                let place = if path.is_empty() {
                    "at the top level".to_string()
                } else {
                    format!("in [{path}]")
                };
                let hint = suggest(name, &allowed)
                    .map(|s| format!("did you mean `{}`? ", join(path, s)))
                    .unwrap_or_default();
                return Err(Issue {
                    at: Some(key.span().start),
                    message: format!(
                        "unknown key `{full}` {place}: {hint}allowed keys are {}",
                        allowed.join(", ")
                    ),
                });
            }
        }
        for spec in schema::keys_of(path) {
            let applies = profile_kind.is_none_or(|kind| spec.applies_to_profile(kind));
            if spec.required && applies && table.get(spec.name()).is_none() {
                let kind_note = profile_kind
                    .filter(|_| !spec.profile_kinds.is_empty())
                    .map(|k| format!(" for profile kind \"{k}\""))
                    .unwrap_or_default();
                return Err(Issue {
                    at: (!path.is_empty()).then_some(span.start),
                    message: format!(
                        "missing required key `{}`{kind_note} ({} [{}]; allowed: {})",
                        spec.path,
                        spec.meaning,
                        spec.unit,
                        spec.range()
                    ),
                });
            }
        }
        for section in schema::sections_of(path) {
            let name = section.path.rsplit('.').next().unwrap_or(section.path);
            if section.required && table.get(name).is_none() {
                let keys: Vec<_> = schema::keys_of(section.path)
                    .filter(|k| k.required && k.profile_kinds.is_empty())
                    .map(|k| k.name())
                    .collect();
                return Err(Issue {
                    at: (!path.is_empty()).then_some(span.start),
                    message: format!(
                        "missing required table `{}` (a [{}] section: {} Its required keys: {})",
                        section.path,
                        section.path,
                        section.meaning,
                        keys.join(", ")
                    ),
                });
            }
        }
        Ok(())
    }

    /// Reads and checks `gait.profile.kind`, which decides the profile's other keys.
    fn profile_kind(
        &mut self,
        table: &DeTable<'_>,
        span: Range<usize>,
    ) -> Result<&'static str, Issue> {
        let spec = schema::key("gait.profile.kind").expect("schema has gait.profile.kind");
        let Some(value) = table.get("kind") else {
            return Err(Issue {
                at: Some(span.start),
                message: format!(
                    "missing required key `gait.profile.kind` ({}; allowed: {})",
                    spec.meaning,
                    spec.range()
                ),
            });
        };
        self.value(spec, value.get_ref(), value.span())?;
        let kind = value.get_ref().as_str().unwrap_or_default();
        Ok(schema::PROFILE_KINDS
            .iter()
            .copied()
            .find(|k| *k == kind)
            .expect("checked by value()"))
    }

    /// Checks one value's type (and, for integers and choices, its range).
    fn value(&self, spec: &KeySpec, value: &DeValue<'_>, span: Range<usize>) -> Result<(), Issue> {
        let raw = self.raw(span.clone());
        let wrong = |expected: &str| Issue {
            at: Some(span.start),
            message: format!(
                "{} = {raw} has the wrong type ({}): expected {expected} ({} [{}], {})",
                spec.path,
                value.type_str(),
                spec.meaning,
                spec.unit,
                spec.range()
            ),
        };
        match spec.kind {
            ValueKind::Float => {
                if !(value.is_float() || value.is_integer()) {
                    return Err(wrong("a number"));
                }
            }
            ValueKind::Integer => {
                if !value.is_integer() {
                    return Err(wrong("an integer"));
                }
                let n = lookup(self.values, spec.path).and_then(toml::Value::as_integer);
                if n.is_none_or(|n| u32::try_from(n).is_err()) {
                    return Err(Issue {
                        at: Some(span.start),
                        message: format!(
                            "{} = {raw} is invalid: must be an {}",
                            spec.path,
                            spec.range()
                        ),
                    });
                }
            }
            ValueKind::FloatList => {
                let ok = match value {
                    DeValue::Array(items) => items.iter().all(|v| {
                        let v = v.get_ref();
                        v.is_float() || v.is_integer()
                    }),
                    _ => false,
                };
                if !ok {
                    return Err(wrong("an array of numbers, e.g. [0.2, 0.25, 0.3]"));
                }
            }
            ValueKind::Choice(choices) => {
                let Some(s) = value.as_str() else {
                    return Err(wrong("a string"));
                };
                if !choices.contains(&s) {
                    return Err(Issue {
                        at: Some(span.start),
                        message: format!(
                            "{} = {raw} is invalid: must be one of {}",
                            spec.path,
                            choices
                                .iter()
                                .map(|c| format!("\"{c}\""))
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    });
                }
            }
        }
        Ok(())
    }
}

/// The value at dotted `path` of a parsed table.
fn lookup<'a>(table: &'a toml::Table, path: &str) -> Option<&'a toml::Value> {
    let mut parts = path.split('.');
    let mut v = table.get(parts.next()?)?;
    for p in parts {
        v = v.as_table()?.get(p)?;
    }
    Some(v)
}

/// The span of the value at dotted `path` in `text`, if it is written there.
fn locate_value(text: &str, path: &str) -> Option<Range<usize>> {
    let doc = DeTable::parse(text).ok()?;
    let mut table = doc.get_ref();
    let mut parts = path.split('.').peekable();
    while let Some(p) = parts.next() {
        let value = table.get(p)?;
        if parts.peek().is_none() {
            return Some(value.span());
        }
        match value.get_ref() {
            DeValue::Table(t) => table = t,
            _ => return None,
        }
    }
    None
}

/// 1-based line and column (in characters) of byte `offset` in `text`.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// `source[, line L, column C]: message`.
fn located(source: &Source, at: Option<(usize, usize)>, message: &str) -> String {
    match at {
        Some((l, c)) => format!("{source}, line {l}, column {c}: {message}"),
        None => format!("{source}: {message}"),
    }
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// The allowed name closest to `name`, if it is close enough to be a likely typo.
fn suggest<'a>(name: &str, allowed: &[&'a str]) -> Option<&'a str> {
    allowed
        .iter()
        .map(|a| (edit_distance(name, a), *a))
        .filter(|(d, a)| *d <= (a.len() / 3).max(2) || a.starts_with(name) || name.starts_with(a))
        .min_by_key(|(d, _)| *d)
        .map(|(_, a)| a)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != *cb))
                .min(prev[j + 1] + 1)
                .min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;
    use diametral::Robot;

    const MINIMAL: &str = r#"
[robot]
core_radius_m = 0.15
legs = 3
leg_length_m = 0.6
core_mass_kg = 5

[gait]
theta0_deg = 70
r10_m = 0.15

[gait.profile]
kind = "constant_rate"
rate_mps = 0.25
"#;

    fn src() -> Source {
        Source::File("test.toml".into())
    }

    fn err(text: &str) -> String {
        parse_str(text, &src()).unwrap_err().message().to_string()
    }

    #[test]
    fn minimal_config_gets_library_defaults() {
        let c = parse_str(MINIMAL, &src()).unwrap();
        assert_eq!(c.simulation, SimulationParams::default());
        assert_eq!(c.robot.gravity_mps2, Robot::default().gravity_mps2);
        assert_eq!(c.robot.core_inertia_kgm2, None);
        assert_eq!(c.gait.impact_model, diametral::ImpactModel::Paper);
        assert_eq!(c.robot.core_mass_kg, 5.0);
    }

    #[test]
    fn schema_defaults_match_library_defaults() {
        let c = parse_str(MINIMAL, &src()).unwrap();
        let table = toml::Table::try_from(&c).unwrap();
        for spec in schema::KEYS
            .iter()
            .filter(|k| !k.required && k.profile_kinds.is_empty())
        {
            let Some(v) = lookup(&table, spec.path) else {
                assert!(spec.default.starts_with("absent"), "{}", spec.path);
                continue;
            };
            let expected: toml::Value = format!("x = {}", spec.default)
                .parse::<toml::Table>()
                .unwrap()["x"]
                .clone();
            let same = match (v, &expected) {
                (toml::Value::Float(a), toml::Value::Integer(b)) => *a == *b as f64,
                (a, b) => a == b,
            };
            assert!(
                same,
                "{}: schema says {}, library has {v}",
                spec.path, spec.default
            );
        }
    }

    #[test]
    fn syntax_errors_have_line_and_column() {
        let m = err("[robot]\ncore_radius_m = 0.15.3\n");
        assert!(m.contains("line 2, column"), "{m}");
        assert!(m.contains("malformed TOML"), "{m}");
    }

    #[test]
    fn unknown_keys_are_named_located_and_suggested() {
        let text = MINIMAL.replace("legs = 3", "legs = 3\ncore_radius = 1");
        let m = err(&text);
        assert!(m.contains("unknown key `robot.core_radius`"), "{m}");
        assert!(m.contains("line 5, column 1"), "{m}");
        assert!(m.contains("did you mean `robot.core_radius_m`"), "{m}");
    }

    #[test]
    fn missing_keys_are_named() {
        let m = err(&MINIMAL.replace("leg_length_m = 0.6\n", ""));
        assert!(
            m.contains("missing required key `robot.leg_length_m`"),
            "{m}"
        );
        let m = err(&MINIMAL.replace("rate_mps = 0.25\n", ""));
        assert!(
            m.contains("`gait.profile.rate_mps` for profile kind \"constant_rate\""),
            "{m}"
        );
    }

    #[test]
    fn profile_keys_follow_kind() {
        let m = err(&MINIMAL.replace("rate_mps = 0.25", "rate_mps = 0.25\nacceleration_mps2 = 1"));
        assert!(
            m.contains(
                "`gait.profile.acceleration_mps2` is not a key of profile kind \"constant_rate\""
            ),
            "{m}"
        );
        let smooth = MINIMAL.replace(
            "kind = \"constant_rate\"\nrate_mps = 0.25",
            "kind = \"smooth\"\nstart_rate_mps = 0.1\nend_rate_mps = 0.3",
        );
        let c = parse_str(&smooth, &src()).unwrap();
        assert_eq!(
            c.gait.profile,
            diametral::Profile::Smooth {
                start_rate_mps: 0.1,
                end_rate_mps: 0.3,
                duration_s: None
            }
        );
    }

    #[test]
    fn wrong_types_and_integer_ranges() {
        let m = err(&MINIMAL.replace("legs = 3", "legs = \"three\""));
        assert!(
            m.contains("robot.legs = \"three\" has the wrong type (string): expected an integer"),
            "{m}"
        );
        let m = err(&MINIMAL.replace("legs = 3", "legs = -3"));
        assert!(m.contains("robot.legs = -3 is invalid"), "{m}");
        let m = err(&MINIMAL.replace("[gait]", "[simulation]\ncycles = 1.5\n[gait]"));
        assert!(
            m.contains("simulation.cycles = 1.5 has the wrong type"),
            "{m}"
        );
    }

    #[test]
    fn semantic_errors_are_located() {
        let text = MINIMAL.replace("leg_length_m = 0.6", "leg_length_m = 0.2");
        let mut loaded = LoadedConfig::from_config(src(), parse_str(&text, &src()).unwrap());
        loaded.text = Some(text);
        let m = loaded.validate().unwrap_err().message().to_string();
        assert!(m.contains("line 5, column 16"), "{m}");
        assert!(m.contains("robot.leg_length_m = 0.2 is invalid"), "{m}");
    }

    #[test]
    fn override_errors_name_the_flag() {
        let mut loaded = LoadedConfig::from_config(src(), parse_str(MINIMAL, &src()).unwrap());
        loaded.override_cycles(0);
        let m = loaded.validate().unwrap_err().message().to_string();
        assert!(
            m.starts_with("invalid --cycles: simulation.cycles = 0"),
            "{m}"
        );
    }

    #[test]
    fn line_col_counts_characters() {
        let t = "ab\nçd = 1";
        assert_eq!(line_col(t, 0), (1, 1));
        assert_eq!(line_col(t, 3), (2, 1));
        assert_eq!(line_col(t, t.find('d').unwrap()), (2, 2));
    }
}
