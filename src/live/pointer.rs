//! The `mouse` built-in from the window's pointer, as Shadertoy's `iMouse` defines it: `xy` is the pointer position
//! in output pixels while the left button is held (kept after release), `zw` where the press began, negated once the
//! button is released; all zero until the first press. Positions are over the view only: the panel's input is the
//! panel's.

/// The pointer as the `mouse` built-in sees it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pointer {
    value: [f32; 4],
    held: bool,
}

impl Pointer {
    /// The built-in's value.
    pub fn value(&self) -> [f32; 4] {
        self.value
    }

    /// The left button went down at `at` (output pixels).
    pub fn press(&mut self, at: (f32, f32)) {
        self.held = true;
        self.value = [at.0, at.1, at.0, at.1];
    }

    /// The pointer moved to `at`; counts only while the button is held.
    pub fn moved(&mut self, at: (f32, f32)) -> bool {
        if self.held {
            self.value[0] = at.0;
            self.value[1] = at.1;
        }
        self.held
    }

    /// The left button went up.
    pub fn release(&mut self) {
        if self.held {
            self.held = false;
            self.value[2] = -self.value[2].abs();
            self.value[3] = -self.value[3].abs();
        }
    }
}

/// A window position (physical pixels) as output pixels, when it is over the view of `view_size` pixels showing an
/// output of `output_size`.
pub fn to_output(at: (f32, f32), view_size: (f32, f32), output_size: (u32, u32)) -> Option<(f32, f32)> {
    let inside = (0.0..view_size.0).contains(&at.0) && (0.0..view_size.1).contains(&at.1);
    inside.then(|| {
        (at.0 * output_size.0 as f32 / view_size.0.max(1.0), at.1 * output_size.1 as f32 / view_size.1.max(1.0))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn press_drag_release_follow_shadertoys_imouse() {
        let mut p = Pointer::default();
        assert_eq!(p.value(), [0.0; 4], "zero before any press");
        assert!(!p.moved((5.0, 5.0)), "a move without a press changes nothing");
        assert_eq!(p.value(), [0.0; 4]);
        p.press((10.0, 20.0));
        assert_eq!(p.value(), [10.0, 20.0, 10.0, 20.0]);
        assert!(p.moved((15.0, 25.0)));
        assert_eq!(p.value(), [15.0, 25.0, 10.0, 20.0]);
        p.release();
        assert_eq!(p.value(), [15.0, 25.0, -10.0, -20.0], "released: the press position negated");
        assert!(!p.moved((30.0, 30.0)), "after release the position stays");
        assert_eq!(p.value(), [15.0, 25.0, -10.0, -20.0]);
        p.release();
        assert_eq!(p.value(), [15.0, 25.0, -10.0, -20.0], "a second release changes nothing");
    }

    #[test]
    fn window_positions_map_to_output_pixels_over_the_view_only() {
        assert_eq!(to_output((50.0, 25.0), (100.0, 50.0), (200, 100)), Some((100.0, 50.0)));
        assert_eq!(to_output((0.0, 0.0), (100.0, 50.0), (200, 100)), Some((0.0, 0.0)));
        assert_eq!(to_output((100.0, 25.0), (100.0, 50.0), (200, 100)), None, "the panel starts at the view's edge");
        assert_eq!(to_output((-1.0, 25.0), (100.0, 50.0), (200, 100)), None);
    }
}
