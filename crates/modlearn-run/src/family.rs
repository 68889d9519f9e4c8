//! World families (SPEC v2 section 8) from the world options: `--scenario`
//! repeated or a folder, `--modules A..B` or `A,B,C`, and the `[world]`
//! lists of a config; resolved into one world per (scenario, size).
//!
//! The family of the options is every scenario × every size, scenario-major:
//! `--scenario a --scenario b --modules 4..5` is `a×4, a×5, b×4, b×5`. Without
//! a scenario the worlds are flat ground; without `--modules` each scenario
//! keeps its own robot. A folder stands for its `*.txt` files sorted by name.

use anyhow::{Context, Result};
use modlearn_learn::{FamilyWorld, ShapeSpec, WorldFamily, WorldSpec, family_observation};
use modlearn_sim::{Pos, Scenario};
use std::path::{Component, Path, PathBuf};

use crate::world::{ResolvedWorld, ScenarioSource, WorldOptions};

/// One world of a resolved family.
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    /// The scenario's name (its file's path as given), if any.
    pub scenario: Option<String>,
    /// The world.
    pub resolved: ResolvedWorld,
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
            task_cells: r.cells.clone(),
        }
    }

    /// The scenario's name for reports (`None` for flat ground).
    pub fn name(&self) -> Option<String> {
        self.scenario.clone()
    }

    /// `in the world NAME × N modules`, for messages.
    pub fn describe(&self) -> String {
        format!(
            "in the world {} × {} modules",
            self.scenario.as_deref().unwrap_or("flat ground"),
            self.resolved.shape.len()
        )
    }
}

impl WorldOptions {
    /// Whether the options name a family: several scenarios, a folder, or a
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

    /// Every world of the options, its scenarios read from their files.
    pub fn resolve_family(&self) -> Result<Vec<Member>> {
        let sources = self.scenario_files()?.iter().map(|p| ScenarioSource::read(p)).collect::<Result<Vec<_>>>()?;
        self.resolve_family_of(&sources)
    }

    /// Every world of the options with the scenarios `sources` (in place of
    /// the options' files): each scenario × each size (one world if they name
    /// one). The observation encoding is the family's ([`family_observation`]):
    /// ternary where any world has obstacles.
    pub fn resolve_family_of(&self, sources: &[ScenarioSource]) -> Result<Vec<Member>> {
        let parsed: Vec<(&ScenarioSource, Scenario)> =
            sources.iter().map(|s| Ok((s, s.parse()?))).collect::<Result<_>>()?;
        let named: Vec<(&str, &Scenario)> = parsed.iter().map(|(s, sc)| (s.name.as_str(), sc)).collect();
        let observation = family_observation(self.observation, &named)?;
        let sizes: Vec<Option<usize>> = match &self.modules {
            Some(m) => m.sizes.iter().copied().map(Some).collect(),
            None => vec![None],
        };
        let scenarios: Vec<Option<&(&ScenarioSource, Scenario)>> =
            if parsed.is_empty() { vec![None] } else { parsed.iter().map(Some).collect() };
        let one = scenarios.len() * sizes.len() == 1;
        let mut members = Vec::new();
        for sc in &scenarios {
            for &n in &sizes {
                let resolved =
                    self.resolve_parsed(sc.map(|s| &s.1), n, Some(observation), one).with_context(|| match sc {
                        Some((s, _)) => format!("in the world of {}{}", s.name, size_note(n)),
                        None => format!("in the world{}", size_note(n)),
                    })?;
                members.push(Member {
                    scenario: sc.map(|s| s.0.name.clone()),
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
