//! Work done in slices between the page's frames (a diagnosis, a Monte
//! Carlo), each slice as long as gives the work four fifths of the wall
//! time, as long as the page still answers once a second: a page whose
//! frames are cheap keeps short slices and its frame rate, one drawn in
//! software (a frame of 100–500 ms) works longer between them instead of
//! waiting ten times as long as it works.

/// The share of the wall time the slices of work get; the page (drawing
/// its frames, answering events) has the rest.
const WORK_SHARE: f64 = 0.8;

/// The shortest slice of work (ms): what a 60 Hz frame leaves beside the
/// page's own drawing.
const SLICE_MIN_MS: f64 = 10.0;

/// How often the page answers at least (ms): a slice and the frame after it
/// fit in a second...
const ANSWER_MS: f64 = 1000.0;

/// ...unless its frames alone take most of it: then a slice is still this
/// long (ms), so that the work goes on.
const SLICE_FLOOR_MS: f64 = 250.0;

/// How long the next slice of work may take, after the page spent
/// `outside_ms` on its own since the last slice ended: what gives the work
/// [`WORK_SHARE`] of the wall time, at least [`SLICE_MIN_MS`], at most what
/// leaves the page answering every [`ANSWER_MS`] (never below
/// [`SLICE_FLOOR_MS`]).
pub fn slice_ms(outside_ms: f64) -> f64 {
    let outside = outside_ms.max(0.0);
    let share = outside * WORK_SHARE / (1.0 - WORK_SHARE);
    let longest = (ANSWER_MS - outside).max(SLICE_FLOOR_MS);
    share.clamp(SLICE_MIN_MS, longest)
}

/// When the last slice of a piece of work ended, and so how long the next
/// may take.
#[derive(Clone, Debug, Default)]
pub struct Pacer {
    last_end_ms: Option<f64>,
}

impl Pacer {
    /// The next slice's length (ms) at `now_ms` ([`slice_ms`]; the first
    /// slice: the shortest).
    pub fn budget(&self, now_ms: f64) -> f64 {
        self.last_end_ms
            .map_or(SLICE_MIN_MS, |end| slice_ms(now_ms - end))
    }

    /// A slice ended at `now_ms`.
    pub fn ended(&mut self, now_ms: f64) {
        self.last_end_ms = Some(now_ms);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_slice_gives_the_work_four_fifths_of_the_wall_time_within_its_bounds() {
        // Frames of 2 ms leave the shortest slice; of 25 ms, 100 ms of
        // work (4/5 of 125); of 100 ms (a software renderer's), 400 ms.
        assert_eq!(slice_ms(0.0), 10.0);
        assert_eq!(slice_ms(2.0), 10.0);
        assert!((slice_ms(25.0) - 100.0).abs() < 1e-9);
        assert!((slice_ms(100.0) - 400.0).abs() < 1e-9);
        assert_eq!(slice_ms(-5.0), 10.0);
    }

    #[test]
    fn a_slow_page_still_answers_once_a_second_and_its_work_goes_on() {
        // Frames of 300 ms: 700 ms of work, not 1200, so that the page
        // answers every second; frames of 900 ms leave the floor.
        assert!((slice_ms(300.0) - 700.0).abs() < 1e-9);
        assert_eq!(slice_ms(900.0), 250.0);
        assert_eq!(slice_ms(5000.0), 250.0);
    }

    #[test]
    fn a_pacer_starts_short_and_follows_the_time_outside_its_slices() {
        let mut p = Pacer::default();
        assert_eq!(p.budget(1000.0), 10.0);
        p.ended(1000.0);
        assert!((p.budget(1025.0) - 100.0).abs() < 1e-9);
        assert!((p.budget(1100.0) - 400.0).abs() < 1e-9);
    }
}
