//! Readable rules: a 3×3 neighbourhood pattern with wildcards and an action,
//! and the expansion of an ordered rule list into a [`RuleTable`].

use modlearn_sim::{Action, Observation, ObservationMode, RuleTable};
use std::fmt;

/// What one neighbour cell of a pattern accepts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CellPattern {
    /// `.`: an empty cell.
    Empty,
    /// `o`: a module. In binary mode any occupied cell (module, obstacle or
    /// ground) matches, since binary observations cannot tell them apart.
    Module,
    /// `#`: an obstacle or the ground. In binary mode any occupied cell matches.
    Solid,
    /// `x`: occupied by anything (module, obstacle or ground).
    Occupied,
    /// `?`: anything.
    Any,
}

impl CellPattern {
    /// The pattern's picture character.
    pub const fn symbol(self) -> char {
        match self {
            CellPattern::Empty => '.',
            CellPattern::Module => 'o',
            CellPattern::Solid => '#',
            CellPattern::Occupied => 'x',
            CellPattern::Any => '?',
        }
    }

    /// The pattern written by `c`, if any.
    pub const fn from_symbol(c: char) -> Option<CellPattern> {
        Some(match c {
            '.' => CellPattern::Empty,
            'o' => CellPattern::Module,
            '#' => CellPattern::Solid,
            'x' => CellPattern::Occupied,
            '?' => CellPattern::Any,
            _ => return None,
        })
    }

    /// Whether a neighbour code (SPEC section 3: binary 0/1, ternary 0/1/2) matches.
    pub const fn matches(self, code: u8, mode: ObservationMode) -> bool {
        match (self, mode) {
            (CellPattern::Any, _) => true,
            (CellPattern::Empty, _) => code == 0,
            (CellPattern::Occupied, _) => code != 0,
            (CellPattern::Module | CellPattern::Solid, ObservationMode::Binary) => code == 1,
            (CellPattern::Module, ObservationMode::Ternary) => code == 1,
            (CellPattern::Solid, ObservationMode::Ternary) => code == 2,
        }
    }
}

/// The 8 neighbour cells of a pattern, in observation order (N, NE, E, SE, S, SW, W, NW).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Pattern(pub [CellPattern; 8]);

/// Where each observation index sits in a 3×3 picture read row by row from
/// the top-left (NW N NE / W @ E / SW S SE); `None` is the centre.
pub(crate) const PICTURE_ORDER: [Option<usize>; 9] =
    [Some(7), Some(0), Some(1), Some(6), None, Some(2), Some(5), Some(4), Some(3)];

/// Why a pattern could not be read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PatternError {
    /// The text given.
    pub text: String,
    /// What is wrong with it.
    pub problem: String,
}

impl fmt::Display for PatternError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "bad rule pattern `{}`: {}", self.text, self.problem)
    }
}

impl std::error::Error for PatternError {}

impl Pattern {
    /// Reads a pattern from three rows of three characters, top row first,
    /// separated by `/` or whitespace, e.g. `"?.. / x@. / xxx"`. The centre
    /// character is the acting module and is ignored (write `@` or an arrow).
    /// Neighbours: `o` module, `.` empty, `#` obstacle or ground, `x` occupied
    /// by anything, `?` anything.
    pub fn parse(text: &str) -> Result<Pattern, PatternError> {
        let err = |problem: String| PatternError { text: text.to_string(), problem };
        let chars: Vec<char> = text.chars().filter(|c| !c.is_whitespace() && *c != '/').collect();
        if chars.len() != 9 {
            return Err(err(format!("expected 9 cells (3 rows of 3), found {}", chars.len())));
        }
        let mut cells = [CellPattern::Any; 8];
        for (slot, &c) in PICTURE_ORDER.iter().zip(&chars) {
            if let Some(i) = *slot {
                cells[i] = CellPattern::from_symbol(c).ok_or_else(|| err(format!("unknown cell `{c}`")))?;
            }
        }
        Ok(Pattern(cells))
    }

    /// Whether observation `o` (in `mode`) matches every cell of the pattern.
    pub fn matches(&self, o: Observation, mode: ObservationMode) -> bool {
        let d = o.digits(mode);
        self.0.iter().zip(d).all(|(p, c)| p.matches(c, mode))
    }

    /// The pattern as three rows from the top, with `centre` in the middle.
    pub fn picture(&self, centre: char) -> [String; 3] {
        let ch = |i: Option<usize>| i.map_or(centre, |i| self.0[i].symbol());
        [0, 1, 2].map(|r| (0..3).map(|c| ch(PICTURE_ORDER[r * 3 + c])).collect())
    }
}

/// One rule of a gait: when the acting module's neighbourhood matches
/// `pattern`, it takes `action`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rule {
    /// The neighbourhood.
    pub pattern: Pattern,
    /// The action taken (`Nop` rules stop later rules from matching).
    pub action: Action,
    /// A short note: what the rule is for.
    pub note: String,
}

impl Rule {
    /// A rule from a pattern text (see [`Pattern::parse`]); panics on a bad
    /// pattern, so it is meant for rules written in source code.
    pub fn new(pattern: &str, action: Action, note: &str) -> Rule {
        match Pattern::parse(pattern) {
            Ok(pattern) => Rule { pattern, action, note: note.to_string() },
            Err(e) => panic!("{e}"),
        }
    }

    /// The rule as a 3×3 picture, the action's arrow in the centre.
    pub fn picture(&self) -> [String; 3] {
        self.pattern.picture(self.action.arrow())
    }
}

/// Expands an ordered rule list into a table over every observation of
/// `mode`: each observation gets the action of the first rule it matches;
/// observations no rule matches get no entry (the table then does `Nop`).
pub fn expand(rules: &[Rule], mode: ObservationMode) -> RuleTable {
    let mut table = RuleTable::new(mode);
    for i in 0..mode.size() {
        let o = Observation(i as u32);
        if let Some(rule) = rules.iter().find(|r| r.pattern.matches(o, mode)) {
            table.set(o, rule.action);
        }
    }
    table
}

/// Every rule drawn as 3×3 pictures side by side, `per_line` to a line,
/// each numbered from 1; a plain-text block for terminals and docs.
pub fn draw_rules(rules: &[Rule], per_line: usize) -> String {
    let mut out = String::new();
    for (chunk_index, chunk) in rules.chunks(per_line.max(1)).enumerate() {
        let first = chunk_index * per_line.max(1);
        let labels: Vec<String> = (0..chunk.len()).map(|k| format!("{:<5}", format!("{}:", first + k + 1))).collect();
        out.push_str(labels.join(" ").trim_end());
        out.push('\n');
        let pics: Vec<[String; 3]> = chunk.iter().map(Rule::picture).collect();
        for row in 0..3 {
            let line: Vec<String> = pics.iter().map(|p| format!("{:<5}", p[row])).collect();
            out.push_str(line.join(" ").trim_end());
            out.push('\n');
        }
        out.push('\n');
    }
    out
}
