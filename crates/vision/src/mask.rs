//! Binary masks, bit-packed by rows (64 pixels a word), with the operations the likelihood needs
//! (spans, counts, overlaps) and reading and writing as images (PNG or BMP, 8-bit; non-zero is
//! foreground).

use crate::VisionError;
use std::path::Path;

/// A binary image, one bit per pixel. It remembers the range of rows that may hold set pixels,
/// so that clearing, counting and overlapping touch only those (a figure covers a fraction of
/// the image).
#[derive(Clone, Debug)]
pub struct Mask {
    width: u32,
    height: u32,
    words_per_row: usize,
    bits: Vec<u64>,
    /// Rows `first_row..end_row` may hold set pixels; none outside.
    first_row: usize,
    end_row: usize,
}

impl PartialEq for Mask {
    fn eq(&self, other: &Mask) -> bool {
        self.width == other.width && self.height == other.height && self.bits == other.bits
    }
}

impl Eq for Mask {}

impl Mask {
    /// An empty mask.
    pub fn new(width: u32, height: u32) -> Self {
        let words_per_row = (width as usize).div_ceil(64);
        Mask { width, height, words_per_row, bits: vec![0; words_per_row * height as usize], first_row: height as usize, end_row: 0 }
    }

    #[inline]
    fn touch(&mut self, y: usize) {
        self.first_row = self.first_row.min(y);
        self.end_row = self.end_row.max(y + 1);
    }

    /// The words of the rows that may hold set pixels.
    #[inline]
    fn live_words(&self) -> std::ops::Range<usize> {
        if self.first_row >= self.end_row {
            return 0..0;
        }
        self.first_row * self.words_per_row..self.end_row * self.words_per_row
    }

    /// Width, px.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height, px.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Clears every pixel.
    pub fn clear(&mut self) {
        let live = self.live_words();
        self.bits[live].fill(0);
        self.first_row = self.height as usize;
        self.end_row = 0;
    }

    /// Whether a pixel is set.
    pub fn get(&self, x: u32, y: u32) -> bool {
        let word = self.bits[y as usize * self.words_per_row + (x as usize >> 6)];
        word >> (x & 63) & 1 == 1
    }

    /// Sets one pixel.
    pub fn set(&mut self, x: u32, y: u32) {
        self.bits[y as usize * self.words_per_row + (x as usize >> 6)] |= 1 << (x & 63);
        self.touch(y as usize);
    }

    /// Sets pixels `x0..x1` (clipped to the image) of row `y`.
    #[inline]
    pub fn set_span(&mut self, y: u32, x0: i64, x1: i64) {
        self.set_spans(y..y.saturating_add(1), |_| (x0, x1));
    }

    /// Sets, in each row `y` of `rows` (clipped to the image) from the top down, the pixels
    /// `x0..x1` (clipped) of `(x0, x1) = span(y)`: a shape filled in one pass.
    #[inline]
    pub fn set_spans(&mut self, rows: std::ops::Range<u32>, mut span: impl FnMut(u32) -> (i64, i64)) {
        let rows = rows.start as usize..(rows.end.min(self.height)) as usize;
        if rows.is_empty() || self.words_per_row == 0 {
            return;
        }
        self.touch(rows.start);
        self.touch(rows.end - 1);
        let width = self.width as i64;
        let words = &mut self.bits[rows.start * self.words_per_row..rows.end * self.words_per_row];
        for (y, row) in rows.zip(words.chunks_exact_mut(self.words_per_row)) {
            let (x0, x1) = span(y as u32);
            let (x0, x1) = (x0.max(0) as usize, x1.min(width).max(0) as usize);
            if x0 >= x1 {
                continue;
            }
            let (first, last) = (x0 >> 6, (x1 - 1) >> 6);
            let head = !0u64 << (x0 & 63);
            let tail = !0u64 >> (63 - ((x1 - 1) & 63));
            if first == last {
                row[first] |= head & tail;
            } else {
                row[first] |= head;
                for word in &mut row[first + 1..last] {
                    *word = !0;
                }
                row[last] |= tail;
            }
        }
    }

    /// Number of set pixels.
    pub fn count(&self) -> u32 {
        self.bits[self.live_words()].iter().map(|w| w.count_ones()).sum()
    }

    /// Number of pixels set in both masks (same size).
    pub fn overlap(&self, other: &Mask) -> u32 {
        let live = self.live_words();
        let other_words = other.bits.get(live.clone()).unwrap_or(&[]);
        self.bits[live].iter().zip(other_words).map(|(a, b)| (a & b).count_ones()).sum()
    }

