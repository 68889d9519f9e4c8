//! The gaits as they were first written, in code, before they moved to rule
//! files (`rules/*.rules`): the reference the embedded files are checked against.

use crate::Gait;
use crate::pattern::Rule;
use modlearn_sim::{Action, MotionModel};

pub(crate) fn rules(gait: Gait, motion: MotionModel) -> Vec<Rule> {
    match (gait, motion) {
        (Gait::HandFast, MotionModel::Free) => fast_free(),
        (Gait::HandFast, MotionModel::Sliding) => fast_sliding(),
        (Gait::HandShape, MotionModel::Free) => shape_free(),
        (Gait::HandShape, MotionModel::Sliding) => shape_sliding(),
    }
}

fn fast_free() -> Vec<Rule> {
    vec![
        Rule::new(".x. / .@. / ...", Action::NE, "tuned exception"),
        Rule::new("..x / .@x / ..x", Action::N, "tuned exception"),
        Rule::new("..x / .@x / .x.", Action::N, "tuned exception"),
        Rule::new(".xx / .@x / .x.", Action::N, "tuned exception"),
        Rule::new("... / .@. / .xx", Action::NE, "tuned exception"),
        Rule::new(".x. / .@. / .xx", Action::NE, "tuned exception"),
        Rule::new("... / .@. / x..", Action::SE, "tuned exception"),
        Rule::new(".x. / .@. / x..", Action::NE, "tuned exception"),
        Rule::new("..x / .@x / xxx", Action::N, "tuned exception"),
        Rule::new("... / x@. / ...", Action::N, "tuned exception"),
        Rule::new(".x. / x@. / ...", Action::NE, "tuned exception"),
        Rule::new("... / x@x / ...", Action::N, "tuned exception"),
        Rule::new(".x. / x@. / .x.", Action::NE, "tuned exception"),
        Rule::new("..x / x@. / .x.", Action::N, "tuned exception"),
        Rule::new("..x / x@x / .x.", Action::NE, "tuned exception"),
        Rule::new(".x. / x@. / .xx", Action::NE, "tuned exception"),
        Rule::new("... / x@. / x..", Action::N, "tuned exception"),
        Rule::new(".x. / x@. / x..", Action::NE, "tuned exception"),
        Rule::new("..x / x@. / x..", Action::N, "tuned exception"),
        Rule::new("... / x@. / x.x", Action::E, "tuned exception"),
        Rule::new(".x. / x@. / x.x", Action::NE, "tuned exception"),
        Rule::new(".x. / x@. / xx.", Action::NE, "tuned exception"),
        Rule::new("..x / x@x / xx.", Action::N, "tuned exception"),
        Rule::new("... / x@. / xxx", Action::E, "tuned exception"),
        Rule::new(".x. / x@. / xxx", Action::NE, "tuned exception"),
        Rule::new("..x / x@. / xxx", Action::N, "tuned exception"),
        Rule::new("x.. / .@. / ...", Action::N, "tuned exception"),
        Rule::new("xx. / .@. / ...", Action::NE, "tuned exception"),
        Rule::new("x.x / .@x / ..x", Action::N, "tuned exception"),
        Rule::new("xx. / .@. / .x.", Action::NE, "tuned exception"),
        Rule::new("x.. / .@. / x..", Action::N, "tuned exception"),
        Rule::new("xx. / .@. / x..", Action::NE, "tuned exception"),
        Rule::new("xx. / .@. / xxx", Action::N, "tuned exception"),
        Rule::new("x.. / x@. / ...", Action::N, "tuned exception"),
        Rule::new("xx. / x@. / ...", Action::NE, "tuned exception"),
        Rule::new("x.. / x@x / ...", Action::N, "tuned exception"),
        Rule::new("x.. / x@. / ..x", Action::E, "tuned exception"),
        Rule::new("x.. / x@. / .x.", Action::N, "tuned exception"),
        Rule::new("xx. / x@. / .x.", Action::NE, "tuned exception"),
        Rule::new("x.x / x@. / .x.", Action::N, "tuned exception"),
        Rule::new("xx. / x@. / .xx", Action::NE, "tuned exception"),
        Rule::new("x.. / x@. / x..", Action::N, "tuned exception"),
        Rule::new("xx. / x@. / x..", Action::NE, "tuned exception"),
        Rule::new("x.x / x@. / x..", Action::N, "tuned exception"),
        Rule::new("x.. / x@x / x..", Action::N, "tuned exception"),
        Rule::new("x.x / x@x / x..", Action::N, "tuned exception"),
        Rule::new("xx. / x@. / xx.", Action::NE, "tuned exception"),
        Rule::new("xx. / x@. / xxx", Action::NE, "tuned exception"),
        Rule::new("x.x / x@. / xxx", Action::N, "tuned exception"),
        Rule::new("?.. / x@? / ???", Action::NE, "front of a pair: step up so the pair becomes a column"),
        Rule::new("??? / ?@. / ???", Action::E, "east when the way is free"),
        Rule::new("??. / ?@x / ???", Action::NE, "blocked: climb"),
        Rule::new("??? / ?@x / ??.", Action::SE, "blocked: descend"),
    ]
}

