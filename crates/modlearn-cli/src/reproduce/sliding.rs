//! The `sliding` model's section: Table I and Figure 2 again, with sliding
//! squares (SPEC section 5) instead of the paper's free-moving dots.

use super::context::Ctx;
use super::table_one::{self, TableOne};
use anyhow::Result;

/// The section's Markdown; `figure_two` is the sliding Figure 2 paragraph.
pub(super) fn section(ctx: &Ctx, t: &TableOne, figure_two: &str) -> Result<String> {
    let (md, csv) = table_one::markdown(t, false);
    ctx.write_data("table1_sliding.csv", &csv)?;
    Ok(format!(
        "## The `sliding` model ({} seeds)\n\nThe paper's robot moves like free dots over its peers; here the same \
         learners and gaits with sliding squares (a module slides along a face of a neighbour, or turns around one \
         corner, and never squeezes through a gap). The paper has no numbers for it. Data: \
         `data/table1_sliding.csv`.\n\n{md}\n{}\n\n{}\n\n### Figure 2, `sliding`\n\n{figure_two}\n",
        t.gaps.len(),
        table_one::presets(t),
        table_one::statistics(ctx, t)?,
    ))
}