    /// Number of set pixels, and of pixels set both here and in each of `others` (the same size;
    /// panics otherwise), clearing this mask as it goes: one pass over the rows that may hold set
    /// pixels, which also spares the next [`Mask::clear`] its pass.
    pub fn take_count_and_overlaps<const N: usize>(&mut self, others: [&Mask; N]) -> (u32, [u32; N]) {
        assert!(others.iter().all(|other| (other.width, other.height) == (self.width, self.height)), "masks of different sizes");
        let live = self.live_words();
        let others = others.map(|other| &other.bits[live.clone()]);
        let (mut count, mut overlaps) = (0, [0; N]);
        for (i, word) in self.bits[live].iter_mut().enumerate() {
            count += word.count_ones();
            for (overlap, other) in overlaps.iter_mut().zip(&others) {
                *overlap += (*word & other[i]).count_ones();
            }
            *word = 0;
        }
        self.first_row = self.height as usize;
        self.end_row = 0;
        (count, overlaps)
    }

    /// Pixels set here or in `other`.
    pub fn union_with(&mut self, other: &Mask) {
        for (a, b) in self.bits.iter_mut().zip(&other.bits) {
            *a |= b;
        }
        self.first_row = self.first_row.min(other.first_row);
        self.end_row = self.end_row.max(other.end_row);
    }

    /// Pixels set in `other` cleared here.
    pub fn subtract(&mut self, other: &Mask) {
        for (a, b) in self.bits.iter_mut().zip(&other.bits) {
            *a &= !b;
        }
    }

    /// The mask at `1/factor` of the size: a pixel is set when at least half of its block is.
    pub fn downscaled(&self, factor: u32) -> Mask {
        self.coverage_levels(factor, &[0.5]).remove(0)
    }

    /// Masks at `1/factor` of the size, one per coverage level: in the mask of level `c`, a
    /// pixel is set when more than `c` of its block is set (at least one pixel of it when
    /// `factor` is 1).
    pub fn coverage_levels(&self, factor: u32, levels: &[f64]) -> Vec<Mask> {
        let factor = factor.max(1);
        let (w, h) = (self.width.div_ceil(factor), self.height.div_ceil(factor));
        let mut out = vec![Mask::new(w, h); levels.len()];
        // Per block row: the set pixels of each block, counted from the set bits of its rows.
        let mut on = vec![0u32; w as usize];
        for by in 0..h {
            on.fill(0);
            let rows = by * factor..((by + 1) * factor).min(self.height);
            let block_height = rows.len() as u32;
            for y in rows {
                let row = &self.bits[y as usize * self.words_per_row..(y as usize + 1) * self.words_per_row];
                for (k, &word) in row.iter().enumerate() {
                    let mut bits = word;
                    while bits != 0 {
                        let x = k as u32 * 64 + bits.trailing_zeros();
                        on[(x / factor) as usize] += 1;
                        bits &= bits - 1;
                    }
                }
            }
            for (bx, &count) in on.iter().enumerate().filter(|(_, &count)| count > 0) {
                let block_width = factor.min(self.width - bx as u32 * factor);
                let coverage = count as f64 / (block_width * block_height) as f64;
                for (mask, &level) in out.iter_mut().zip(levels) {
                    if coverage > level || (coverage == level && level >= 0.5) {
                        mask.set(bx as u32, by);
                    }
                }
            }
        }
        out
    }

    /// Reads a mask image (PNG or BMP, any bit depth; non-zero grey is foreground).
    pub fn load(path: &Path) -> Result<Mask, VisionError> {
        let image = crate::image_file::decode(path)?.to_luma8();
        let mut mask = Mask::new(image.width(), image.height());
        let width = image.width() as usize;
        for (y, pixels) in image.as_raw().chunks_exact(width.max(1)).enumerate() {
            let row = &mut mask.bits[y * mask.words_per_row..(y + 1) * mask.words_per_row];
            for (word, chunk) in row.iter_mut().zip(pixels.chunks(64)) {
                *word = chunk.iter().enumerate().fold(0u64, |bits, (i, &p)| bits | (u64::from(p != 0) << i));
            }
            if row.iter().any(|&word| word != 0) {
                mask.touch(y);
            }
        }
        Ok(mask)
    }

