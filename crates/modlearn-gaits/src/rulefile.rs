//! Rule files: an ordered list of 3×3 rule pictures as editable text
//! (`docs/rules.md` describes the format).
//!
//! ```text
//! // hand-fast, free motion (first match wins; unmatched observations do NOP)
//! motion = free
//!
//! ?..
//! x↗?   // front of a pair: step up so the pair becomes a column
//! ???
//!
//! ???   ??.
//! ?→.   ?@x NE
//! ???   ???
//! ```
//!
//! A rule is three rows of three characters: the neighbour cells (`o` module,
//! `.` empty, `#` obstacle or ground, `x` occupied by anything, `?` anything)
//! around the centre, which is the action's arrow (`↑ ↗ → ↘ ↓ ↙ ← ↖`, `·` for
//! NOP) or `@` followed on the middle row by the action's name (`N`, `NE`,
//! ..., `NOP`). Several rules may stand side by side; a line of labels such as
//! `1:   2:` above them is skipped. `//` starts a comment; a comment on a lone
//! rule's rows is its note. Blank lines separate rows of rules. Before the
//! first rule, `motion = free|sliding` and `observation = binary|ternary` say
//! which world the rules were written for.

use crate::pattern::{CellPattern, PICTURE_ORDER, Pattern, Rule, expand};
use modlearn_sim::{Action, MotionModel, ObservationMode, RuleTable};
use std::fmt::Write as _;

/// A parsed rule file: the rules in match order and the world they were written for.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct RuleSet {
    /// The motion model the rules were written for (`motion = …`), if the file says.
    pub motion: Option<MotionModel>,
    /// The observation mode the rules were written for (`observation = …`), if the file says.
    pub observation: Option<ObservationMode>,
    /// The rules, first match wins.
    pub rules: Vec<Rule>,
}

/// Why a rule file could not be read: where (1-based line and column) and what.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("line {line}, column {column}: {problem}")]
pub struct RuleFileError {
    /// The 1-based line.
    pub line: usize,
    /// The 1-based column (in characters).
    pub column: usize,
    /// What is wrong there.
    pub problem: String,
}

/// Reads a rule file (see the module docs); the entry point for fuzzing.
pub fn parse(text: &str) -> Result<RuleSet, RuleFileError> {
    RuleSet::parse(text)
}

/// One line with its comment removed: the characters of its code part with
/// their 1-based columns, and the comment's text.
struct Line {
    number: usize,
    code: Vec<(usize, char)>,
    comment: String,
}

impl Line {
    fn of(number: usize, text: &str) -> Line {
        let (code, comment) = match text.find("//") {
            Some(i) => (&text[..i], text[i + 2..].trim().to_string()),
            None => (text, String::new()),
        };
        let code = code.chars().enumerate().map(|(i, c)| (i + 1, c)).collect();
        Line { number, code, comment }
    }

    fn is_blank(&self) -> bool {
        self.code.iter().all(|(_, c)| c.is_whitespace())
    }

    /// Whitespace-separated tokens, each with the column of its first character.
    fn tokens(&self) -> Vec<(usize, Vec<char>)> {
        let mut out: Vec<(usize, Vec<char>)> = Vec::new();
        let mut current: Option<(usize, Vec<char>)> = None;
        for &(col, c) in &self.code {
            if c.is_whitespace() {
                out.extend(current.take());
            } else {
                current.get_or_insert_with(|| (col, Vec::new())).1.push(c);
            }
        }
        out.extend(current);
        out
    }

    fn is_labels(&self) -> bool {
        let tokens = self.tokens();
        !tokens.is_empty()
            && tokens.iter().all(|(_, t)| {
                t.len() >= 2 && t.last() == Some(&':') && t[..t.len() - 1].iter().all(|c| c.is_ascii_digit())
            })
    }

    fn error(&self, column: usize, problem: impl Into<String>) -> RuleFileError {
        RuleFileError { line: self.number, column, problem: problem.into() }
    }
}

/// The action an arrow stands for.
fn action_of_arrow(c: char) -> Option<Action> {
    Action::ALL.into_iter().find(|a| a.arrow() == c)
}

/// The action a name stands for (`N` … `NW`, `NOP`; any case).
fn action_of_name(name: &str) -> Option<Action> {
    Action::ALL.into_iter().find(|a| a.name().eq_ignore_ascii_case(name))
}

