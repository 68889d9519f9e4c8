//! A tiny indexed-colour rasteriser: filled squares, lines, dots and digits.

/// Palette indices.
pub(crate) mod colour {
    pub const BACKGROUND: u8 = 0;
    pub const GROUND: u8 = 1;
    pub const OBSTACLE: u8 = 2;
    pub const MODULE: u8 = 3;
    pub const BORDER: u8 = 4;
    pub const COM: u8 = 5;
    pub const TRAIL: u8 = 6;
    pub const TEXT: u8 = 7;
    /// The task's colours, in the palette of task traces only
    /// ([`super::TASK_PALETTE`]), so that locomotion GIFs keep their bytes.
    pub const GOAL: u8 = 8;
    pub const GOAL_EDGE: u8 = 9;
    pub const TARGET: u8 = 10;
    pub const ON_TARGET: u8 = 11;
}

/// The palette, RGB, in index order (8 colours: a 3-bit GIF palette).
pub(crate) const PALETTE: [u8; 24] = [
    0xff, 0xff, 0xff, // background
    0x8d, 0x6e, 0x4c, // ground
    0x4a, 0x4a, 0x4a, // obstacle
    0x3b, 0x6f, 0xd4, // module
    0x1d, 0x3c, 0x7a, // module border
    0xd6, 0x28, 0x28, // centre of mass
    0xf0, 0x80, 0x80, // trail
    0x22, 0x22, 0x22, // text
];

/// The palette of task traces: [`PALETTE`] and the task's colours, padded
/// to 16 (a 4-bit GIF palette).
pub(crate) const TASK_PALETTE: [u8; 48] = {
    let mut p = [0xff; 48];
    let mut i = 0;
    while i < 24 {
        p[i] = PALETTE[i];
        i += 1;
    }
    let extra = [
        0xff, 0xc8, 0x00, // goal
        0x7a, 0x5c, 0x00, // goal edge
        0x2a, 0x9d, 0x3a, // target outline
        0x2f, 0xa8, 0x6a, // a module on a target
    ];
    let mut j = 0;
    while j < extra.len() {
        p[24 + j] = extra[j];
        j += 1;
    }
    p
};

/// 3×5 digit glyphs and a slash, one row per 3 bits (bit 2 = left column).
const GLYPHS: [[u8; 5]; 11] = [
    [0b111, 0b101, 0b101, 0b101, 0b111],
    [0b010, 0b110, 0b010, 0b010, 0b111],
    [0b111, 0b001, 0b111, 0b100, 0b111],
    [0b111, 0b001, 0b111, 0b001, 0b111],
    [0b101, 0b101, 0b111, 0b001, 0b001],
    [0b111, 0b100, 0b111, 0b001, 0b111],
    [0b111, 0b100, 0b111, 0b101, 0b111],
    [0b111, 0b001, 0b010, 0b010, 0b010],
    [0b111, 0b101, 0b111, 0b101, 0b111],
    [0b111, 0b101, 0b111, 0b001, 0b111],
    [0b001, 0b001, 0b010, 0b100, 0b100],
];

/// An image of palette indices.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Canvas {
    pub width: usize,
    pub height: usize,
    pub pixels: Vec<u8>,
}

impl Canvas {
    pub fn new(width: usize, height: usize, fill: u8) -> Canvas {
        Canvas { width, height, pixels: vec![fill; width * height] }
    }

    /// Fills the rectangle at `(x, y)` of size `w × h`, clipped.
    pub fn fill_rect(&mut self, x: i64, y: i64, w: i64, h: i64, c: u8) {
        let (x1, y1) = ((x + w).min(self.width as i64), (y + h).min(self.height as i64));
        let (x0, y0) = (x.max(0), y.max(0));
        if x0 >= x1 || y0 >= y1 {
            return;
        }
        for row in y0..y1 {
            let start = row as usize * self.width;
            self.pixels[start + x0 as usize..start + x1 as usize].fill(c);
        }
    }

