//! The planner kinds an experiment file may name: the built-in ones and any kind a
//! program adds. A kind is a type implementing [`planner::describe::Kind`] whose
//! configuration deserialises from TOML (and serialises back, for the manifest);
//! registering it is one line:
//!
//! ```ignore
//! let registry = Registry::new().with::<Swerve>();
//! let experiment = Experiment::load_with(Path::new("swerve.toml"), &registry)?;
//! ```
//!
//! A planner's table is read in two parts. The keys every kind may have (`name`,
//! `kind`, and for a kind that lists them `rays`, `field_of_view`, `range_rate`) are
//! the runner's; every other key is the kind's own and is read into its
//! configuration. A key the kind does not list is refused naming its line, the kinds
//! that take it and the keys this kind takes; a value of the wrong type names its
//! line and key. `crates/runner/examples/custom_planner.rs` is a whole kind from
//! outside the workspace.

use planner::PlannerChoice;
use planner::describe::{Description, Kind};
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::config::TableError;

/// The planner kinds an experiment file may name.
#[derive(Clone)]
pub struct Registry {
    kinds: Vec<Registered>,
    /// Kind names kept for a program that registers them, each with what a file
    /// naming it without that program is told.
    reserved: Vec<(&'static str, &'static str)>,
}

/// One kind: its description and how a planner's own keys become its flight
/// configuration.
#[derive(Clone, Copy)]
pub struct Registered {
    /// What the kind says of itself.
    pub description: &'static Description,
    parse: fn(&toml::Table) -> Result<Configured, TableError>,
}

impl std::fmt::Debug for Registered {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Registered({:?})", self.description.name)
    }
}

/// Kinds are equal by name (a registry holds one kind per name).
impl PartialEq for Registered {
    fn eq(&self, other: &Self) -> bool {
        self.description.name == other.description.name
    }
}

/// A planner's own keys read into its kind's configuration: the flight
/// configuration's planner, and every key of the configuration written out (the
/// defaults of those the file leaves out), as the manifest records it.
#[derive(Debug, Clone, PartialEq)]
pub struct Configured {
    /// The planner.
    pub choice: PlannerChoice,
    /// Every key of its configuration.
    pub keys: toml::Table,
}

impl Default for Registry {
    fn default() -> Self {
        Registry::new()
    }
}

impl Registry {
    /// The built-in kinds, in the order `runner kinds` lists them.
    pub fn new() -> Registry {
        let python = "a planner written in Python: it flies from Python, through the dubins_avoid package's \
                      Experiment.run(planners={...}) (crates/python), not from the runner command";
        Registry { kinds: Vec::new(), reserved: vec![("python", python)] }
            .with::<planner::OnlineKind>()
            .with::<planner::FixedKind>()
            .with::<planner::KnownKind>()
            .with::<planner::BugKind>()
            .with::<planner::GridKind>()
            .with::<planner::KnownGridKind>()
            .with::<planner::DirectKind>()
            .with::<planner::VoKind>()
            .with::<planner::SafeKind>()
    }

    /// With kind `K` too: experiment files may then say `kind = "<its name>"`.
    ///
    /// # Panics
    /// If `K`'s name is already taken (a mistake in the program, not in a file).
    #[must_use]
    pub fn with<K: Kind>(mut self) -> Registry
    where
        K::Config: DeserializeOwned + Serialize,
    {
        let name = K::DESCRIPTION.name;
        assert!(self.get(name).is_none(), "planner kind {name:?} is already taken");
        self.reserved.retain(|(n, _)| *n != name);
        self.kinds.push(Registered { description: &K::DESCRIPTION, parse: parse::<K> });
        self
    }

