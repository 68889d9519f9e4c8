//! World families on the command line and in config files (SPEC v2 section 8):
//! `--scenario` repeated or a folder, `--modules A..B` or `A,B,C`, and the
//! `[world]` lists of a config; resolved into one world per (scenario, size).
//!
//! The family of the flags is every scenario × every size, scenario-major:
//! `--scenario a --scenario b --modules 4..5` is `a×4, a×5, b×4, b×5`. Without
//! `--scenario` the worlds are flat ground; without `--modules` each scenario
//! keeps its own robot. A folder stands for its `*.txt` files sorted by name.

use crate::setup::{Resolved, Sizes, WorldArgs, read_scenario};
use anyhow::{Context, Result};
use modlearn_learn::{
    Checkpoint, FamilyWorld, LearnConfig, PolicyFile, ShapeSpec, Trainer, WorldFamily, WorldSpec, family_observation,
};
use modlearn_sim::{Pos, Scenario};
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize, Serializer};
use std::path::{Component, Path, PathBuf};

/// One world of a resolved family.
#[derive(Debug, Clone)]
pub struct Member {
    /// The scenario file, if any.
    pub scenario: Option<PathBuf>,
    /// The world.
    pub resolved: Resolved,
    /// Whether its robot is the default shape (given by size, or no scenario).
    pub default_shape: bool,
}

impl Member {
    /// The world as a learner's spec: a default shape stays a default shape.
    pub fn spec(&self) -> WorldSpec {
        let r = &self.resolved;
        WorldSpec {
            config: r.config,
            obstacles: r.obstacles.clone(),
            shape: if self.default_shape {
                let x = r.shape.iter().map(|p| p.x).min().unwrap_or(0);
                ShapeSpec::Default { modules: r.shape.len(), origin: Pos::new(x, 0) }
            } else {
                ShapeSpec::Cells(r.shape.clone())
            },
        }
    }

    /// The scenario's name for reports (`None` for flat ground).
    pub fn name(&self) -> Option<String> {
        self.scenario.as_ref().map(|p| p.display().to_string())
    }
}

impl WorldArgs {
    /// Whether the flags name a family: several scenarios, a folder, or a
    /// range or list of sizes (even one that holds a single world).
    pub fn is_family(&self) -> bool {
        self.scenario.len() > 1
            || self.scenario.iter().any(|p| p.is_dir())
            || self.modules.as_ref().is_some_and(|m| m.single().is_none())
    }

    /// The scenario files, folders expanded to their `*.txt` files sorted by name.
    pub fn scenario_files(&self) -> Result<Vec<PathBuf>> {
        let mut files = Vec::new();
        for path in &self.scenario {
            if path.is_dir() {
                let mut inside: Vec<PathBuf> = std::fs::read_dir(path)
                    .with_context(|| format!("cannot read the folder {}", path.display()))?
                    .map(|e| e.map(|e| e.path()))
                    .collect::<std::io::Result<_>>()
                    .with_context(|| format!("cannot read the folder {}", path.display()))?;
                inside.retain(|p| {
                    p.is_file()
                        && p.extension().is_some_and(|x| x == "txt")
                        && !p.file_name().is_some_and(|n| n.to_string_lossy().starts_with('.'))
                });
                inside.sort_by(|a, b| a.file_name().cmp(&b.file_name()));
                anyhow::ensure!(!inside.is_empty(), "the folder {} holds no scenario (*.txt) file", path.display());
                files.extend(inside);
            } else {
                files.push(path.clone());
            }
        }
        Ok(files)
    }

    /// Every world of the flags: each scenario × each size (one world if the
    /// flags name one). The observation encoding is the family's
    /// ([`family_observation`]): ternary where any world has obstacles.
    pub fn resolve_family(&self) -> Result<Vec<Member>> {
        let files = self.scenario_files()?;
        let parsed: Vec<(PathBuf, Scenario)> =
            files.iter().map(|p| Ok((p.clone(), read_scenario(p)?))).collect::<Result<_>>()?;
        let names: Vec<String> = parsed.iter().map(|(p, _)| p.display().to_string()).collect();
        let named: Vec<(&str, &Scenario)> = names.iter().map(String::as_str).zip(parsed.iter().map(|x| &x.1)).collect();
        let observation = family_observation(self.observation, &named)?;
        let sizes: Vec<Option<usize>> = match &self.modules {
            Some(m) => m.sizes.iter().copied().map(Some).collect(),
            None => vec![None],
        };
        let scenarios: Vec<Option<&(PathBuf, Scenario)>> =
            if parsed.is_empty() { vec![None] } else { parsed.iter().map(Some).collect() };
        let one = scenarios.len() * sizes.len() == 1;
        let mut members = Vec::new();
        for sc in &scenarios {
            for &n in &sizes {
                let resolved =
                    self.resolve_parsed(sc.map(|s| &s.1), n, Some(observation), one).with_context(|| match sc {
                        Some((p, _)) => format!("in the world of {}{}", p.display(), size_note(n)),
                        None => format!("in the world{}", size_note(n)),
                    })?;
                members.push(Member {
                    scenario: sc.map(|s| s.0.clone()),
                    resolved,
                    default_shape: sc.is_none() || n.is_some(),
                });
            }
        }
        Ok(members)
    }
}