fn fast_sliding() -> Vec<Rule> {
    let mut rules = vec![
        Rule::new("... / .@x / ..x", Action::S, "tuned exception"),
        Rule::new(".xx / .@x / ..x", Action::S, "tuned exception"),
        Rule::new(".xx / .@. / .xx", Action::E, "tuned exception"),
        Rule::new("... / .@x / .xx", Action::N, "tuned exception"),
        Rule::new("..x / .@x / .xx", Action::NE, "tuned exception"),
        Rule::new(".xx / .@x / .xx", Action::N, "tuned exception"),
        Rule::new("..x / .@x / xxx", Action::NE, "tuned exception"),
        Rule::new("... / x@. / ...", Action::SW, "tuned exception"),
        Rule::new("... / x@. / x..", Action::S, "tuned exception"),
        Rule::new("... / x@x / x..", Action::SE, "tuned exception"),
        Rule::new("... / x@. / x.x", Action::S, "tuned exception"),
        Rule::new("... / x@x / x.x", Action::S, "tuned exception"),
        Rule::new("..x / x@x / x.x", Action::S, "tuned exception"),
        Rule::new("... / x@x / xxx", Action::NE, "tuned exception"),
        Rule::new("..x / x@x / xxx", Action::NE, "tuned exception"),
        Rule::new("xx. / .@. / xxx", Action::N, "tuned exception"),
        Rule::new("xx. / x@. / x..", Action::S, "tuned exception"),
        Rule::new("x.. / x@x / x.x", Action::S, "tuned exception"),
        Rule::new("x.x / x@x / x.x", Action::S, "tuned exception"),
        Rule::new("xx. / x@. / xx.", Action::SE, "tuned exception"),
        Rule::new("xxx / x@. / xx.", Action::SE, "tuned exception"),
        Rule::new("x.. / x@. / xxx", Action::E, "tuned exception"),
        Rule::new("xx. / x@. / xxx", Action::E, "tuned exception"),
        Rule::new("xxx / x@. / xxx", Action::E, "tuned exception"),
        Rule::new("x.. / x@x / xxx", Action::NE, "tuned exception"),
    ];
    rules.extend(tread_sliding());
    rules
}

fn tread_sliding() -> Vec<Rule> {
    vec![
        Rule::new("... / ?@. / ?xx", Action::E, "slide east along the top"),
        Rule::new("?.. / ?@. / ?x.", Action::SE, "over the front edge"),
        Rule::new("x.. / x@. / ?.?", Action::S, "down the front face"),
        Rule::new("?.. / .@x / ??x", Action::NE, "top of the back: roll over"),
        Rule::new("?.x / .@x / ???", Action::N, "up the back face"),
    ]
}