    /// What a file naming the reserved kind `name` is told, if `name` is one: a kind
    /// that only a program of its own registers (`python`).
    pub fn reserved(&self, name: &str) -> Option<&'static str> {
        self.reserved.iter().find(|(n, _)| *n == name).map(|(_, why)| *why)
    }

    /// The kind called `name`.
    pub fn get(&self, name: &str) -> Option<&Registered> {
        self.kinds.iter().find(|k| k.description.name == name)
    }

    /// Every kind's name, in registration order.
    pub fn names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.kinds.iter().map(|k| k.description.name)
    }

    /// Every kind, in registration order.
    pub fn kinds(&self) -> impl Iterator<Item = &Registered> + '_ {
        self.kinds.iter()
    }

    /// The kinds that take the key `key`, by name.
    pub fn kinds_taking<'a>(&'a self, key: &'a str) -> impl Iterator<Item = &'static str> + 'a {
        self.kinds.iter().filter(move |k| k.description.keys.iter().any(|x| x.name == key)).map(|k| k.description.name)
    }
}

impl Registered {
    /// The kind's name.
    pub fn name(&self) -> &'static str {
        self.description.name
    }

    /// Reads `keys`, a planner's own keys (its table without the runner's keys:
    /// [`crate::config::PlannerCommon::KEYS`]).
    ///
    /// # Errors
    /// [`TableError`]: a key its configuration does not have, or a bad value (its path
    /// `gain`, `limits.max`; empty for the table itself).
    pub fn configure(&self, keys: &toml::Table) -> Result<Configured, TableError> {
        (self.parse)(keys)
    }
}

fn parse<K: Kind>(keys: &toml::Table) -> Result<Configured, TableError>
where
    K::Config: DeserializeOwned + Serialize,
{
    let config: K::Config = crate::config::read_table(keys.clone())?;
    let keys = toml::Table::try_from(&config)
        .map_err(|e| TableError { path: String::new(), message: format!("cannot be written back: {e}") })?;
    Ok(Configured { choice: K::choice(config), keys })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The registry's built-in kinds are the planner crate's, in its order.
    #[test]
    fn the_built_in_kinds_are_the_planner_crates() {
        let names: Vec<&str> = Registry::new().names().collect();
        let described: Vec<&str> = planner::describe::DESCRIPTIONS.iter().map(|d| d.name).collect();
        assert_eq!(names, described);
    }

    /// Each kind writes back every key its description lists (but the runner's),
    /// defaults included, and reads what it wrote to the same planner.
    #[test]
    fn every_kind_writes_its_keys_back() {
        let registry = Registry::new();
        for kind in registry.kinds() {
            let configured = kind.configure(&toml::Table::new()).unwrap();
            let listed: Vec<&str> = kind
                .description
                .keys
                .iter()
                .map(|k| k.name)
                // The optional keys are written only when given.
                .filter(|k| {
                    !crate::config::PlannerCommon::KEYS.contains(k) && !["track_gate", "launch_radius"].contains(k)
                })
                .collect();
            let written: Vec<&str> = configured.keys.keys().map(String::as_str).collect();
            let mut listed_sorted = listed.clone();
            listed_sorted.sort_unstable();
            assert_eq!(written, listed_sorted, "{}", kind.name());
            // Read back, the same keys (a kind outside PlannerChoice's variants, `safe`,
            // compares its choice by identity).
            assert_eq!(kind.configure(&configured.keys).unwrap().keys, configured.keys, "{}", kind.name());
        }
    }

    /// A key of another kind is the configuration's error, naming it.
    #[test]
    fn a_foreign_key_is_refused_by_the_configuration() {
        let registry = Registry::new();
        let mut keys = toml::Table::new();
        keys.insert("standoff".into(), toml::Value::Float(3.0));
        let e = registry.get("online").unwrap().configure(&keys).unwrap_err();
        assert!(e.message.contains("unknown field `standoff`"), "{e:?}");
        keys.clear();
        keys.insert("safe_distance".into(), toml::Value::String("far".into()));
        let e = registry.get("bug").unwrap().configure(&keys).unwrap_err();
        assert_eq!(e.path, "safe_distance");
    }
}
