//! The motion model (SPEC section 4): a leaf, so that what only needs the
//! model's connectivity (start shapes, `shape::pieces`) need not import the
//! world's settings, which import the task.

use crate::named_enum;

/// How modules may move (SPEC section 4).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum MotionModel {
    /// The paper's "dots": Moore (8-neighbour) connectivity; any move that keeps
    /// the robot connected and the mover attached.
    #[default]
    Free,
    /// Sliding squares: edge (4-neighbour) connectivity; straight moves need a
    /// substrate, diagonal moves pivot around one module's corner.
    Sliding,
}
named_enum!(MotionModel, "motion model", { Free => "free", Sliding => "sliding" });
