//! The learning options as flags and keyword arguments, built from the one
//! place they are declared: `LearnConfig::options()` (the struct's fields,
//! doc comments and defaults). [`LearnFlags`] is a `clap::Args` that a
//! command flattens in; the Python package passes its keyword arguments
//! through [`LearnFlags::given`] the same way, so that both parse every
//! option with the same code and the same messages.

use anyhow::Result;
use clap::{Arg, ArgAction, ArgMatches, Args, Command, FromArgMatches};
use modlearn_learn::{LearnConfig, OptionKind, OptionSpec};

/// The learning options given explicitly, as `(key, text)`: each one that is
/// given replaces the config's value.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LearnFlags {
    given: Vec<(String, String)>,
}

/// The learning options that have a flag (and a keyword argument).
pub fn flagged_options() -> Vec<OptionSpec> {
    LearnConfig::options().into_iter().filter(|s| s.flag.is_some()).collect()
}

/// The help of one option: its doc, and its default unless the doc says it.
pub fn help_of(spec: &OptionSpec) -> String {
    let mut help = spec.summary();
    if !spec.says_default() {
        help.push_str(&format!(" [default: {}]", spec.default));
    }
    help
}

impl LearnFlags {
    /// Options given by name: `key` is a TOML key (`alpha`, `q.epsilon`),
    /// `text` the value as a flag would take it. Unknown keys are refused
    /// when the flags are applied.
    pub fn given(pairs: Vec<(String, String)>) -> LearnFlags {
        LearnFlags { given: pairs }
    }

    /// The options given, as `(key, text)`.
    pub fn pairs(&self) -> &[(String, String)] {
        &self.given
    }

    /// The text given for `key`, if any.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.given.iter().rev().find(|(k, _)| k == key).map(|(_, t)| t.as_str())
    }

    /// The flags given (`--alpha`, …), for messages.
    pub fn flag_names(&self) -> Vec<String> {
        let specs = LearnConfig::options();
        self.given
            .iter()
            .map(|(k, _)| match specs.iter().find(|s| &s.key == k).and_then(|s| s.flag) {
                Some(f) => format!("--{f}"),
                None => k.clone(),
            })
            .collect()
    }

    /// Whether none is given.
    pub fn is_empty(&self) -> bool {
        self.given.is_empty()
    }

    /// Sets every given option in `config` but those in `skip`.
    pub fn apply(&self, config: &mut LearnConfig, skip: &[&str]) -> Result<()> {
        for (k, t) in &self.given {
            if !skip.contains(&k.as_str()) {
                config.set(k, t)?;
            }
        }
        Ok(())
    }
}

impl FromArgMatches for LearnFlags {
    fn from_arg_matches(m: &ArgMatches) -> Result<LearnFlags, clap::Error> {
        let mut flags = LearnFlags::default();
        flags.update_from_arg_matches(m)?;
        Ok(flags)
    }

    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        for spec in flagged_options() {
            let flag = spec.flag.expect("flagged");
            if let Some(text) = m.get_one::<String>(flag) {
                self.given.retain(|(k, _)| k != &spec.key);
                self.given.push((spec.key.clone(), text.clone()));
            }
        }
        Ok(())
    }
}

impl Args for LearnFlags {
    fn augment_args(cmd: Command) -> Command {
        let mut cmd = cmd;
        for spec in flagged_options() {
            let flag = spec.flag.expect("flagged");
            let check = spec.check;
            let numeric = matches!(spec.kind, OptionKind::Float | OptionKind::UInt { .. } | OptionKind::UIntList);
            let mut arg = Arg::new(flag)
                .long(flag)
                .help(help_of(&spec))
                .action(ArgAction::Set)
                .value_name(flag.to_uppercase().replace('-', "_"))
                .value_parser(move |s: &str| check(s).map(|()| s.to_string()));
            if numeric {
                // So that `--alpha -1` reaches the option's own check.
                arg = arg.allow_negative_numbers(true);
            }
            if let OptionKind::Choice(names) = spec.kind {
                arg = arg.value_name(names.join("|").to_uppercase().replace('-', "_"));
                if names.len() > 4 {
                    arg = arg.value_name("NAME");
                }
            }
            cmd = cmd.arg(arg);
        }
        cmd
    }

    fn augment_args_for_update(cmd: Command) -> Command {
        LearnFlags::augment_args(cmd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cmd {
        #[command(flatten)]
        learn: LearnFlags,
    }

    #[test]
    fn flags_set_the_options_they_name() {
        let c =
            Cmd::try_parse_from(["x", "--alpha", "0.5", "--q-alpha", "0.3", "--schedule", "2,4", "--mask", "illegal"])
                .unwrap();
        let mut config = LearnConfig::default();
        c.learn.apply(&mut config, &[]).unwrap();
        assert_eq!((config.alpha, config.q.alpha, config.mask), (0.5, 0.3, modlearn_learn::Mask::Illegal));
        assert_eq!(config.schedule, Some(vec![2, 4]));
        let e = Cmd::try_parse_from(["x", "--mask", "some"]).err().unwrap().to_string();
        assert!(e.contains("unknown mask `some`"), "{e}");
        let e = Cmd::try_parse_from(["x", "--alpha-decay", "-3"]).err().unwrap().to_string();
        assert!(e.contains("`-3` is not a whole number"), "{e}");
        assert_eq!(Cmd::try_parse_from(["x", "--alpha", "-1"]).unwrap().learn.get("alpha"), Some("-1"));
    }
}
