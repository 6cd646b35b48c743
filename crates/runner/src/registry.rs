//! Planner kinds from outside the workspace, named in experiment files like the
//! built-in ones. A kind is a type implementing [`planner::describe::Kind`] whose
//! configuration deserialises from TOML; registering it is one line:
//!
//! ```ignore
//! let registry = Registry::new().with::<Swerve>();
//! let experiment = Experiment::load_with(Path::new("swerve.toml"), &registry)?;
//! ```
//!
//! A planner of that kind then takes the keys its description lists (`name`, `kind`
//! and, say, `safe_distance`, `rays`, `field_of_view`) and a `params` table that is its
//! configuration: a key the configuration does not have, or a value of the wrong type,
//! is an error naming the file, the line and `planners[i].params.key`, as for the
//! built-in kinds. `crates/runner/examples/custom_planner.rs` is a whole one.

use planner::describe::{CustomChoice, Description, Kind};
use serde::de::DeserializeOwned;

/// The planner kinds an experiment file may name besides the built-in ones.
#[derive(Clone, Default)]
pub struct Registry {
    kinds: Vec<Registered>,
}

/// One registered kind: its description and how its `params` table becomes a
/// configured planner.
#[derive(Clone, Copy)]
pub(crate) struct Registered {
    pub(crate) description: &'static Description,
    parse: fn(&toml::Table) -> Result<CustomChoice, ParamsError>,
}

/// Why a `params` table was refused: where in it (`gain`, `limits.max`; empty for
/// the table itself) and why.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ParamsError {
    pub(crate) path: String,
    pub(crate) message: String,
}

impl Registry {
    /// No kinds but the built-in ones.
    pub fn new() -> Registry {
        Registry::default()
    }

    /// With kind `K` too: experiment files may then say `kind = "<its name>"`.
    ///
    /// # Panics
    /// If `K`'s name is a built-in kind's or an already registered one's (a mistake in
    /// the program, not in a file).
    #[must_use]
    pub fn with<K: Kind>(mut self) -> Registry
    where
        K::Config: DeserializeOwned,
    {
        let name = K::DESCRIPTION.name;
        assert!(
            planner::describe::description(name).is_none() && self.get(name).is_none(),
            "planner kind {name:?} is already taken"
        );
        self.kinds.push(Registered { description: &K::DESCRIPTION, parse: parse::<K> });
        self
    }

    /// The registered kind called `name`.
    pub(crate) fn get(&self, name: &str) -> Option<&Registered> {
        self.kinds.iter().find(|k| k.description.name == name)
    }

    /// The registered kinds' names, in registration order.
    pub fn names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.kinds.iter().map(|k| k.description.name)
    }
}

impl Registered {
    /// The configured planner of `params` (an empty table if the file gives none).
    pub(crate) fn configure(&self, params: Option<&toml::Table>) -> Result<CustomChoice, ParamsError> {
        let empty = toml::Table::new();
        (self.parse)(params.unwrap_or(&empty))
    }
}

fn parse<K: Kind>(params: &toml::Table) -> Result<CustomChoice, ParamsError>
where
    K::Config: DeserializeOwned,
{
    let value = toml::Value::Table(params.clone());
    serde_path_to_error::deserialize::<_, K::Config>(value).map(CustomChoice::new::<K>).map_err(|e| {
        let path = e.path().to_string();
        ParamsError { path: if path == "." { String::new() } else { path }, message: e.into_inner().to_string() }
    })
}