impl RuleSet {
    /// Reads a rule file (see the module docs).
    pub fn parse(text: &str) -> Result<RuleSet, RuleFileError> {
        let lines: Vec<Line> = text.lines().enumerate().map(|(i, l)| Line::of(i + 1, l)).collect();
        let mut set = RuleSet::default();
        let mut i = 0;
        while i < lines.len() {
            if lines[i].is_blank() {
                i += 1;
                continue;
            }
            // A block: consecutive lines with code, less label lines.
            let mut block = Vec::new();
            while i < lines.len() && !lines[i].is_blank() {
                block.push(&lines[i]);
                i += 1;
            }
            let mut rest = &block[..];
            while let Some((first, tail)) = rest.split_first() {
                if first.code.iter().any(|&(_, c)| c == '=') {
                    set.header(first)?;
                    rest = tail;
                } else {
                    break;
                }
            }
            let rows: Vec<&Line> = rest.iter().copied().filter(|l| !l.is_labels()).collect();
            if rows.is_empty() {
                continue;
            }
            if let Some(l) = rows.iter().find(|l| l.code.iter().any(|&(_, c)| c == '=')) {
                let col = l.code.iter().find(|&&(_, c)| c == '=').map_or(1, |&(c, _)| c);
                return Err(l.error(col, "a `key = value` line must come before the first rule"));
            }
            if !rows.len().is_multiple_of(3) {
                let at = rows[rows.len() - rows.len() % 3];
                return Err(at.error(
                    1,
                    format!(
                        "a rule picture has 3 rows, but this block has {} (separate rules with a blank line)",
                        rows.len()
                    ),
                ));
            }
            for triple in rows.chunks(3) {
                set.rules.extend(read_row(triple[0], triple[1], triple[2])?);
            }
        }
        Ok(set)
    }

    fn header(&mut self, line: &Line) -> Result<(), RuleFileError> {
        if !self.rules.is_empty() {
            return Err(line.error(1, "a `key = value` line must come before the first rule"));
        }
        let eq = line.code.iter().position(|&(_, c)| c == '=').expect("the line holds `=`");
        let key: String = line.code[..eq].iter().map(|&(_, c)| c).collect();
        let value: String = line.code[eq + 1..].iter().map(|&(_, c)| c).collect();
        let (key, value) = (key.trim(), value.trim());
        let value_col =
            line.code[eq + 1..].iter().find(|(_, c)| !c.is_whitespace()).map_or(line.code[eq].0 + 1, |&(c, _)| c);
        match key {
            "motion" => {
                self.motion = Some(value.parse().map_err(|e| line.error(value_col, format!("{e}")))?);
            }
            "observation" => {
                self.observation = Some(value.parse().map_err(|e| line.error(value_col, format!("{e}")))?);
            }
            _ => {
                let col = line.code.iter().find(|(_, c)| !c.is_whitespace()).map_or(1, |&(c, _)| c);
                return Err(line.error(col, format!("unknown key `{key}` (expected motion or observation)")));
            }
        }
        Ok(())
    }

    /// The rules as a table over every observation of `mode` (first match
    /// wins; observations no rule matches do NOP).
    pub fn table(&self, mode: ObservationMode) -> RuleTable {
        expand(&self.rules, mode)
    }

    /// One exact rule for every observation `table` has a rule for, except
    /// NOP rules (an unmatched observation does NOP anyway). Reading the
    /// result back gives `table` again, NOP rules aside.
    pub fn from_table(table: &RuleTable) -> RuleSet {
        let mode = table.mode();
        let rules = table
            .rules()
            .filter(|&(_, a)| a != Action::Nop)
            .map(|(o, action)| Rule { pattern: exact_pattern(o, mode), action, note: format!("o={}", o.0) })
            .collect();
        RuleSet { motion: None, observation: Some(mode), rules }
    }

    /// The rule file's text: the `title` lines as comments, the header, then
    /// one rule per block with its note as a comment on the middle row.
    /// [`RuleSet::parse`] reads it back to an equal set.
    pub fn to_text(&self, title: &str) -> String {
        let mut out = String::new();
        for line in title.lines() {
            out.push_str(format!("// {line}").trim_end());
            out.push('\n');
        }
        out.push_str("// modlearn rule file: first match wins; an observation no rule matches does NOP.\n");
        out.push_str(
            "// Cells: o module, . empty, # obstacle or ground, x occupied, ? anything; centre: the action.\n",
        );
        if let Some(m) = self.motion {
            let _ = writeln!(out, "motion = {m}");
        }
        if let Some(o) = self.observation {
            let _ = writeln!(out, "observation = {o}");
        }
        for rule in &self.rules {
            let [top, mid, bottom] = rule.picture();
            out.push('\n');
            let _ = writeln!(out, "{top}");
            if rule.note.is_empty() {
                let _ = writeln!(out, "{mid}");
            } else {
                let _ = writeln!(out, "{mid}  // {}", rule.note.replace('\n', " "));
            }
            let _ = writeln!(out, "{bottom}");
        }
        out
    }
}