    /// The mask as an 8-bit grey image (255 foreground, 0 background).
    pub fn to_image(&self) -> image::GrayImage {
        image::GrayImage::from_fn(self.width, self.height, |x, y| image::Luma([if self.get(x, y) { 255 } else { 0 }]))
    }

    /// An RGB picture of an observed silhouette (`self`, grey) with a model's (`model`, red; orange
    /// where both are set) drawn over it: the overlays of a track.
    pub fn overlay(&self, model: &Mask) -> image::RgbImage {
        image::RgbImage::from_fn(self.width, self.height, |x, y| {
            let inside_model = x < model.width && y < model.height && model.get(x, y);
            image::Rgb(match (self.get(x, y), inside_model) {
                (true, true) => [255, 170, 40],
                (false, true) => [220, 30, 30],
                (true, false) => [140, 140, 140],
                (false, false) => [0, 0, 0],
            })
        })
    }

    /// Writes the mask as a PNG.
    pub fn save_png(&self, path: &Path) -> Result<(), VisionError> {
        self.to_image().save_with_format(path, image::ImageFormat::Png).map_err(|e| VisionError::io(path, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spans_counts_and_downscaling() {
        let mut m = Mask::new(130, 3);
        m.set_span(1, 60, 70);
        m.set_span(2, -5, 200);
        assert_eq!(m.count(), 10 + 130);
        assert!(m.get(60, 1) && m.get(69, 1) && !m.get(70, 1) && !m.get(59, 1));
        let mut other = Mask::new(130, 3);
        other.set_span(1, 65, 130);
        assert_eq!(m.overlap(&other), 5);
        let small = m.downscaled(2);
        assert_eq!((small.width(), small.height()), (65, 2));
        assert!(small.get(0, 1) && small.get(64, 1));
    }

    /// A pseudo-random mask of an awkward size (partial words and blocks).
    fn speckled(width: u32, height: u32) -> Mask {
        let mut m = Mask::new(width, height);
        let mut state = 12345u64;
        for y in 0..height {
            for x in 0..width {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                if (state >> 33).is_multiple_of(3) || (x + y) % 17 < 5 {
                    m.set(x, y);
                }
            }
        }
        m
    }

    #[test]
    fn coverage_levels_count_each_block() {
        let m = speckled(131, 37);
        let levels = [0.25, 0.5, 0.75];
        for factor in [1, 2, 3, 4] {
            let out = m.coverage_levels(factor, &levels);
            for by in 0..out[0].height() {
                for bx in 0..out[0].width() {
                    let block: Vec<bool> = (by * factor..((by + 1) * factor).min(37))
                        .flat_map(|y| (bx * factor..((bx + 1) * factor).min(131)).map(move |x| (x, y)))
                        .map(|(x, y)| m.get(x, y))
                        .collect();
                    let coverage = block.iter().filter(|&&b| b).count() as f64 / block.len() as f64;
                    for (mask, &level) in out.iter().zip(&levels) {
                        let expected = coverage > 0.0 && (coverage > level || (coverage == level && level >= 0.5));
                        assert_eq!(mask.get(bx, by), expected, "factor {factor}, block ({bx}, {by}), level {level}");
                    }
                }
            }
        }
    }

    #[test]
    fn one_pass_counts_equal_the_separate_ones() {
        let m = speckled(131, 37);
        let mut others = [Mask::new(131, 37), speckled(131, 37), Mask::new(131, 37)];
        others[0].set_spans(3..30, |y| (y as i64 - 5, 2 * y as i64 + 70));
        let wedge = others[0].clone();
        others[1].subtract(&wedge);
        others[2].set_span(36, 0, 131);
        let mut taken = m.clone();
        let (count, overlaps) = taken.take_count_and_overlaps([&others[0], &others[1], &others[2]]);
        assert_eq!(count, m.count());
        assert_eq!(overlaps, [m.overlap(&others[0]), m.overlap(&others[1]), m.overlap(&others[2])]);
        // Taken, the mask is empty, and as good as a cleared one.
        assert_eq!(taken, Mask::new(131, 37));
        taken.set_span(5, 2, 9);
        assert_eq!(taken.count(), 7);
    }

    #[test]
    fn png_round_trip() {
        let m = speckled(131, 37);
        let path = std::env::temp_dir().join(format!("dynatrack-mask-{}.png", std::process::id()));
        m.save_png(&path).unwrap();
        let back = Mask::load(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        assert_eq!(back, m);
        assert_eq!(back.count(), m.count());
    }
}