fn size_note(n: Option<usize>) -> String {
    n.map(|n| format!(" with {n} modules")).unwrap_or_default()
}

/// The learner's family of resolved worlds (checked: one setting for all).
pub fn world_family(members: &[Member]) -> Result<WorldFamily> {
    let worlds = members.iter().map(|m| FamilyWorld { scenario: m.name(), spec: m.spec() }).collect();
    Ok(WorldFamily::new(worlds)?)
}

/// A fresh trainer for one world or a family; `start` is the policy of
/// `init = policy:FILE` (warm start), if any.
pub fn new_trainer(
    spec: &WorldSpec,
    family: Option<&WorldFamily>,
    learn: &LearnConfig,
    seed: u64,
    start: Option<&PolicyFile>,
) -> Result<Trainer> {
    Ok(match family {
        Some(f) => Trainer::new_family_from_policy(f, learn, seed, start)?,
        None => Trainer::new_from_policy(spec, learn, seed, start)?,
    })
}

/// A trainer resumed from a checkpoint, for one world or a family.
pub fn resume_trainer(
    spec: &WorldSpec,
    family: Option<&WorldFamily>,
    learn: &LearnConfig,
    checkpoint: Checkpoint,
) -> Result<Trainer> {
    Ok(match family {
        Some(f) => Trainer::resume_family(f, learn, checkpoint)?,
        None => Trainer::resume(spec, learn, checkpoint)?,
    })
}

/// `path` made relative to `dir` (both taken from the current folder when
/// relative), so that a config file written in `dir` names it as the config
/// reader expects: relative to the config's folder.
pub fn relative_to(path: &Path, dir: &Path) -> PathBuf {
    let (Ok(p), Ok(d)) = (std::path::absolute(path), std::path::absolute(dir)) else { return path.to_path_buf() };
    let (p, d) = (lexical(&p), lexical(&d));
    let common = p.iter().zip(d.iter()).take_while(|(a, b)| a == b).count();
    if common == 0 {
        return p;
    }
    let mut out = PathBuf::new();
    for _ in common..d.iter().count() {
        out.push("..");
    }
    for c in p.iter().skip(common) {
        out.push(c);
    }
    out
}

/// `.` and `dir/..` removed without touching the file system (a relative
/// path keeps its leading `..`).
pub fn lexical(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => match out.components().next_back() {
                Some(Component::Normal(_)) => {
                    out.pop();
                }
                Some(Component::RootDir | Component::Prefix(_)) => {}
                _ => out.push(".."),
            },
            other => out.push(other.as_os_str()),
        }
    }
    out
}

/// `[world] modules`: one size (`9`), or a family's sizes as text (`"4..25"`,
/// `"4,9,16"`) or a list (`[4, 9, 16]`).
impl Serialize for Sizes {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.single() {
            Some(n) => s.serialize_u64(n as u64),
            None => s.serialize_str(&self.text),
        }
    }
}