/// The pattern that matches exactly observation `o` of `mode` (binary: `x` and
/// `.`; ternary: `o`, `#` and `.`).
pub fn exact_pattern(o: modlearn_sim::Observation, mode: ObservationMode) -> Pattern {
    let digits = o.digits(mode);
    Pattern(digits.map(|d| match (d, mode) {
        (0, _) => CellPattern::Empty,
        (_, ObservationMode::Binary) => CellPattern::Occupied,
        (1, ObservationMode::Ternary) => CellPattern::Module,
        _ => CellPattern::Solid,
    }))
}

/// One row of rules standing side by side on three lines.
fn read_row(top: &Line, mid: &Line, bottom: &Line) -> Result<Vec<Rule>, RuleFileError> {
    let top_tokens = top.tokens();
    let bottom_tokens = bottom.tokens();
    // The middle row: pictures, each with a centre `@` followed by an action name.
    let mut pictures: Vec<(usize, Vec<char>, Action)> = Vec::new();
    let mut tokens = mid.tokens().into_iter();
    while let Some((col, t)) = tokens.next() {
        check_width(mid, col, &t)?;
        let centre = t[1];
        let action = if centre == '@' {
            let Some((name_col, name)) = tokens.next() else {
                return Err(
                    mid.error(col + 1, "`@` in the centre must be followed by the action's name (N, NE, …, NOP)")
                );
            };
            let name: String = name.iter().collect();
            action_of_name(&name).ok_or_else(|| {
                mid.error(name_col, format!("unknown action `{name}` (expected N, NE, E, SE, S, SW, W, NW or NOP)"))
            })?
        } else {
            action_of_arrow(centre).ok_or_else(|| {
                mid.error(
                    col + 1,
                    format!("unknown action `{centre}` in the centre (expected ↑ ↗ → ↘ ↓ ↙ ← ↖ ·, or @ and a name)"),
                )
            })?
        };
        pictures.push((col, t, action));
    }
    for (line, tokens) in [(top, &top_tokens), (bottom, &bottom_tokens)] {
        if tokens.len() != pictures.len() {
            let col = tokens.get(pictures.len()).map_or(1, |t| t.0);
            return Err(line.error(
                col,
                format!(
                    "{} picture row{} here, but the middle row has {} rule{}",
                    tokens.len(),
                    plural(tokens.len()),
                    pictures.len(),
                    plural(pictures.len())
                ),
            ));
        }
        for (col, t) in tokens.iter() {
            check_width(line, *col, t)?;
        }
    }
    let note = if pictures.len() == 1 {
        [&top.comment, &mid.comment, &bottom.comment]
            .iter()
            .filter(|c| !c.is_empty())
            .map(|c| c.as_str())
            .collect::<Vec<_>>()
            .join("; ")
    } else {
        String::new()
    };
    let mut rules = Vec::with_capacity(pictures.len());
    for (k, (mid_col, mid_t, action)) in pictures.iter().enumerate() {
        let rows = [
            (top, top_tokens[k].0, &top_tokens[k].1),
            (mid, *mid_col, mid_t),
            (bottom, bottom_tokens[k].0, &bottom_tokens[k].1),
        ];
        let mut cells = [CellPattern::Any; 8];
        for (r, (line, col, t)) in rows.iter().enumerate() {
            for (c, &ch) in t.iter().enumerate() {
                let Some(slot) = PICTURE_ORDER[r * 3 + c] else { continue };
                cells[slot] = CellPattern::from_symbol(ch)
                    .ok_or_else(|| line.error(col + c, format!("unknown cell `{ch}` (expected o . # x ?)")))?;
            }
        }
        rules.push(Rule { pattern: Pattern(cells), action: *action, note: note.clone() });
    }
    Ok(rules)
}