    /// A line from `a` to `b` (Bresenham), `thick` pixels square.
    pub fn line(&mut self, a: (i64, i64), b: (i64, i64), thick: i64, c: u8) {
        let (mut x, mut y) = a;
        let (dx, dy) = ((b.0 - x).abs(), -(b.1 - y).abs());
        let (sx, sy) = (if x < b.0 { 1 } else { -1 }, if y < b.1 { 1 } else { -1 });
        let mut err = dx + dy;
        let half = thick / 2;
        loop {
            self.fill_rect(x - half, y - half, thick, thick, c);
            if (x, y) == b {
                break;
            }
            let e2 = 2 * err;
            if e2 >= dy {
                err += dy;
                x += sx;
            }
            if e2 <= dx {
                err += dx;
                y += sy;
            }
        }
    }

    /// A filled disc of radius `r` around `(cx, cy)`.
    pub fn disc(&mut self, cx: i64, cy: i64, r: i64, c: u8) {
        for dy in -r..=r {
            let half = ((r * r - dy * dy) as f64).sqrt() as i64;
            self.fill_rect(cx - half, cy + dy, 2 * half + 1, 1, c);
        }
    }

    /// Writes digits and `/` at `(x, y)` with `scale`-pixel dots; other
    /// characters leave a gap.
    pub fn text(&mut self, x: i64, y: i64, scale: i64, s: &str, c: u8) {
        let mut cx = x;
        for ch in s.chars() {
            let glyph = match ch {
                '0'..='9' => Some(GLYPHS[ch as usize - '0' as usize]),
                '/' => Some(GLYPHS[10]),
                _ => None,
            };
            if let Some(g) = glyph {
                for (row, bits) in g.iter().enumerate() {
                    for col in 0..3 {
                        if bits & (4 >> col) != 0 {
                            self.fill_rect(cx + col * scale, y + row as i64 * scale, scale, scale, c);
                        }
                    }
                }
            }
            cx += 4 * scale;
        }
    }

    /// The smallest rectangle `(x, y, w, h)` where `self` and `other` differ.
    pub fn diff_box(&self, other: &Canvas) -> Option<(usize, usize, usize, usize)> {
        let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
        for row in 0..self.height {
            let a = &self.pixels[row * self.width..(row + 1) * self.width];
            let b = &other.pixels[row * self.width..(row + 1) * self.width];
            if a == b {
                continue;
            }
            let first = a.iter().zip(b).position(|(p, q)| p != q).unwrap_or(0);
            let last = self.width - 1 - a.iter().rev().zip(b.iter().rev()).position(|(p, q)| p != q).unwrap_or(0);
            x0 = x0.min(first);
            x1 = x1.max(last);
            y0 = y0.min(row);
            y1 = row;
        }
        (x0 != usize::MAX).then(|| (x0, y0, x1 - x0 + 1, y1 - y0 + 1))
    }

    /// The pixels of a sub-rectangle, row by row.
    pub fn crop(&self, x: usize, y: usize, w: usize, h: usize) -> Vec<u8> {
        let mut out = Vec::with_capacity(w * h);
        for row in y..y + h {
            out.extend_from_slice(&self.pixels[row * self.width + x..row * self.width + x + w]);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn picture(c: &Canvas) -> String {
        c.pixels
            .chunks(c.width)
            .map(|r| r.iter().map(|&p| if p == 0 { '.' } else { '#' }).collect::<String>() + "\n")
            .collect()
    }

    #[test]
    fn shapes() {
        let mut c = Canvas::new(9, 5, 0);
        c.fill_rect(-1, -1, 3, 3, 1);
        c.line((3, 4), (8, 0), 1, 1);
        assert_eq!(picture(&c), "##......#\n##.....#.\n.....##..\n....#....\n...#.....\n");
        let mut t = Canvas::new(8, 5, 0);
        t.text(0, 0, 1, "17", 1);
        assert_eq!(picture(&t), ".#..###.\n##....#.\n.#...#..\n.#...#..\n###..#..\n");
        let blank = Canvas::new(8, 5, 0);
        assert_eq!(t.diff_box(&blank), Some((0, 0, 7, 5)));
        assert_eq!(t.diff_box(&t.clone()), None);
        assert_eq!(t.crop(4, 0, 3, 1), vec![1, 1, 1]);
    }
}