impl<'de> Deserialize<'de> for Sizes {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Sizes, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Sizes;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a robot size (9), a range of sizes (\"4..25\") or a list of sizes ([4, 9, 16])")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Sizes, E> {
                let n = usize::try_from(v).ok().filter(|&n| n > 0);
                n.map(Sizes::one).ok_or_else(|| E::custom(format!("{v} is not a robot size (at least 1 module)")))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Sizes, E> {
                self.visit_i64(i64::try_from(v).unwrap_or(-1))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Sizes, E> {
                crate::setup::parse_sizes_arg(v).map_err(E::custom)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Sizes, A::Error> {
                let mut sizes: Vec<usize> = Vec::new();
                while let Some(n) = seq.next_element::<usize>()? {
                    sizes.push(n);
                }
                let text = sizes.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(",");
                crate::setup::parse_sizes_arg(&text).map_err(de::Error::custom)
            }
        }
        d.deserialize_any(V)
    }
}

/// `[world] scenario`: one file (`"course.txt"`) or a list (`["a.txt", "dir"]`).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Scenarios(pub Vec<PathBuf>);

impl Serialize for Scenarios {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.0.as_slice() {
            [one] => one.serialize(s),
            many => many.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for Scenarios {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Scenarios, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Scenarios;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a scenario file or folder (\"course.txt\") or a list of them ([\"a.txt\", \"courses\"])")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Scenarios, E> {
                Ok(Scenarios(vec![PathBuf::from(v)]))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Scenarios, A::Error> {
                let mut v = Vec::new();
                while let Some(p) = seq.next_element::<PathBuf>()? {
                    v.push(p);
                }
                if v.is_empty() {
                    return Err(de::Error::custom("an empty list of scenarios (leave `scenario` out for flat ground)"));
                }
                Ok(Scenarios(v))
            }
        }
        d.deserialize_any(V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `ResolvedTrain::of_family`, the programmatic family run, trains what
    /// the trainer trains on that family, seed for seed; IGAPS over sizes is refused.
    #[test]
    fn a_family_run_built_in_code_trains_the_family() {
        use crate::train::{ResolvedTrain, progress_bar, train_seeds};
        let args = WorldArgs { modules: Some(crate::setup::parse_sizes_arg("3..4").unwrap()), ..Default::default() };
        let family = world_family(&args.resolve_family().unwrap()).unwrap();
        let learn = LearnConfig::preset(modlearn_learn::Preset::Best, modlearn_learn::Algo::Gaps);
        let cfg = ResolvedTrain::of_family(&family, &learn, vec![1, 2], 120, 2).unwrap();
        assert_eq!((cfg.spec.modules(), cfg.family.as_ref()), (4, Some(&family)));
        assert_eq!(cfg.world.modules.as_ref().map(|m| m.sizes.clone()), Some(vec![3, 4]));
        let runs = train_seeds(&cfg, None, progress_bar(240, true), None).unwrap().unwrap();
        for run in &runs {
            let mut t = Trainer::new_family(&family, &cfg.learn, run.seed).unwrap();
            t.run_until(120, |_| {});
            let direct = modlearn_learn::SeedRun::of(&t, 0.0, 0.0);
            assert_eq!(run.final_mean_reward.to_bits(), direct.final_mean_reward.to_bits(), "seed {}", run.seed);
            assert_eq!(run.rewards, direct.rewards);
        }
        let igaps = LearnConfig { algo: modlearn_learn::Algo::Igaps, ..LearnConfig::default() };
        assert!(ResolvedTrain::of_family(&family, &igaps, vec![1], 10, 1).is_err());
    }

    #[test]
    fn paths_are_made_relative_to_the_config_folder() {
        let p = |s: &str| PathBuf::from(s);
        assert_eq!(relative_to(&p("/a/b/c.txt"), &p("/a/out/run")), p("../../b/c.txt"));
        assert_eq!(relative_to(&p("/a/b/c.txt"), &p("/a/b")), p("c.txt"));
        assert_eq!(relative_to(&p("/a/x/../b/c.txt"), &p("/a/./out")), p("../b/c.txt"));
        assert_eq!(lexical(&p("run/../courses/a.txt")), p("courses/a.txt"));
        assert_eq!(lexical(&p("../../x/./a.txt")), p("../../x/a.txt"));
        assert_eq!(lexical(&p("/../a")), p("/a"));
    }

    #[test]
    fn sizes_and_scenarios_read_from_toml() {
        #[derive(Deserialize, Serialize)]
        struct W {
            modules: Sizes,
            scenario: Scenarios,
        }
        let w: W = toml::from_str("modules = 9\nscenario = \"a.txt\"").unwrap();
        assert_eq!((w.modules.single(), w.scenario.0.len()), (Some(9), 1));
        assert_eq!(toml::to_string(&w).unwrap(), "modules = 9\nscenario = \"a.txt\"\n");
        let w: W = toml::from_str("modules = \"4..6\"\nscenario = [\"a.txt\", \"b\"]").unwrap();
        assert_eq!(w.modules.sizes, vec![4, 5, 6]);
        assert_eq!(toml::to_string(&w).unwrap(), "modules = \"4..6\"\nscenario = [\"a.txt\", \"b\"]\n");
        let w: W = toml::from_str("modules = [4, 9]\nscenario = \"a\"").unwrap();
        assert_eq!(w.modules.sizes, vec![4, 9]);
        for bad in
            ["modules = 0\nscenario = \"a\"", "modules = \"3..1\"\nscenario = \"a\"", "modules = 9\nscenario = []"]
        {
            assert!(toml::from_str::<W>(bad).is_err(), "{bad}");
        }
    }
}