fn check_width(line: &Line, col: usize, token: &[char]) -> Result<(), RuleFileError> {
    if token.len() == 3 {
        Ok(())
    } else {
        let t: String = token.iter().collect();
        Err(line.error(col, format!("`{t}` is not a picture row of 3 cells")))
    }
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

#[cfg(test)]
mod tests {
    use super::*;
    use modlearn_sim::Observation;

    #[test]
    fn reads_arrows_names_side_by_side_and_headers() {
        let text = "// a comment\nmotion = sliding\nobservation = ternary\n\n?..\nx↗?  // step up\n???\n\n1:   2:\n???  ??.\n?→.  ?@x ne\n???  ???\n";
        let set = parse(text).unwrap();
        assert_eq!(set.motion, Some(MotionModel::Sliding));
        assert_eq!(set.observation, Some(ObservationMode::Ternary));
        assert_eq!(set.rules.len(), 3);
        assert_eq!(set.rules[0].action, Action::NE);
        assert_eq!(set.rules[0].note, "step up");
        assert_eq!(set.rules[0].pattern, Pattern::parse("?.. / x@? / ???").unwrap());
        assert_eq!(set.rules[1].action, Action::E);
        assert_eq!(set.rules[2].action, Action::NE);
        assert_eq!(set.rules[2].pattern, Pattern::parse("??. / ?@x / ???").unwrap());
    }

    #[test]
    fn errors_name_line_and_column() {
        let cases = [
            ("..\n.→.\n...\n", 1, 1, "not a picture row"),
            ("...\n.→.\n..z\n", 3, 3, "unknown cell `z`"),
            ("...\n.q.\n...\n", 2, 2, "unknown action `q`"),
            ("...\n.@.\n...\n", 2, 2, "followed by the action's name"),
            ("...\n.@. UP\n...\n", 2, 5, "unknown action `UP`"),
            ("...\n.→.\n", 1, 1, "3 rows"),
            ("...  ...\n.→.\n...\n", 1, 6, "middle row has 1 rule"),
            ("colour = red\n", 1, 1, "unknown key `colour`"),
            ("motion = fast\n", 1, 10, "unknown motion model `fast`"),
            ("...\n.→.\n...\n\nmotion = free\n", 5, 1, "before the first rule"),
        ];
        for (text, line, column, what) in cases {
            let e = parse(text).unwrap_err();
            assert_eq!((e.line, e.column), (line, column), "{text:?}: {e}");
            assert!(e.problem.contains(what), "{text:?}: {e}");
        }
    }

    #[test]
    fn exact_rules_of_a_table_round_trip() {
        for mode in [ObservationMode::Binary, ObservationMode::Ternary] {
            let mut table = RuleTable::new(mode);
            for (i, o) in (0..mode.size()).step_by(7).enumerate() {
                table.set(Observation(o as u32), Action::ALL[i % 8]);
            }
            let set = RuleSet::from_table(&table);
            let text = set.to_text("a test table");
            let back = parse(&text).unwrap();
            assert_eq!(back, set);
            assert_eq!(back.table(mode), table);
        }
    }

    #[test]
    fn the_documented_example_reads() {
        let text = "// hand-fast, free motion (comments start with //)\nmotion = free\n\n?..\nx↗?   // front of a pair: step up so the pair becomes a column\n???\n\n???   ??.   ???\n?→.   ?@x NE   ?↘x\n???   ???   ??.\n";
        let set = parse(text).unwrap();
        let actions: Vec<Action> = set.rules.iter().map(|r| r.action).collect();
        assert_eq!(actions, [Action::NE, Action::E, Action::NE, Action::SE]);
        assert_eq!(set.rules[3].pattern, Pattern::parse("??? / ?@x / ??.").unwrap());
        assert!(parse("").unwrap().rules.is_empty());
    }

    proptest::proptest! {
        #[test]
        fn any_text_reads_or_fails_cleanly(text in "[.ox#?@↗→·NE =/:1\n ]{0,80}") {
            if let Err(e) = parse(&text) {
                proptest::prop_assert!(e.line >= 1 && e.column >= 1);
            }
        }
    }

    #[test]
    fn nothing_panics_on_odd_text() {
        for text in ["", "\n\n", "//", "= =", "x", "...\n...\n...", "↑↑↑\n↑↑↑\n↑↑↑", "@@@\n@@@ N\n@@@", "1:\n"]
        {
            let _ = parse(text);
        }
    }
}