fn shape_free() -> Vec<Rule> {
    vec![
        Rule::new(".x. / .@. / ..x", Action::E, "tuned exception"),
        Rule::new("... / .@x / ..x", Action::SW, "tuned exception"),
        Rule::new("..x / .@x / ..x", Action::S, "tuned exception"),
        Rule::new(".xx / .@x / ..x", Action::S, "tuned exception"),
        Rule::new("... / .@. / .x.", Action::SE, "tuned exception"),
        Rule::new(".x. / .@x / .x.", Action::SE, "tuned exception"),
        Rule::new("..x / .@x / .x.", Action::NE, "tuned exception"),
        Rule::new("..x / .@x / .xx", Action::NE, "tuned exception"),
        Rule::new("... / .@x / x..", Action::S, "tuned exception"),
        Rule::new("... / .@. / x.x", Action::S, "tuned exception"),
        Rule::new("... / .@. / xx.", Action::SE, "tuned exception"),
        Rule::new("... / .@x / xx.", Action::SE, "tuned exception"),
        Rule::new(".x. / .@. / xxx", Action::E, "tuned exception"),
        Rule::new(".xx / .@. / xxx", Action::E, "tuned exception"),
        Rule::new("... / .@x / xxx", Action::NE, "tuned exception"),
        Rule::new(".x. / .@x / xxx", Action::NE, "tuned exception"),
        Rule::new("... / x@. / ...", Action::SW, "tuned exception"),
        Rule::new(".x. / x@. / ...", Action::SW, "tuned exception"),
        Rule::new("..x / x@. / ...", Action::N, "tuned exception"),
        Rule::new(".xx / x@. / ...", Action::SW, "tuned exception"),
        Rule::new(".x. / x@x / ...", Action::S, "tuned exception"),
        Rule::new(".xx / x@x / .x.", Action::SE, "tuned exception"),
        Rule::new(".x. / x@x / x..", Action::S, "tuned exception"),
        Rule::new("..x / x@x / x..", Action::S, "tuned exception"),
        Rule::new("... / x@. / xx.", Action::SE, "tuned exception"),
        Rule::new(".x. / x@. / xx.", Action::N, "tuned exception"),
        Rule::new("... / x@x / xx.", Action::SE, "tuned exception"),
        Rule::new("..x / x@x / xx.", Action::SE, "tuned exception"),
        Rule::new("..x / x@. / xxx", Action::E, "tuned exception"),
        Rule::new("x.. / .@x / .xx", Action::W, "tuned exception"),
        Rule::new("x.x / .@x / .xx", Action::W, "tuned exception"),
        Rule::new("x.. / .@. / xxx", Action::E, "tuned exception"),
        Rule::new("x.. / x@. / xx.", Action::E, "tuned exception"),
        Rule::new("xx. / x@. / xx.", Action::E, "tuned exception"),
        Rule::new("x.. / x@x / xx.", Action::SE, "tuned exception"),
        Rule::new("x.. / x@. / xxx", Action::E, "tuned exception"),
        Rule::new("??? / ?@. / x..", Action::S, "slide down the front face"),
        Rule::new("... / ?@. / ?x.", Action::E, "front column top: step over the edge"),
        Rule::new("... / ?@. / ?xx", Action::E, "the top row shifts east"),
        Rule::new("... / .@. / ?.x", Action::E, "top-back corner follows the row"),
        Rule::new("..x / .@x / ???", Action::N, "the back column rises"),
    ]
}

fn shape_sliding() -> Vec<Rule> {
    let mut rules = vec![
        Rule::new("... / .@x / ..x", Action::S, "tuned exception"),
        Rule::new("..x / .@x / ..x", Action::NE, "tuned exception"),
        Rule::new("... / .@x / .xx", Action::N, "tuned exception"),
        Rule::new("..x / .@x / .xx", Action::NE, "tuned exception"),
        Rule::new(".xx / .@x / .xx", Action::N, "tuned exception"),
        Rule::new("..x / .@x / xxx", Action::NE, "tuned exception"),
        Rule::new(".xx / .@x / xxx", Action::W, "tuned exception"),
        Rule::new("... / x@. / ...", Action::SW, "tuned exception"),
        Rule::new("... / x@. / x..", Action::S, "tuned exception"),
        Rule::new("xxx / .@. / xx.", Action::W, "tuned exception"),
        Rule::new("xx. / .@. / xxx", Action::W, "tuned exception"),
        Rule::new("xx. / x@. / x..", Action::S, "tuned exception"),
        Rule::new("xx. / x@. / xx.", Action::SE, "tuned exception"),
        Rule::new("x.. / x@. / xxx", Action::E, "tuned exception"),
        Rule::new("x.. / x@x / xxx", Action::NE, "tuned exception"),
    ];
    rules.extend(tread_sliding());
    rules
}
