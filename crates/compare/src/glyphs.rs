//! A 3 × 5 pixel font for the colour bar's labels: digits, 'e' and '-'.

/// Rows top to bottom, 3 bits each, the high bit on the left.
fn glyph(c: char) -> Option<[u8; 5]> {
    Some(match c {
        '0' => [0b111, 0b101, 0b101, 0b101, 0b111],
        '1' => [0b010, 0b110, 0b010, 0b010, 0b111],
        '2' => [0b111, 0b001, 0b111, 0b100, 0b111],
        '3' => [0b111, 0b001, 0b111, 0b001, 0b111],
        '4' => [0b101, 0b101, 0b111, 0b001, 0b001],
        '5' => [0b111, 0b100, 0b111, 0b001, 0b111],
        '6' => [0b111, 0b100, 0b111, 0b101, 0b111],
        '7' => [0b111, 0b001, 0b001, 0b001, 0b001],
        '8' => [0b111, 0b101, 0b111, 0b101, 0b111],
        '9' => [0b111, 0b101, 0b111, 0b001, 0b111],
        'e' => [0b000, 0b011, 0b111, 0b100, 0b011],
        '-' => [0b000, 0b000, 0b111, 0b000, 0b000],
        _ => return None,
    })
}

/// Width in pixels of `text` at `scale` (3 per glyph plus 1 between).
pub(crate) fn text_width(text: &str, scale: usize) -> usize {
    let n = text.chars().count();
    if n == 0 { 0 } else { (4 * n - 1) * scale }
}

/// Height in pixels of a line of text at `scale`.
pub(crate) fn text_height(scale: usize) -> usize {
    5 * scale
}

/// Calls `set(x, y)` for every lit pixel of `text` drawn with its top-left at (x0, y0).
pub(crate) fn draw_text(text: &str, x0: usize, y0: usize, scale: usize, mut set: impl FnMut(usize, usize)) {
    for (k, c) in text.chars().enumerate() {
        let Some(rows) = glyph(c) else { continue };
        for (row, bits) in rows.iter().enumerate() {
            for col in 0..3 {
                if bits & (0b100 >> col) != 0 {
                    for dy in 0..scale {
                        for dx in 0..scale {
                            set(x0 + (4 * k + col) * scale + dx, y0 + row * scale + dy);
                        }
                    }
                }
            }
        }
    }
}
