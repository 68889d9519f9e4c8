//! `docs/options.md` is made from the options' declarations: the learning
//! options of `LearnConfig` and the world options of `WorldOptions`. Run
//! `UPDATE_EXPECT=1 cargo test -p modlearn-run --test options_doc` after
//! adding or changing an option.

use clap::CommandFactory;
use modlearn_learn::{LearnConfig, OptionKind};
use modlearn_run::WorldOptions;

#[derive(clap::Parser)]
struct World {
    #[command(flatten)]
    world: WorldOptions,
}

fn kind(k: OptionKind) -> String {
    match k {
        OptionKind::Float => "number".into(),
        OptionKind::UInt { .. } => "whole number".into(),
        OptionKind::UIntList => "list of whole numbers".into(),
        OptionKind::Choice(names) => names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", "),
        OptionKind::Text => "text".into(),
    }
}

fn render() -> String {
    let mut out = String::from(
        "# Options\n\n\
         Made from the options' declarations by `crates/modlearn-run/tests/options_doc.rs`\n\
         (`UPDATE_EXPECT=1 cargo test -p modlearn-run --test options_doc` rewrites it).\n\
         Each option is one flag of `modlearn train`, one key of a config file's\n\
         `[learn]` (or `[world]`) table and one keyword argument of `modlearn.train`\n\
         (the flag with `_` for `-`).\n\n\
         ## Learning options (`[learn]`)\n\n\
         | flag / keyword | TOML key | value | default | what it does |\n|---|---|---|---|---|\n",
    );
    for spec in LearnConfig::options() {
        let flag = spec.flag.map_or_else(|| "(config file only)".to_string(), |f| format!("`--{f}`"));
        let doc = spec.doc.replace("\n\n", " ").replace('\n', " ").replace('|', "\\|");
        out.push_str(&format!("| {flag} | `{}` | {} | `{}` | {doc} |\n", spec.key, kind(spec.kind), spec.default));
    }
    out.push_str("\n## World options (`[world]`)\n\n| flag / keyword | what it does |\n|---|---|\n");
    for arg in World::command().get_arguments() {
        let Some(long) = arg.get_long() else { continue };
        let help = arg.get_help().map(|h| h.to_string()).unwrap_or_default().replace('|', "\\|");
        out.push_str(&format!("| `--{long}` | {help} |\n"));
    }
    out
}

#[test]
fn docs_options_md_is_made_from_the_declarations() {
    expect_test::expect_file!["../../../docs/options.md"].assert_eq(&render());
}
